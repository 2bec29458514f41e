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

// The 6-vector from the tool's pose to X_target: [p error; rotation vector].
Eigen::Matrix<double, 6, 1> PoseError(const Eigen::Isometry3d& X, const Eigen::Isometry3d& X_target) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = X_target.translation() - X.translation();
  const Eigen::AngleAxisd aa(X_target.linear() * X.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

// The first two joints are prismatic along the world's x and y (the base
// columns of the geometric Jacobian are [e_x e_y; 0 0]).
bool PlanBase(const twin::RobotModel& robot, const twin::EndEffectorKinematics& kin) {
  if (robot.num_base_joints() != 2 || robot.num_joints() != 8) return false;
  if (!robot.joints()[0].prismatic || !robot.joints()[1].prismatic) return false;
  Eigen::Matrix<double, 6, 2> plan = Eigen::Matrix<double, 6, 2>::Zero();
  plan(0, 0) = plan(1, 1) = 1.0;
  return (kin.J_geometric.leftCols(2) - plan).cwiseAbs().maxCoeff() < 1e-12;
}

}  // namespace

FormationTrace TraceFormation(const CellModel& model, const std::vector<Eigen::VectorXd>& start_q,
                              double table_step) {
  FormationTrace out;
  out.step = table_step;
  const control::LoadTransportPath& path = *model.path;
  const twin::RobotModel& robot = *model.robot;
  const auto& joints = robot.joints();
  const int nq = robot.num_joints();
  const int nb = robot.num_base_joints();
  const int na = nq - nb;
  const int n = static_cast<int>(std::ceil(path.final_s() / table_step)) + 1;
  const int N = model.num_workers;
  out.q.assign(static_cast<size_t>(n), std::vector<Eigen::VectorXd>(static_cast<size_t>(N)));
  out.dq_ds = out.q;
  const auto L0 = path.LoadAt(0.0);
  std::vector<Eigen::VectorXd> q(start_q);
  std::vector<Eigen::Vector2d> base0(static_cast<size_t>(N));   // each base's plan position at the start
  std::vector<Eigen::Vector2d> offset(static_cast<size_t>(N));  // its plan position less its joints' values
  auto ws = robot.MakeWorkspace();
  std::vector<Eigen::Isometry3d> X_links;
  twin::EndEffectorKinematics kin;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nq);
  for (int i = 0; i < N; ++i) {
    robot.CalcEndEffectorKinematics(q[static_cast<size_t>(i)], zero, Eigen::Vector3d::Zero(), ws.get(), &kin);
    if (!PlanBase(robot, kin)) {
      out.unknown = n;
      return out;
    }
    robot.CalcLinkPoses(q[static_cast<size_t>(i)], ws.get(), &X_links);
    base0[static_cast<size_t>(i)] = X_links[static_cast<size_t>(nb - 1)].translation().head<2>();
    offset[static_cast<size_t>(i)] = base0[static_cast<size_t>(i)] - start_q[static_cast<size_t>(i)].head(2);
  }
  Eigen::VectorXd x, dx, ddx;
  for (int k = 0; k < n; ++k) {
    const double s = std::min(k * table_step, path.final_s());
    const auto L = path.LoadAt(s);
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(L.yaw - L0.yaw).toRotationMatrix();
    const Eigen::Vector3d omega(0.0, 0.0, L.dyaw);  // the load's (and every grasp's) rotation per unit s
    path.PosesAt(s, &x, &dx, &ddx);
    bool known = true;
    for (int i = 0; i < N; ++i) {
      Eigen::VectorXd& qi = q[static_cast<size_t>(i)];
      const Eigen::VectorXd q_before = qi;
      // The base carried with the load in plan (its joints are its plan
      // position less a constant offset), and its rate per unit s.
      const Eigen::Vector2d r = R * (base0[static_cast<size_t>(i)] - L0.p.head<2>());
      qi.head(2) = L.p.head<2>() + r - offset[static_cast<size_t>(i)];
      const Eigen::Vector2d v_base = L.dp.head<2>() + L.dyaw * Eigen::Vector2d(-r.y(), r.x());
      // The arm solved to its grasp: Newton steps from the sample before.
      Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
      X_WE.translation() = x.segment<3>(6 * i);
      X_WE.linear() = twin::RotationFromEulerZyx(x.segment<3>(6 * i + 3));
      Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Constant(1.0);
      Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu;
      for (int it = 0; it < 8; ++it) {
        robot.CalcEndEffectorKinematics(qi, zero, kin.x.tail<3>(), ws.get(), &kin);
        e = PoseError(kin.X_WE, X_WE);
        lu.compute(kin.J_geometric.rightCols(na));
        if (e.norm() < kSolved || !lu.isInvertible()) break;
        qi.tail(na) += lu.solve(e);
      }
      bool within = true;
      for (int j = nb; j < nq; ++j) {
        within = within && qi(j) >= joints[static_cast<size_t>(j)].lower && qi(j) <= joints[static_cast<size_t>(j)].upper;
      }
      if (!(e.norm() < kSolved) || !lu.isInvertible() || !within) {
        known = false;
        qi = q_before;  // the next sample starts from the last solved configuration
        continue;
      }
      // The arm's rates per unit s: J_arm dq_arm/ds = the grasp's twist per
      // unit s less what the base's motion gives it.
      Eigen::Matrix<double, 6, 1> twist;
      twist.head<3>() = L.dp + omega.cross(kin.X_WE.translation() - L.p);
      twist.tail<3>() = omega;
      Eigen::VectorXd rate(nq);
      rate.head(2) = v_base;
      rate.tail(na) = lu.solve(twist - kin.J_geometric.leftCols(nb) * v_base);
      out.q[static_cast<size_t>(k)][static_cast<size_t>(i)] = qi;
      out.dq_ds[static_cast<size_t>(k)][static_cast<size_t>(i)] = rate;
    }
    if (!known) {
      ++out.unknown;
      for (auto& v : out.q[static_cast<size_t>(k)]) v.resize(0);
      for (auto& v : out.dq_ds[static_cast<size_t>(k)]) v.resize(0);
    }
  }
  return out;
}

control::JointRateUse JointRateUseOf(const CellModel& model, const FormationTrace& trace) {
  control::JointRateUse out;
  out.step = trace.step;
  const auto& joints = model.robot->joints();
  out.use.resize(trace.dq_ds.size());
  for (size_t k = 0; k < trace.dq_ds.size(); ++k) {
    double u = 0.0;
    for (const Eigen::VectorXd& rate : trace.dq_ds[k]) {
      if (rate.size() != static_cast<Eigen::Index>(joints.size())) {
        u = std::numeric_limits<double>::infinity();
        break;
      }
      for (Eigen::Index j = 0; j < rate.size(); ++j) u = std::max(u, std::abs(rate(j)) / joints[static_cast<size_t>(j)].velocity);
    }
    out.use[k] = u;  // +inf where a robot was not solved
  }
  return out;
}

}  // namespace safecell::sim
