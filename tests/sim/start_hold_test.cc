// The cell's start hold (control/start_gate.h) on the paper cell and the
// random-walk cell, over several seeds (each seed draws every agent's prior
// error anew, 5 cm / 0.05 rad): while the gate is closed no joint of any
// robot moves (q_dot exactly zero, from the plant), the gate opens once the
// agents agree (well within a second at the paper's gains), the task's
// clock starts there, and the start is smooth: the task error stays within
// millimetres where, without the hold, the same priors throw the formation
// several centimetres (the transient that dragged a tool over ps1's edge).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>

#include "sim/cell_simulation.h"
#include "tests/recording_sink.h"
#include "tests/test_util.h"

namespace safecell::sim {
namespace {

scenario::ScenarioConfig Cell(const std::string& file, bool hold) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/" + file));
  c.perception.mode = safecell::scenario::PerceptionMode::kIdeal;
  c.world_enabled = false;
  c.validation.enabled = false;
  c.controller.start.enabled = hold;
  return c;
}

struct StartFigures {
  double opened_at = -1.0;           // s
  double max_speed_held = 0.0;       // rad/s or m/s, over the closed ticks
  double max_task_error = 0.0;       // m (norm), over the first `horizon` s after the start
  double s_n_at_open = -1.0;         // the governor's nominal timing on the gate's first open tick
};

StartFigures RunStart(const scenario::ScenarioConfig& c, std::uint64_t seed, double horizon) {
  CellSimulation sim(c, seed, nullptr);
  StartFigures f;
  const long n = std::lround(3.0 / sim.dt());
  for (long k = 0; k <= n; ++k) {
    sim.Evaluate();
    const control::StartGate& gate = sim.controller().start_gate();
    if (!gate.open()) {
      for (const RobotState& r : sim.robots()) f.max_speed_held = std::max(f.max_speed_held, r.q_dot.cwiseAbs().maxCoeff());
    } else {
      if (f.opened_at < 0.0) {
        f.opened_at = gate.opened_at();
        f.s_n_at_open = sim.controller().safety().status().s_n;
      }
      if (sim.time() <= f.opened_at + horizon) f.max_task_error = std::max(f.max_task_error, sim.TaskError());
    }
    sim.Advance();
  }
  return f;
}

using Case = std::tuple<std::string, std::uint64_t>;
class StartHold : public ::testing::TestWithParam<Case> {};

TEST_P(StartHold, HoldsEveryJointUntilTheAgentsAgreeThenStartsSmoothly) {
  const auto& [file, seed] = GetParam();
  const StartFigures held = RunStart(Cell(file, true), seed, 2.0);
  const StartFigures free = RunStart(Cell(file, false), seed, 2.0);
  std::printf("  %s seed %llu: gate open at %.3f s; task error <= %.2e m (without the hold %.2e m)\n", file.c_str(),
              static_cast<unsigned long long>(seed), held.opened_at, held.max_task_error, free.max_task_error);
  ASSERT_GT(held.opened_at, 0.0) << "the gate never opened";
  EXPECT_LT(held.opened_at, 1.5);
  EXPECT_EQ(held.max_speed_held, 0.0) << "a joint moved while the gate was closed";
  // The task's clock starts at the gate: s_n is at most one tick old there.
  EXPECT_LE(held.s_n_at_open, 1e-3 + 1e-12);
  // 1 mm residuals and k_sigma = 10 leave a few mm of transient at most; the
  // same priors without the hold throw the formation by centimetres.
  EXPECT_LT(held.max_task_error, 5e-3);
  EXPECT_GT(free.max_task_error, 2e-2);
  EXPECT_EQ(free.opened_at, 0.0);
}

// Seeds whose start grazed ps1 before the hold (two of the 200-run
// crossing sweep's, two of the 500-run random-walk sweep's), and plain
// seeds of both cells.
INSTANTIATE_TEST_SUITE_P(Seeds, StartHold,
                         ::testing::Values(Case{"paper.yaml", 7}, Case{"paper.yaml", 447715601}, Case{"paper.yaml", 107325930},
                                           Case{"random_walk.yaml", 1809072883}, Case{"random_walk.yaml", 2132734113},
                                           Case{"random_walk.yaml", 5}));

TEST(StartHold, WithoutPriorErrorTheGateOpensAfterTheFirstTick) {
  scenario::ScenarioConfig c = Cell("paper.yaml", true);
  c.initial_error_position = 0.0;
  c.initial_error_orientation = 0.0;
  const StartFigures f = RunStart(c, 7, 1.0);
  EXPECT_NEAR(f.opened_at, 1e-3, 1e-12);
}

TEST(StartHold, AGateThatCannotOpenKeepsTheRobotsHeldAndSaysSo) {
  scenario::ScenarioConfig c = Cell("paper.yaml", true);
  c.controller.start.tolerance = 1e-12;  // the sign-based estimator chatters above this
  c.controller.start.timeout = 1.0;
  testing::RecordingSink events;
  CellSimulation sim(c, 7, &events);
  const long n = std::lround(2.0 / sim.dt());
  double max_speed = 0.0;
  for (long k = 0; k <= n; ++k) {
    sim.Evaluate();
    for (const RobotState& r : sim.robots()) max_speed = std::max(max_speed, r.q_dot.cwiseAbs().maxCoeff());
    sim.Advance();
  }
  EXPECT_FALSE(sim.controller().start_gate().open());
  EXPECT_EQ(max_speed, 0.0);
  EXPECT_EQ(sim.controller().safety().status().s_n, 0.0);
  EXPECT_EQ(events.Count(control::EventKind::kStartHeld), 1);
}

}  // namespace
}  // namespace safecell::sim
