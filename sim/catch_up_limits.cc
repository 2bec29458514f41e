#include "sim/catch_up_limits.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "twin/euler_zyx.h"

namespace safecell::sim {
namespace {

constexpr double kSolved = 1e-9;  // m, rad: the traced arm's residual to its grasp

// One robot traced along the path: its configuration at the last sample
// (the next one's Newton start) and its kinematics workspace.
struct Trace {
  Eigen::VectorXd q;
  std::unique_ptr<twin::KinematicsWorkspace> ws;
  twin::EndEffectorKinematics kin;
};

// The 6-vector from the tool's pose to X_target: [p error; rotation vector].
Eigen::Matrix<double, 6, 1> PoseError(const Eigen::Isometry3d& X, const Eigen::Isometry3d& X_target) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = X_target.translation() - X.translation();
  const Eigen::AngleAxisd aa(X_target.linear() * X.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

}  // namespace

control::JointRateUse BuildJointRateUse(const CellModel& model, const std::vector<Eigen::VectorXd>& start_q,
                                        double table_step) {
  control::JointRateUse out;
  out.step = table_step;
  const control::LoadTransportPath& path = *model.path;
  const twin::RobotModel& robot = *model.robot;
  const auto& joints = robot.joints();
  const int nq = robot.num_joints();
  const int nb = robot.num_base_joints();
  const int na = nq - nb;
  const int n = static_cast<int>(std::ceil(path.final_s() / table_step)) + 1;
  out.use.assign(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  // The rule below knows a base of two prismatic plan axes (x, y) and a
  // six-joint arm; any other robot gets no catch-up faster than nominal.
  if (nb != 2 || na != 6) return out;
  const auto L0 = path.LoadAt(0.0);
  std::vector<Trace> traces(static_cast<size_t>(model.num_workers));
  for (int i = 0; i < model.num_workers; ++i) {
    traces[static_cast<size_t>(i)].q = start_q[static_cast<size_t>(i)];
    traces[static_cast<size_t>(i)].ws = robot.MakeWorkspace();
  }
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nq);
  Eigen::VectorXd x, dx, ddx;
  for (int k = 0; k < n; ++k) {
    const double s = std::min(k * table_step, path.final_s());
    const auto L = path.LoadAt(s);
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(L.yaw - L0.yaw).toRotationMatrix();
    const Eigen::Vector3d omega(0.0, 0.0, L.dyaw);  // the load's (and every grasp's) rotation per unit s
    path.PosesAt(s, &x, &dx, &ddx);
    double u = 0.0;
    for (int i = 0; i < model.num_workers && std::isfinite(u); ++i) {
      Trace& tr = traces[static_cast<size_t>(i)];
      const Eigen::VectorXd& q0 = start_q[static_cast<size_t>(i)];
      // The base carried with the load in plan (the holonomic base does not
      // turn), and its rate per unit s.
      const Eigen::Vector2d r = R * (q0.head(2) - L0.p.head<2>());
      tr.q.head(2) = L.p.head<2>() + r;
      const Eigen::Vector2d v_base = L.dp.head<2>() + L.dyaw * Eigen::Vector2d(-r.y(), r.x());
      // The arm solved to its grasp: Newton steps from the sample before.
      Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
      X_WE.translation() = x.segment<3>(6 * i);
      X_WE.linear() = twin::RotationFromEulerZyx(x.segment<3>(6 * i + 3));
      Eigen::Matrix<double, 6, 1> e;
      Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu;
      for (int it = 0; it < 8; ++it) {
        robot.CalcEndEffectorKinematics(tr.q, zero, tr.kin.x.tail<3>(), tr.ws.get(), &tr.kin);
        e = PoseError(tr.kin.X_WE, X_WE);
        lu.compute(tr.kin.J_geometric.rightCols(na).leftCols<6>());
        if (e.norm() < kSolved || !lu.isInvertible()) break;
        tr.q.tail(na) += lu.solve(e);
      }
      bool within = true;
      for (int j = nb; j < nq; ++j) {
        within = within && tr.q(j) >= joints[static_cast<size_t>(j)].lower && tr.q(j) <= joints[static_cast<size_t>(j)].upper;
      }
      if (!(e.norm() < kSolved) || !lu.isInvertible() || !within) {
        u = std::numeric_limits<double>::infinity();  // not known here: the nominal rate
        break;
      }
      // The arm's rates per unit s: J_arm dq_arm/ds = the grasp's twist per
      // unit s less what the base's motion gives it.
      const Eigen::Vector3d p_E = tr.kin.X_WE.translation();
      Eigen::Matrix<double, 6, 1> twist;
      twist.head<3>() = L.dp + omega.cross(p_E - L.p);
      twist.tail<3>() = omega;
      const Eigen::Matrix<double, 6, 1> from_base = tr.kin.J_geometric.leftCols(nb) * v_base;
      const Eigen::Matrix<double, 6, 1> dq_arm = lu.solve(twist - from_base);
      for (int j = 0; j < nb; ++j) u = std::max(u, std::abs(v_base(j)) / joints[static_cast<size_t>(j)].velocity);
      for (int j = 0; j < na; ++j) u = std::max(u, std::abs(dq_arm(j)) / joints[static_cast<size_t>(nb + j)].velocity);
    }
    out.use[static_cast<size_t>(k)] = u;
  }
  return out;
}

}  // namespace safecell::sim
