// What the robots' joints allow the shield's catch-up (sim/catch_up_limits.h),
// for the paper cell and the five-robot ring: the whole path traced (every
// arm solves to its grasp at every sample); the traced rates, base and arm,
// are the derivatives of the traced configurations (central differences);
// the arm's rates match central differences of independent IK solves
// (twin::RobotModel::SolveArmIk, KDL), joint by joint; the share is the
// largest rate over its limit; the nominal program stays within every limit.
#include "sim/catch_up_limits.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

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

Traced Load(const std::string& scenario) {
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

class FormationTraceOf : public ::testing::TestWithParam<std::string> {};

TEST_P(FormationTraceOf, SolvesEverySampleAndItsRatesAreTheDerivativesOfItsConfigurations) {
  const Traced t = Load(GetParam());
  const double h = 0.005;
  const FormationTrace tr = TraceFormation(*t.model, t.start_q, h);
  ASSERT_EQ(tr.q.size(), static_cast<size_t>(std::ceil(t.model->path->final_s() / h)) + 1);
  EXPECT_EQ(tr.unknown, 0) << "an arm did not solve to its grasp somewhere";
  // The start is the start configuration (solved by KDL to its 1e-6 m and
  // rad, the trace to 1e-9: through the arm's Jacobian up to 1e-5 rad).
  for (size_t i = 0; i < t.start_q.size(); ++i) EXPECT_LE((tr.q[0][i] - t.start_q[i]).norm(), 1e-5);
  double worst = 0.0, scale = 0.0;
  for (size_t k = 1; k + 1 < tr.q.size(); ++k) {
    for (size_t i = 0; i < t.start_q.size(); ++i) {
      const Eigen::VectorXd fd = (tr.q[k + 1][i] - tr.q[k - 1][i]) / (2.0 * h);
      worst = std::max(worst, (fd - tr.dq_ds[k][i]).cwiseAbs().maxCoeff());
      scale = std::max(scale, tr.dq_ds[k][i].cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(scale, 0.1) << "the formation moves";
  // Central differences of a quintic timing over 5 ms of s: O(h^2) of the
  // third derivative, and the kinks where a move meets a dwell (s'' jumps
  // there from 0 to its start value, so the difference's error is h s''/2).
  EXPECT_LE(worst, 5e-3);
}

TEST_P(FormationTraceOf, ArmRatesMatchFiniteDifferencesOfIndependentIkJointByJoint) {
  const Traced t = Load(GetParam());
  const CellModel& m = *t.model;
  const FormationTrace tr = TraceFormation(m, t.start_q, 0.02);
  const int nb = m.robot->num_base_joints();
  Eigen::VectorXd x, dx, ddx;
  // The arm solved by KDL at s_k + ds, its base where the trace's rate
  // carries it from sample k (to first order in ds: the same base motion on
  // both sides, so the central difference sees the arm's own rate).
  auto solve = [&](int i, size_t k, double ds, Eigen::VectorXd* q) {
    const double s = k * tr.step + ds;
    Eigen::VectorXd q_seed = tr.q[k][static_cast<size_t>(i)];
    q_seed.head(nb) += ds * tr.dq_ds[k][static_cast<size_t>(i)].head(nb);
    m.path->PosesAt(s, &x, &dx, &ddx);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = x.segment<3>(6 * i);
    X.linear() = twin::RotationFromEulerZyx(x.segment<3>(6 * i + 3));
    return m.robot->SolveArmIk(X, q_seed, q);
  };
  const double h = 1e-3;
  double worst = 0.0;
  int checked = 0, unsolved = 0;
  for (size_t k = 1; k + 1 < tr.q.size(); k += 37) {
    const double s = k * tr.step;
    for (int i = 0; i < m.num_workers; ++i) {
      Eigen::VectorXd qa, qb;
      if (!solve(i, k, -h, &qa) || !solve(i, k, h, &qb)) {
        ++unsolved;  // KDL's LMA solver stopped short here (its iteration limit)
        std::printf("  KDL did not solve worker %d at s = %.3f -+ %g\n", i + 1, s, h);
        continue;
      }
      const Eigen::VectorXd fd = (qb - qa) / (2.0 * h);
      // The base's rate over the same step is linear here (first-order
      // extrapolation), so only the arm's joints are compared.
      worst = std::max(worst, (fd.tail(fd.size() - nb) - tr.dq_ds[k][static_cast<size_t>(i)].tail(fd.size() - nb))
                                  .cwiseAbs()
                                  .maxCoeff());
      ++checked;
    }
  }
  EXPECT_GT(checked, 30);
  EXPECT_LE(unsolved, checked / 10);
  // KDL's solver stops within 1e-6 m and rad of the pose (a few 1e-6 rad in
  // the joints): over 2h = 2e-3 of s that is a few 1e-3 rad per unit s; the
  // difference's own error, O(h^2), is far smaller.
  EXPECT_LE(worst, 5e-3);
}

TEST_P(FormationTraceOf, TheShareIsTheLargestRateOverItsLimitAndTheNominalStaysWithinEveryLimit) {
  const Traced t = Load(GetParam());
  const FormationTrace tr = TraceFormation(*t.model, t.start_q, 0.02);
  const control::JointRateUse use = JointRateUseOf(*t.model, tr);
  ASSERT_EQ(use.use.size(), tr.dq_ds.size());
  double top = 0.0;
  for (size_t k = 0; k < use.use.size(); ++k) {
    double u = 0.0;
    for (const Eigen::VectorXd& r : tr.dq_ds[k]) {
      for (Eigen::Index j = 0; j < r.size(); ++j) u = std::max(u, std::abs(r(j)) / t.model->robot->joints()[j].velocity);
    }
    ASSERT_EQ(use.use[k], u) << "k = " << k;
    top = std::max(top, u);
  }
  EXPECT_LT(top, 1.0) << "the nominal program within every joint's limit at rate 1";
  EXPECT_GT(top, 0.1);
}

INSTANTIATE_TEST_SUITE_P(Cells, FormationTraceOf, ::testing::Values("paper.yaml", "five_ring.yaml"));

}  // namespace
}  // namespace safecell::sim
