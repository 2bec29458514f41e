#include "sim/kinematics_stage.h"

#include <cmath>

#include "control/format.h"

namespace safecell::sim {

KinematicsStage::KinematicsStage(const CellModel& model) : model_(model) {
  const auto n = static_cast<size_t>(model.num_workers);
  for (size_t i = 0; i < n; ++i) workspaces_.push_back(model.robot->MakeWorkspace());
  near_chart_singularity_.assign(n, false);
  out_.kin.resize(n);
  out_.sensors.resize(n);
  out_.x.setZero(model.task->dim());
}

void KinematicsStage::Initialize(int robot, const Eigen::VectorXd& q, const Eigen::Vector3d& o_hint) {
  const auto i = static_cast<size_t>(robot);
  const Eigen::VectorXd q_dot = Eigen::VectorXd::Zero(q.size());
  model_.robot->CalcEndEffectorKinematics(q, q_dot, o_hint, workspaces_[i].get(), &out_.kin[i]);
  out_.x.segment<6>(6 * robot) = out_.kin[i].x;
}

void KinematicsStage::Run(double t, const std::vector<RobotState>& robots, control::EventSink* events) {
  for (size_t i = 0; i < robots.size(); ++i) {
    const RobotState& r = robots[i];
    twin::EndEffectorKinematics& kin = out_.kin[i];
    const Eigen::Vector3d hint = kin.x.tail<3>();  // the chart's branch of the last tick
    model_.robot->CalcEndEffectorKinematics(r.q, r.q_dot, hint, workspaces_[i].get(), &kin);
    control::AgentSensors& s = out_.sensors[i];
    s.x = kin.x;
    s.J = kin.J_analytic;
    s.Jdot_qdot = kin.Jdot_qdot;
    s.q = r.q;
    s.q_dot = r.q_dot;
    out_.x.segment<6>(static_cast<Eigen::Index>(6 * i)) = kin.x;
    const bool near = std::abs(kin.x(4)) > 1.4;
    if (near && !near_chart_singularity_[i] && events) {
      events->Emit(t, control::EventKind::kOrientationChart, Fmt("worker %zu: |pitch| = %.3f rad, near the ZYX chart's singularity at "
                                               "pi/2; the analytical Jacobian is ill-conditioned there",
                                               i + 1, kin.x(4)));
    }
    near_chart_singularity_[i] = near;
  }
}

const std::vector<Eigen::Isometry3d>& KinematicsStage::EvalLinkPoses(int robot) const {
  return model_.robot->EvalLinkPoses(*workspaces_[static_cast<size_t>(robot)]);
}

}  // namespace safecell::sim
