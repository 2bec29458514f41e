// sim/plant_stage.h, stage 9: semi-implicit Euler of the commanded joint
// accelerations (the closed form over many steps), the velocity limit
// clamped and the position limit stopped at, each hit an event once per
// re-arm window, and the pinned-at-a-limit bookkeeping the divergence check reads.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "scenario/scenario.h"
#include "sim/cell_model.h"
#include "sim/plant_stage.h"
#include "tests/recording_sink.h"
#include "tests/test_util.h"

namespace safecell::sim {
namespace {

class PlantStageTest : public ::testing::Test {
 protected:
  PlantStageTest() : model(BuildCellModel(scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml")))) {
    const auto& joints = model->robot->joints();
    n = static_cast<int>(joints.size());
    RobotState r;
    r.q = Eigen::VectorXd(n);
    for (int j = 0; j < n; ++j) r.q(j) = 0.5 * (joints[static_cast<size_t>(j)].lower + joints[static_cast<size_t>(j)].upper);
    r.q_dot = Eigen::VectorXd::Zero(n);
    r.last_position_limit.assign(static_cast<size_t>(n), -std::numeric_limits<double>::infinity());
    r.last_velocity_limit = r.last_position_limit;
    robots.assign(2, r);
  }
  std::unique_ptr<CellModel> model;
  int n = 0;
  std::vector<RobotState> robots;
  testing::RecordingSink events;
};

TEST_F(PlantStageTest, ConstantAccelerationFollowsTheSemiImplicitEulerClosedForm) {
  PlantStage plant(*model);
  const double dt = model->dt, a = 0.01;  // small enough to stay inside every limit
  const std::vector<Eigen::VectorXd> y(2, Eigen::VectorXd::Constant(n, a));
  const Eigen::VectorXd q0 = robots[0].q;
  const int k = 200;
  for (int i = 1; i <= k; ++i) plant.Run(i * dt, y, &robots, &events);
  // q_dot_k = k a dt; q_k = q_0 + a dt^2 k (k + 1) / 2 (the velocity first, then the position).
  for (int j = 0; j < n; ++j) {
    EXPECT_NEAR(robots[0].q_dot(j), k * a * dt, 1e-15);
    EXPECT_NEAR(robots[0].q(j) - q0(j), a * dt * dt * k * (k + 1) / 2.0, 1e-14);
  }
  EXPECT_EQ(robots[1].q, robots[0].q);
  EXPECT_EQ(plant.limit_hits(), 0);
  EXPECT_TRUE(events.events.empty());
}

TEST_F(PlantStageTest, AVelocityLimitIsClampedAndReportedOncePerWindow) {
  PlantStage plant(*model);
  const double dt = model->dt;
  const auto& info = model->robot->joints()[0];
  std::vector<Eigen::VectorXd> y(2, Eigen::VectorXd::Zero(n));
  y[0](0) = 1e4;  // far beyond what the joint can follow
  const int steps = static_cast<int>(std::lround(3 * PlantStage::kRearm_s / dt));
  for (int i = 1; i <= steps; ++i) {
    robots[0].q(0) = 0.5 * (info.lower + info.upper);  // keep it away from its position limits
    plant.Run(i * dt, y, &robots, &events);
    ASSERT_LE(std::abs(robots[0].q_dot(0)), info.velocity);
  }
  EXPECT_DOUBLE_EQ(robots[0].q_dot(0), info.velocity);
  // Held at the limit without a break: one hit, not one per tick.
  EXPECT_EQ(events.Count(control::EventKind::kVelocityLimit), 1);
  EXPECT_EQ(plant.limit_hits(), 1);
  EXPECT_EQ(robots[1].q_dot.norm(), 0.0);  // the other robot untouched
}

TEST_F(PlantStageTest, APositionLimitStopsTheJointThereAndPinsIt) {
  PlantStage plant(*model);
  const double dt = model->dt;
  const auto& info = model->robot->joints()[1];
  robots[0].q(1) = info.upper - 1e-4;
  robots[0].q_dot(1) = 0.5 * info.velocity;
  std::vector<Eigen::VectorXd> y(2, Eigen::VectorXd::Zero(n));
  y[0](1) = 1.0;  // and it keeps pushing
  for (int i = 1; i <= 10; ++i) plant.Run(i * dt, y, &robots, &events);
  EXPECT_EQ(robots[0].q(1), info.upper);
  EXPECT_EQ(robots[0].q_dot(1), 0.0);
  EXPECT_EQ(events.Count(control::EventKind::kPositionLimit), 1);  // held there: one hit
  // Pinned since the first tick it reached the limit, while it pushes.
  const double reach = 1e-4 / (0.5 * info.velocity);
  EXPECT_NEAR(robots[0].pinned_since[1], std::ceil(reach / dt) * dt, dt + 1e-12);
  // Free again: the pin is released.
  robots[0].q(1) = info.upper - 0.1;
  y[0](1) = 0.0;
  plant.Run(11 * dt, y, &robots, &events);
  EXPECT_TRUE(std::isinf(robots[0].pinned_since[1]));
}

}  // namespace
}  // namespace safecell::sim
