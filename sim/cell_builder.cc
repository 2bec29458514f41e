#include "sim/cell_builder.h"

#include <limits>
#include <random>

#include "control/cell_controller.h"
#include "control/format.h"
#include "twin/euler_zyx.h"

namespace safecell::sim {

std::vector<RobotState> SolveStartConfigurations(const CellModel& model, KinematicsStage* kinematics) {
  const scenario::ScenarioConfig& config = model.config;
  const int nq = model.robot->num_joints();
  Eigen::VectorXd x0_d, dx, ddx;
  model.path->PosesAt(0.0, &x0_d, &dx, &ddx);
  std::vector<RobotState> robots(static_cast<size_t>(model.num_workers));
  std::vector<std::string> problems;
  for (int i = 0; i < model.num_workers; ++i) {
    const auto& wc = config.workers[static_cast<size_t>(i)];
    Eigen::VectorXd seed_q(nq);
    seed_q << wc.base_start, wc.arm_seed;
    Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d o_d = x0_d.segment<3>(6 * i + 3);
    X_WE.translation() = x0_d.segment<3>(6 * i);
    X_WE.linear() = twin::RotationFromEulerZyx(o_d);
    RobotState& r = robots[static_cast<size_t>(i)];
    if (!model.robot->SolveArmIk(X_WE, seed_q, &r.q)) {
      problems.push_back(Fmt("robots.workers[%d] (%s): the arm cannot reach its grasp at the first waypoint "
                             "(%.3f, %.3f, %.3f) within joint limits from base_start (%.3f, %.3f); move base_start "
                             "closer or change arm_seed_deg",
                             i, wc.name.c_str(), X_WE.translation().x(), X_WE.translation().y(),
                             X_WE.translation().z(), wc.base_start.x(), wc.base_start.y()));
      continue;
    }
    r.q_dot.setZero(nq);
    r.last_position_limit.assign(static_cast<size_t>(nq), -std::numeric_limits<double>::infinity());
    r.last_velocity_limit.assign(static_cast<size_t>(nq), -std::numeric_limits<double>::infinity());
    kinematics->Initialize(i, r.q, o_d);
  }
  if (!problems.empty()) throw scenario::ScenarioError(config.source, problems);
  return robots;
}

AgentPriors MakeAgentPriors(const CellModel& model, const std::vector<RobotState>& robots, const Eigen::VectorXd& x0,
                            std::uint64_t seed) {
  const scenario::ScenarioConfig& config = model.config;
  const int nq = model.robot->num_joints();
  const int nb = model.robot->num_base_joints();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  AgentPriors p;
  for (int i = 0; i < model.num_workers; ++i) {
    Eigen::VectorXd xh0 = x0;
    for (int j = 0; j < model.task->dim(); ++j) {
      const double s = (j % 6) < 3 ? config.initial_error_position : config.initial_error_orientation;
      xh0(j) += s * normal(rng);
    }
    p.initial.push_back(control::MakeInitialAgentState(*model.task, xh0, config.controller.gains.observer.k_sigma));
    p.postures.push_back(robots[static_cast<size_t>(i)].q);
    Eigen::VectorXd w = Eigen::VectorXd::Ones(nq);
    w.head(nb).setZero();  // the base is free to roam; the arm keeps its posture
    p.weights.push_back(w);
  }
  return p;
}

}  // namespace safecell::sim
