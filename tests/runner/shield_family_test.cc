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
// where the protective layer's evasion hit her); a person working beside
// the depositing station at three spots; and random walks of
// several seeds (scenarios/random_walk.yaml), which walk into robots at
// standstill (standing contacts, reported, not judged).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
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
  c.perception.mode = safecell::scenario::PerceptionMode::kIdeal;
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
              s.shield.failsafes, s.shield.standstill_s, s.contacts.at(twin::ContactKind::kRobotHuman).standing,
              s.contacts.at(twin::ContactKind::kLoadHuman).standing);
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

// A person working close beside the depositing station while the formation
// deposits there (the arms and bases pass within her reach): the formation
// holds still while she is within reach, not creeping at mm/s beside her;
// her spot around DS and how long she stays vary.
using NearTheArm = std::tuple<double, double, double>;  // her spot (x, y), how long she stays (s)
class ShieldNearTheArm : public ::testing::TestWithParam<NearTheArm> {};

TEST_P(ShieldNearTheArm, HoldsStillWhileSheIsWithinReachAndFinishesWhenSheLeaves) {
  const auto& [x, y, stay] = GetParam();
  char spot[64], pause[32];
  std::snprintf(spot, sizeof(spot), "[%g, %g]", x, y);
  std::snprintf(pause, sizeof(pause), "%g", stay);
  const scenario::ScenarioConfig c = scenario::LoadScenario(
      testing::SourcePath("scenarios/beside_station.yaml"),
      {{"operator.script[1].walk_to", spot}, {"operator.script[2].pause", pause}});
  const RunSummary s = RunShielded(c, std::string("near_arm_") + spot);
  ExpectShieldedAndPassed(s, std::string("beside_station.yaml at ") + spot + " for " + pause + " s");
  EXPECT_GT(s.shield.standstill_s, 1.0) << "she was within reach of the deposit: the formation held";
}

INSTANTIATE_TEST_SUITE_P(BesideDs, ShieldNearTheArm,
                         ::testing::Values(NearTheArm{3.65, 0.65, 60.0}, NearTheArm{3.0, 1.0, 30.0},
                                           NearTheArm{4.0, -0.2, 45.0}));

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

namespace safecell::runner {
namespace {

// A test scenario of two persons with the watchers, run for `duration`
// seconds; its events with it.
struct WatchedRun {
  RunSummary s;
  std::vector<testing::Event> events;
};
WatchedRun RunWithTheWatchers(const std::string& name, double duration) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("tests/scenarios/" + name + ".yaml"));
  c.duration = duration;
  EXPECT_EQ(c.perception.mode, scenario::PerceptionMode::kWatchers);
  RunOptions opt;
  opt.out_dir =
      (std::filesystem::temp_directory_path() / ("safecell_" + name + "_" + std::to_string(getpid()))).string();
  WatchedRun r{RunScenario(c, opt), {}};
  r.events = testing::ReadEvents(opt.out_dir + "/events.csv");
  std::filesystem::remove_all(opt.out_dir);
  return r;
}

// Two persons walking at random, seen by the watchers (a sweep's find,
// tests/scenarios/two_walkers_track_reborn.yaml): with the watchers of the
// fifteenth to seventeenth sessions the shield committed its failsafe for
// ben at 22.38 s and, while the robots braked, his track was born again from
// one view (his covariance's trace 9e-4 -> 0.19 m^2, his error 2 cm);
// judged by the grown Z_d, a wheel braking at 0.04 m/s 1.64 m from his hand
// was an SSM violation. The rule that fixed it (a committed stop is judged
// by the Z_d it was committed with) is held by
// ValidationStageTest.ACommittedStopIsJudgedByTheZdItWasCommittedWith; since
// the eighteenth session's bias model his track is not reborn there (the
// failsafe comes at 22.28 s), and the walk stays a regression of the verdict
// on two walkers who make the shield stop: a stop committed while he is
// near, no SSM violation, no false belief, no critical contact.
TEST(CommittedStop, TwoWalkersWhoMakeTheShieldStopPass) {
  const WatchedRun r = RunWithTheWatchers("two_walkers_track_reborn", 23.0);
  int committed = 0;
  for (const auto& e : r.events) committed += e.kind == "transition" && e.detail.find("->failsafe") != std::string::npos && e.t > 1.0;
  EXPECT_GE(committed, 2) << "the shield's stops this walk is about";
  EXPECT_EQ(r.s.ssm.violations, 0);
  EXPECT_EQ(r.s.belief_events, 0);
  EXPECT_EQ(r.s.contacts.at(twin::ContactKind::kRobotHuman).critical, 0);
  EXPECT_EQ(r.s.z_d_check.uncovered, 0) << "no error over Z_d where a margin was smaller";
}

// Two persons walking at random with the watchers (a sweep's find,
// tests/scenarios/two_walkers_one_leaving.yaml): one leaves by the floor's
// edge with a wide covariance while the other walks beside a moving base,
// tracked to 2 cm. Each person's pairs are judged with her own Z_d: no SSM
// violation; with the largest Z_d for every pair, one (margin -0.024 m).
TEST(PerPersonZd, AnotherPersonsUncertaintyIsNoneAboutHer) {
  const WatchedRun r = RunWithTheWatchers("two_walkers_one_leaving", 55.0);
  EXPECT_EQ(r.s.ssm.violations, 0);
  EXPECT_EQ(r.s.belief_events, 0);
  EXPECT_EQ(r.s.z_d_check.uncovered, 0);
}

}  // namespace
}  // namespace safecell::runner
