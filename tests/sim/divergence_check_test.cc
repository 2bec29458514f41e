// Divergence that does not wait for NaN (sim/divergence_check.h): a finite
// runaway task error, a joint pinned at its limit, a base off the floor each
// end the run; a healthy run's excursions do not.
#include "sim/divergence_check.h"

#include <gtest/gtest.h>

#include <limits>

#include "sim/cell_model.h"
#include "tests/test_util.h"

namespace safecell::sim {
namespace {

struct Cell {
  Cell() {
    scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
    model = BuildCellModel(c);
    const int n = model->robot->num_joints();
    robots.resize(3);
    for (auto& r : robots) {
      r.q = Eigen::VectorXd::Zero(n);
      r.q_dot = Eigen::VectorXd::Zero(n);
      r.pinned_since.assign(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
    }
  }
  std::unique_ptr<CellModel> model;
  std::vector<RobotState> robots;
};

TEST(DivergenceCheck, ARunawayTaskErrorEndsTheRunAfterItsHoldTime) {
  Cell cell;
  DivergenceCheck check(*cell.model);
  const double dt = 1e-3;
  // A healthy run: 0.47 at worst (the paper cell with the watchers), and a
  // spike above the threshold shorter than the hold.
  for (int k = 0; k < 10000; ++k) EXPECT_NO_THROW(check.Check(k * dt, 0.47, cell.robots));
  for (int k = 10000; k < 10400; ++k) EXPECT_NO_THROW(check.Check(k * dt, 30.0, cell.robots));
  for (int k = 10400; k < 10500; ++k) EXPECT_NO_THROW(check.Check(k * dt, 0.1, cell.robots));
  // 30 m for longer than the hold: the finite runaway of a 1e300 gain.
  bool thrown = false;
  for (int k = 10500; k < 12000 && !thrown; ++k) {
    try {
      check.Check(k * dt, 30.0, cell.robots);
    } catch (const SimulationError& e) {
      thrown = true;
      EXPECT_GE(k * dt - 10.5, DivergenceCheck::kHold_s - 1e-9);
      EXPECT_NE(std::string(e.what()).find("diverged"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(thrown);
}

TEST(DivergenceCheck, AJointHeldAtItsLimitEndsTheRun) {
  Cell cell;
  DivergenceCheck check(*cell.model);
  cell.robots[1].pinned_since[4] = 10.0;
  EXPECT_NO_THROW(check.Check(11.9, 0.0, cell.robots));
  EXPECT_THROW(check.Check(12.0, 0.0, cell.robots), SimulationError);
}

TEST(DivergenceCheck, ABaseOffTheFloorEndsTheRun) {
  Cell cell;
  DivergenceCheck check(*cell.model);
  cell.robots[2].q(0) = 8.4;  // the 16 m floor's edge at 8 m, plus 0.4
  EXPECT_NO_THROW(check.Check(1.0, 0.0, cell.robots));
  cell.robots[2].q(0) = 8.6;
  EXPECT_THROW(check.Check(1.0, 0.0, cell.robots), SimulationError);
}

}  // namespace
}  // namespace safecell::sim
