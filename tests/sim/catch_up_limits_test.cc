// What the robots' joints allow the shield's catch-up (sim/catch_up_limits.h),
// for the paper cell and the five-robot ring: the whole path traced (every
// arm solves to its grasp at every sample); at every sample the share is at
// least the bases' own, which is analytic (each base carried with the load
// in plan: v = p_L' + yaw' z x R (b_0 - p_L0), per prismatic axis over its
// limit); the arms' exact rates match central differences of independent
// IK solves.
#include "sim/catch_up_limits.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "sim/cell_builder.h"
#include "sim/kinematics_stage.h"
#include "tests/test_util.h"
#include "twin/euler_zyx.h"

namespace safecell::sim {
namespace {

struct Traced {
  std::unique_ptr<CellModel> model;
  std::vector<Eigen::VectorXd> start_q;
};

Traced Trace(const std::string& scenario) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/" + scenario));
  c.perception.mode = scenario::PerceptionMode::kIdeal;
  c.world_enabled = false;
  c.validation.enabled = false;
  Traced t;
  t.model = BuildCellModel(c);
  KinematicsStage kin(*t.model);
  for (const RobotState& r : SolveStartConfigurations(*t.model, &kin)) t.start_q.push_back(r.q);
  return t;
}

// The bases' share at s, from the path's derivatives alone.
double BaseShare(const CellModel& model, const std::vector<Eigen::VectorXd>& start_q, double s) {
  const auto L0 = model.path->LoadAt(0.0);
  const auto L = model.path->LoadAt(s);
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(L.yaw - L0.yaw).toRotationMatrix();
  double share = 0.0;
  for (const Eigen::VectorXd& q0 : start_q) {
    const Eigen::Vector2d r = R * (q0.head(2) - L0.p.head<2>());
    const Eigen::Vector2d v = L.dp.head<2>() + L.dyaw * Eigen::Vector2d(-r.y(), r.x());
    for (int j = 0; j < 2; ++j) share = std::max(share, std::abs(v(j)) / model.robot->joints()[j].velocity);
  }
  return share;
}

class JointRateUseOf : public ::testing::TestWithParam<std::string> {};

TEST_P(JointRateUseOf, TracesThePathAndBoundsTheBases) {
  const Traced t = Trace(GetParam());
  const control::JointRateUse use = BuildJointRateUse(*t.model, t.start_q, 0.02);
  ASSERT_EQ(use.use.size(), static_cast<size_t>(std::ceil(t.model->path->final_s() / 0.02)) + 1);
  double worst_gap = 0.0, top = 0.0;
  for (size_t k = 0; k < use.use.size(); ++k) {
    const double s = std::min(k * use.step, t.model->path->final_s());
    ASSERT_TRUE(std::isfinite(use.use[k])) << "s = " << s << ": an arm did not solve to its grasp";
    const double base = BaseShare(*t.model, t.start_q, s);
    // Central differences of a smooth motion: within 1e-4 of the analytic rate.
    worst_gap = std::max(worst_gap, base - use.use[k]);
    top = std::max(top, use.use[k]);
  }
  EXPECT_LE(worst_gap, 1e-4) << "the share is at least the bases' own";
  // The nominal program stays within every joint's limit at rate 1.
  EXPECT_LT(top, 1.0);
  EXPECT_GT(top, 0.1);
}

// The table's exact rates against central differences of independent IK
// solves (twin::RobotModel::SolveArmIk at s -+ h, h = 1 ms of path: O(h^2)
// error, far below the tolerance), at every 50th sample.
TEST_P(JointRateUseOf, MatchesFiniteDifferencesOfTheArmsIk) {
  const Traced t = Trace(GetParam());
  const CellModel& m = *t.model;
  const control::JointRateUse use = BuildJointRateUse(m, t.start_q, 0.02);
  const auto L0 = m.path->LoadAt(0.0);
  std::vector<Eigen::VectorXd> seed = t.start_q;
  Eigen::VectorXd x, dx, ddx;
  auto solve = [&](int i, double s, Eigen::VectorXd* q) {
    const auto L = m.path->LoadAt(s);
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(L.yaw - L0.yaw).toRotationMatrix();
    Eigen::VectorXd q_seed = seed[static_cast<size_t>(i)];
    q_seed.head(2) = L.p.head<2>() + R * (t.start_q[static_cast<size_t>(i)].head(2) - L0.p.head<2>());
    m.path->PosesAt(s, &x, &dx, &ddx);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = x.segment<3>(6 * i);
    X.linear() = twin::RotationFromEulerZyx(x.segment<3>(6 * i + 3));
    return m.robot->SolveArmIk(X, q_seed, q);
  };
  const double h = 1e-3;
  double worst = 0.0;
  int checked = 0;
  for (size_t k = 0; k < use.use.size(); ++k) {
    const double s = k * use.step;
    // Keep the seeds following the path (SolveArmIk is local).
    for (int i = 0; i < m.num_workers; ++i) {
      Eigen::VectorXd q;
      if (solve(i, std::min(s, m.path->final_s()), &q)) seed[static_cast<size_t>(i)] = q;
    }
    if (k % 50 != 0 || s - h < 0.0 || s + h > m.path->final_s()) continue;
    double u = 0.0;
    for (int i = 0; i < m.num_workers; ++i) {
      Eigen::VectorXd qa, qb;
      ASSERT_TRUE(solve(i, s - h, &qa) && solve(i, s + h, &qb)) << "s = " << s;
      const Eigen::VectorXd rate = (qb - qa) / (2.0 * h);
      for (int j = 0; j < m.robot->num_joints(); ++j) {
        u = std::max(u, std::abs(rate(j)) / m.robot->joints()[static_cast<size_t>(j)].velocity);
      }
    }
    worst = std::max(worst, std::abs(u - use.use[k]));
    ++checked;
  }
  EXPECT_GT(checked, 20);
  EXPECT_LE(worst, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Cells, JointRateUseOf, ::testing::Values("paper.yaml", "five_ring.yaml"));

}  // namespace
}  // namespace safecell::sim
