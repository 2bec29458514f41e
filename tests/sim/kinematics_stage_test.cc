// sim/kinematics_stage.h, stage 2: what each worker is told of itself is
// its robot's kinematics at this tick: x against the tool frame, the
// analytical Jacobian and J_dot q_dot against central finite differences of
// x along the joint motion, the stacked x, and the tool at the last link frame.
#include <gtest/gtest.h>

#include <random>

#include "scenario/scenario.h"
#include "sim/cell_builder.h"
#include "sim/cell_model.h"
#include "sim/kinematics_stage.h"
#include "tests/test_util.h"

namespace safecell::sim {
namespace {

using control::Vector6;

class KinematicsStageTest : public ::testing::Test {
 protected:
  KinematicsStageTest() : model(BuildCellModel(scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml")))) {
    stage = std::make_unique<KinematicsStage>(*model);
    robots = SolveStartConfigurations(*model, stage.get());
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    for (auto& r : robots) {
      for (Eigen::Index j = 0; j < r.q_dot.size(); ++j) r.q_dot(j) = u(rng);
    }
  }
  // Robot i's x at q + s q_dot (the same stage, so the ZYX chart's branch is kept).
  Vector6 XAt(size_t i, double s) {
    std::vector<RobotState> moved = robots;
    moved[i].q += s * robots[i].q_dot;
    stage->Run(0.0, moved, nullptr);
    return stage->output().kin[i].x;
  }
  std::unique_ptr<CellModel> model;
  std::unique_ptr<KinematicsStage> stage;
  std::vector<RobotState> robots;
};

TEST_F(KinematicsStageTest, EachWorkerSeesItsOwnRobotsKinematics) {
  stage->Run(0.0, robots, nullptr);
  const KinematicsOutput out = stage->output();
  ASSERT_EQ(out.kin.size(), robots.size());
  ASSERT_EQ(out.x.size(), 6 * static_cast<Eigen::Index>(robots.size()));
  for (size_t i = 0; i < robots.size(); ++i) {
    const auto& k = out.kin[i];
    EXPECT_EQ(out.x.segment<6>(6 * static_cast<Eigen::Index>(i)), k.x);
    EXPECT_EQ(out.sensors[i].x, k.x);
    EXPECT_EQ(out.sensors[i].J, k.J_analytic);
    EXPECT_EQ(out.sensors[i].Jdot_qdot, k.Jdot_qdot);
    EXPECT_EQ(out.sensors[i].q, robots[i].q);
    EXPECT_EQ(out.sensors[i].q_dot, robots[i].q_dot);
    EXPECT_LT((k.x.head<3>() - k.X_WE.translation()).norm(), 1e-12);
    EXPECT_FALSE(stage->EvalLinkPoses(static_cast<int>(i)).empty());
  }
}

TEST_F(KinematicsStageTest, JacobianAndItsRateMatchFiniteDifferencesAlongTheMotion) {
  stage->Run(0.0, robots, nullptr);
  const KinematicsOutput out = stage->output();
  const double h = 1e-5;
  for (size_t i = 0; i < robots.size(); ++i) {
    const Vector6 x_plus = XAt(i, h), x_minus = XAt(i, -h), x0 = XAt(i, 0.0);
    // x_dot = J_A q_dot: central differences, O(h^2) ~ 1e-10 with |q_dot| <= 0.3.
    const Vector6 fd_rate = (x_plus - x_minus) / (2 * h);
    EXPECT_LT((fd_rate - out.kin[i].J_analytic * robots[i].q_dot).norm(), 1e-8) << "robot " << i;
    // Along q(s) = q + s q_dot (q_ddot = 0): x_ddot = J_dot q_dot.
    const Vector6 fd_acc = (x_plus - 2 * x0 + x_minus) / (h * h);
    EXPECT_LT((fd_acc - out.kin[i].Jdot_qdot).norm(), 1e-3 * (1.0 + out.kin[i].Jdot_qdot.norm())) << "robot " << i;
  }
}

}  // namespace
}  // namespace safecell::sim
