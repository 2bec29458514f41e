// Two persons in one cell (scenarios/two_operators.yaml, ideal perception):
// each is a body of her own in the world, each has her own estimate, and
// the leader's shield answers to both: each person is, for a while, the one
// that binds it (the smallest slack of its verification).
#include <gtest/gtest.h>

#include <cmath>

#include "control/shield.h"
#include "sim/cell_simulation.h"
#include "tests/test_util.h"

namespace safecell::sim {
namespace {

TEST(TwoPersons, EachBindsTheLeaderInTurn) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/two_operators.yaml"));
  c.perception.mode = safecell::scenario::PerceptionMode::kIdeal;
  c.validation.enabled = false;
  control::NullEventSink events;
  CellSimulation sim(c, c.seed, &events);
  ASSERT_EQ(sim.num_persons(), 2);
  ASSERT_NE(sim.world(), nullptr);
  EXPECT_EQ(sim.world()->num_persons(), 2);
  long bound_by[2] = {0, 0};
  long checked = 0;
  ASSERT_NE(dynamic_cast<const control::Shield*>(&sim.controller().safety()), nullptr);  // the default method
  const long ticks = std::lround(c.duration / c.time_step);
  for (long k = 0; k <= ticks; ++k) {
    sim.Evaluate();
    const control::SafetyStatus& st = sim.controller().safety().status();
    ASSERT_EQ(sim.person_estimates().size(), 2u);
    // Ideal perception: each estimate is her own truth.
    for (int p = 0; p < 2; ++p) {
      ASSERT_EQ(sim.operator_estimate(p).p_WO, sim.operator_truth(p).p_WC) << "tick " << k;
    }
    if (st.binding_person >= 0 && st.mode != control::SafetyMode::kNominal) {
      ASSERT_LT(st.binding_person, 2);
      ++bound_by[st.binding_person];
    }
    // The binding person is one the leader has a valid estimate of.
    if (st.binding_person >= 0 && k % 100 == 0) {
      EXPECT_TRUE(sim.operator_estimate(st.binding_person).valid) << "t = " << sim.time();
      ++checked;
    }
    if (k < ticks) sim.Advance();
  }
  std::printf("ticks bound by ana %ld, by ben %ld; %ld ticks checked\n", bound_by[0], bound_by[1], checked);
  EXPECT_GT(bound_by[0], 1000) << "ana never held the formation";
  EXPECT_GT(bound_by[1], 1000) << "ben never held the formation";
  EXPECT_GT(checked, 100);
}

}  // namespace
}  // namespace safecell::sim
