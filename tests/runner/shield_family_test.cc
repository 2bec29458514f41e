// The shield on scenario families, with ideal perception (so this is the
// shield, not the cameras), each run checked over its whole length
// (tests/runner/shield_family.h) and its verdict PASS: no
// critical contact (a moving robot or the carried load touching her), no
// ISO/TS 15066 violation by the verdict's own reach model, no robot or
// carried-load contact with the furniture beyond the plan, every
// standstill held by every joint (measured from the plant), and the task
// completed once she has gone. Families: every shipped scenario (the
// paper's under the shield too); the paper cell's crossing at several
// speeds and set-off times (the latest ones meet the last carry near DS,
// where the protective layer's evasion hit her); and random walks of
// several seeds (scenarios/random_walk.yaml), which walk into robots at
// standstill (standing contacts, reported, not judged).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>

#include "runner/run.h"
#include "scenario/scenario.h"
#include "tests/runner/shield_family.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

RunSummary RunShielded(scenario::ScenarioConfig c, const std::string& tag) {
  // paper.yaml sets method: paper; the others use the default, the shield.
  c.controller.method = control::SafetyMethod::kShield;
  c.perception.mode = "ideal";
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_shield_" + tag + "_" + std::to_string(getpid()))).string();
  RunSummary s = RunScenario(c, opt);
  fs::remove_all(opt.out_dir);
  return s;
}

void ExpectShieldedAndPassed(const RunSummary& s, const std::string& replay) {
  ExpectShielded(s, replay);
  ASSERT_TRUE(s.verdict.pass) << replay;
  const double eff = s.completion_time_s > 0.0 ? s.nominal_completion_time_s / s.completion_time_s : 0.0;
  std::printf("  %-60s efficiency %.3f, %ld failsafes, held %.1f s, standing contacts %ld + %ld\n", replay.c_str(), eff,
              s.shield.failsafes, s.shield.standstill_s, s.contacts.at("robot-human").standing,
              s.contacts.at("load-human").standing);
}

class ShieldOnShippedScenarios : public ::testing::TestWithParam<std::string> {};

TEST_P(ShieldOnShippedScenarios, KeepsEveryMovingRobotOutOfHerReachAndFinishesTheTask) {
  const std::string name = GetParam();
  const RunSummary s = RunShielded(scenario::LoadScenario(testing::SourcePath("scenarios/" + name + ".yaml")), name);
  ExpectShieldedAndPassed(s, "safecell run scenarios/" + name + ".yaml --perception ideal --set safety.method=shield");
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ShieldOnShippedScenarios,
                         ::testing::Values("paper", "stands_on_path", "head_on", "from_behind", "sudden_entry",
                                           "waits_near_path", "beside_station", "two_operators", "five_ring",
                                           "lossy_network"));

using Crossing = std::tuple<double, double>;  // her speed (m/s), the pause before she sets off (s)
class ShieldOnCrossings : public ::testing::TestWithParam<Crossing> {};

TEST_P(ShieldOnCrossings, KeepsEveryMovingRobotOutOfHerReach) {
  const auto& [speed, pause] = GetParam();
  char v[32], p[32];
  std::snprintf(v, sizeof(v), "%g", speed);
  std::snprintf(p, sizeof(p), "%g", pause);
  const scenario::ScenarioConfig c = scenario::LoadScenario(
      testing::SourcePath("scenarios/paper.yaml"),
      {{"operator.script[5].speed", v}, {"operator.script[4].pause", p}});
  const RunSummary s = RunShielded(c, std::string("crossing_") + v + "_" + p);
  ExpectShieldedAndPassed(s, std::string("paper.yaml speed ") + v + " pause " + p);
}

INSTANTIATE_TEST_SUITE_P(PaperCell, ShieldOnCrossings,
                         ::testing::Values(Crossing{0.9, 30.0}, Crossing{1.6, 40.0}, Crossing{2.0, 44.0},
                                           Crossing{1.3, 45.5}, Crossing{1.9, 45.4}));

class ShieldOnRandomWalks : public ::testing::TestWithParam<int> {};

TEST_P(ShieldOnRandomWalks, KeepsEveryMovingRobotOutOfHerReachAndFinishesTheTask) {
  const std::string seed = std::to_string(GetParam());
  const scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/random_walk.yaml"),
                                                            {{"operator.random_walk.seed", seed}});
  const RunSummary s = RunShielded(c, "walk_" + seed);
  ExpectShieldedAndPassed(s, "random_walk.yaml seed " + seed);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ShieldOnRandomWalks, ::testing::Values(3, 101, 2024, 77777));

}  // namespace
}  // namespace safecell::runner
