// Hostile input to the scenario loader: duplicate keys, a second YAML
// document, integers out of range, absurd finite values, resource guards,
// every numeric field bounded (and the fields page the table), the parser's
// loop and the alias bomb found by the fuzzer, and the watchers' faults and
// sensor checked.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "scenario/field_bounds.h"
#include "scenario/scenario.h"
#include "tests/scenario/scenario_problems.h"
#include "tests/test_util.h"

namespace safecell::scenario {
namespace {

using namespace scenario_testing;  // Paper, Problems, ExpectOneProblem (scenario_problems.h)


// Silent acceptance, each refused with the field named (issue: hostile input).
TEST(HostileInput, DuplicateKeysAreAnErrorNotTheFirstValueWinning) {
  ExpectOneProblem(Paper() + "\nseed: 3\n", "seed", "given twice");
  ExpectOneProblem(testing::Replace(Paper(), "  k_o: 20.0", "  k_o: 20.0\n  k_o: 5.0"), "control.k_o", "given twice");
}

// After "---", after a document end "..." (CRLF lines too), and after a
// directive; a "---" inside a block scalar is text, not a document.
TEST(HostileInput, ASecondYamlDocumentIsAnError) {
  for (const std::string& tail : {std::string("\n---\nscenario: other\n"), std::string("\n...\nscenario: other\n"),
                                  std::string("\r\n...\r\n--- {scenario: other}\r\n"),
                                  std::string("\n...\n%YAML 1.2\n---\nscenario: other\n")}) {
    const auto p = Problems(Paper() + tail);
    ASSERT_EQ(p.size(), 1u) << tail;
    EXPECT_NE(p[0].find("second YAML document"), std::string::npos) << p[0];
  }
  const auto text = Problems(testing::Replace(Paper(), "scenario: paper", "scenario: paper\nnotes: |\n  ---\n  text"));
  ASSERT_EQ(text.size(), 1u);
  EXPECT_EQ(text[0].rfind("notes: unknown key", 0), 0u) << text[0];  // one document, with an unknown key
}

TEST(HostileInput, IntegerFieldsRejectOutOfRangeAndNonIntegersInsteadOfTruncating) {
  ExpectOneProblem(testing::Replace(Paper(), "delay_ticks: 1 ", "delay_ticks: 4294967297 "), "network.delay_ticks",
                   "[0, 1000]");
  ExpectOneProblem(testing::Replace(Paper(), "resolution: [640, 480]", "resolution: [640.9, 480]"),
                   "watchers[0].resolution[0]", "integer");
  ExpectOneProblem(testing::Replace(Paper(), "resolution: [640, 480]", "resolution: [640, 16.5]"),
                   "watchers[0].resolution[1]", "integer");
}

// Absurd but finite values: each refused, naming the range and why.
TEST(HostileInput, AbsurdFiniteValuesAreRefusedWithTheirRange) {
  ExpectOneProblem(testing::Replace(Paper(), "duration: 100.0", "duration: 1e300"), "duration", "[0, 86400]");
  ExpectOneProblem(testing::Replace(Paper(), "log_period: 0.01", "log_period: 1e300"), "log_period", "[0.0001, 60]");
  ExpectOneProblem(testing::Replace(Paper(), "  k1: 200.0", "  k1: 1e300"), "control.k1", "[0, 1e+06]");
  ExpectOneProblem(testing::Replace(Paper(), "floor_size: [16.0, 12.0]", "floor_size: [0.0, 12.0]"),
                   "cell.floor_size[0]", "[2, 200]");
  ExpectOneProblem(testing::Replace(Paper(), "{at: ps1, height: 1.10, move: 2.0}", "{at: ps1, height: -5, move: 2.0}"),
                   "task.waypoints[1].height", "[0, 3]");
  ExpectOneProblem(testing::Replace(Paper(), "fps: 30", "fps: 1e-9"), "watchers[0].fps", "[0.1, 1000]");
  ExpectOneProblem(testing::Replace(Paper(), "- {pause: 6.0}", "- {pause: 1e8}"), "operator.script[0].pause",
                   "[0, 86400]");
  ExpectOneProblem(testing::Replace(Paper(), "initial_estimate_error: {position: 0.05",
                                    "initial_estimate_error: {position: 1e300"),
                   "control.initial_estimate_error.position", "[0, 1]");
}

TEST(HostileInput, ResourceGuardsRefuseBeforeAnythingRuns) {
  // 10 h at 0.1 ms: 3.6e8 ticks.
  ExpectOneProblem(testing::Replace(testing::Replace(Paper(), "duration: 100.0", "duration: 36000"),
                                    "time_step: 0.001", "time_step: 0.0001"),
                   "duration", "1e8 ticks");
  // Robots stacked on one spot.
  ExpectOneProblem(testing::Replace(Paper(), "base_start: [-4.2557, 1.075]", "base_start: [-3.0, 3.0]"),
                   "robots.workers[1].base_start", "1.15 m");
}

// Every numeric field the scenarios read has a bound in the table, and the
// table's every entry is read by some scenario (scenarios/*.yaml, plus the
// optional sections written out below): no number goes unchecked, no
// bound is stale.
TEST(HostileInput, EveryNumericFieldHasABoundAndEveryBoundIsUsed) {
  namespace fs = std::filesystem;
  for (const auto& e : fs::directory_iterator(testing::SourcePath("scenarios"))) {
    if (e.path().extension() == ".yaml") LoadScenario(e.path().string());
  }
  // The optional fields no shipped scenario sets.
  std::string all = testing::Replace(PaperDeclaredZd(), "  lost_after: 0.5 ", "  link: {jitter: 0.02, drop_probability: 0.05}\n  lost_after: 0.5 ");
  all = testing::Replace(all, "psf_sigma_px: 0.6}", "psf_sigma_px: 0.6, pixel_samples: 2, drop_probability: 0.01,\n     faults: [{kind: dark, from: 10, to: 12}]}");
  all += "\nvalidation:\n  min_human_clearance: 0.1\n  ssm: {human_speed: 1.6, human_speed_near: 2.0, limb_speed: 2.0, "
         "reaction_time: 0.1, robot_deceleration: 1.0,"
         " intrusion: 0.1, position_uncertainty: 0.1, uncertainty_sigmas: 3, robot_uncertainty: 0.001}\n";
  // The protective layer's section, read only under method: protective.
  const std::string protective = testing::Replace(
      testing::ReadFile(testing::SourcePath("scenarios/head_on.yaml")), "\nsafety:\n",
      "\nsafety:\n  method: protective\n  protective: {v_human: 1.6, t_reaction: 0.25, "
      "brake_accel: 2, intrusion: 0.1, body_radius: 0.35, sigma_k: 3, z_d_min: 0.05, switch_margin: 0.2, "
      "release_margin: 0.3, release_hold: 1, release_horizon: 3, evade_speed: 0.5, evade_accel: 1, "
      "evade_gain: 2, response_time: 0.25, return_speed: 0.3, return_gain: 2, return_tol: 0.002, "
      "obstacle_clearance: 0.05, obstacle_rate: 2, envelope_margin: 0.1, base_drift_margin: 0.35}\n");
  ASSERT_NE(protective.find("base_drift_margin: 0.35"), std::string::npos);
  LoadScenarioFromString(protective, "protective.yaml", testing::SourcePath("scenarios"));
  // The shield's section, read only under method: shield (random_walk's; sigma_k above the cell's calibrated k).
  const std::string shield = testing::Replace(
      testing::ReadFile(testing::SourcePath("scenarios/random_walk.yaml")), "\nsafety:\n  method: shield\n",
      "\nsafety:\n  method: shield\n  shield: {human_speed: 1.6, human_speed_near: 2.0, limb_speed: 1.6, "
      "reach_radius: 0.825, sigma_k: 5, z_d_min: 0.1, t_reaction: 0.1, intrusion: 0.1, stop_decel: 2, "
      "stop_time_min: 0.1, brake_accel: 1, interval: 0.05, reserve_margin: 0.05, crawl_rate: 0.05, "
      "resume_margin: 0.1, resume_hold: 0.5, catch_up_rate: 3, catch_up_joint_fraction: 0.9, catch_up_accel: 1, "
      "envelope_margin: 0.1, base_drift_margin: 0.35}\n");
  ASSERT_NE(shield.find("crawl_rate: 0.05"), std::string::npos);
  LoadScenarioFromString(shield, "shield.yaml", testing::SourcePath("scenarios"));
  all = testing::Replace(all, "    - {name: load1, at: ps1, height: 0.85}",
                         "    - {name: load1, at: [-3.0, 1.8], height: 0.85, yaw_deg: 0}");
  all = testing::Replace(all, "{at: ps1, height: 0.85, dwell: 2.0, grasp: load1}",
                         "{at: [-3.0, 1.8], height: 0.85, yaw_deg: 0, dwell: 2.0, grasp: load1}");
  all = testing::Replace(all, "    - {name: w2, kind: waypoint, position: [-1.559, -2.630]}\n",
                         "    - {name: w2, kind: waypoint, position: [-1.559, -2.630]}\n  occluders:\n"
                         "    - {name: pillar, position: [1.75, 3.0], size: [0.4, 0.4, 3.0], yaw_deg: 10}\n");
  LoadScenarioFromString(all, "all_fields.yaml", testing::SourcePath("scenarios"));
  const auto unbounded = UnboundedFieldsSeen();
  for (const auto& p : unbounded) ADD_FAILURE() << p << " is read as a number but has no bound in scenario/field_bounds.cc";
  const auto used = BoundedFieldsSeen();
  for (const FieldBound& b : FieldBounds()) {
    EXPECT_TRUE(used.count(b.path)) << b.path << " has a bound but no scenario here reads it";
  }
}

// docs/SCENARIO_FIELDS.md is the table, as `safecell fields` prints it.
TEST(HostileInput, TheFieldsPageIsTheTable) {
  const std::string page = testing::ReadFile(testing::SourcePath("docs/SCENARIO_FIELDS.md"));
  EXPECT_EQ(page, FieldBoundsMarkdown()) << "regenerate: build/safecell fields > docs/SCENARIO_FIELDS.md";
}

// Found by tests/fuzz/fuzz_scenario (a timeout: 1.4 GB and counting): on
// ", x" yaml-cpp 0.7's LoadAll yields documents without end. The loader
// parses at most two documents, and answers at once.
TEST(HostileInput, TheParserCannotLoopOnAnInvalidStream) {
  for (const char* text : {", thede", "# a comment\n, thede", ",", ", a\n---\n, b"}) {
    const auto p = Problems(text);
    ASSERT_FALSE(p.empty()) << text;
    EXPECT_NE(p[0].find("(top level)"), std::string::npos) << p[0];
  }
}

// Found by tests/fuzz/fuzz_scenario (a timeout): the duplicate-key walk
// followed every alias, 4^levels nodes for an alias bomb, and looped on an
// alias of its own anchor. Each node is now visited once.
TEST(HostileInput, AnAliasBombOrASelfAliasIsWalkedOnce) {
  std::string bomb = Paper() + "\nbomb0: &b0 [x, x, x, x]\n";
  for (int i = 1; i <= 14; ++i) {  // 4^14 = 2.7e8 nodes if expanded
    bomb += "bomb" + std::to_string(i) + ": &b" + std::to_string(i) + " [*b" + std::to_string(i - 1) + ", *b" +
            std::to_string(i - 1) + ", *b" + std::to_string(i - 1) + ", *b" + std::to_string(i - 1) + "]\n";
  }
  const auto p = Problems(bomb);
  ASSERT_FALSE(p.empty());
  EXPECT_NE(p[0].find("unknown key"), std::string::npos) << p[0];
  const auto q = Problems(testing::ReadFile(testing::SourcePath("tests/fuzz/corpus/scenario/regression_alias_walk.yaml")));
  EXPECT_FALSE(q.empty());
}

TEST(HostileInput, AFieldsPatternReplacesEveryListIndexAndNothingElse) {
  EXPECT_EQ(FieldPattern("robots.workers[12].base[0]"), "robots.workers[].base[]");
  EXPECT_EQ(FieldPattern("operators[3].script[0].speed"), "operator.script[].speed");
  EXPECT_EQ(FieldPattern("a[x].b[].c[1"), "a[x].b[].c[1");
  EXPECT_EQ(FieldPattern("plain.key"), "plain.key");
}

// The watchers' faults and sensor: bad values named by their path, and the
// replaced `noise:` section says what replaced it.
TEST(HostileInput, CameraFaultsAndTheSensorAreChecked) {
  const std::string paper = PaperDeclaredZd();
  auto with_fault = [&](const std::string& fault) {
    return testing::Replace(paper, "psf_sigma_px: 0.6}", "psf_sigma_px: 0.6, faults: [" + fault + "]}");
  };
  ExpectOneProblem(with_fault("{kind: blink, from: 1, to: 2}"), "watchers[0].faults[0].kind", "'dark'");
  ExpectOneProblem(with_fault("{kind: dark, from: 3, to: 2}"), "watchers[0].faults[0].to", "later than from");
  ExpectOneProblem(testing::Replace(paper, "psf_sigma_px: 0.6}", "psf_sigma_px: 0.6, drop_probability: 1.5}"),
                   "watchers[0].drop_probability", "[0, 1]");
  ExpectOneProblem(testing::Replace(paper, "  lost_after: 0.5 ", "  noise: {read: 2.0}\n  lost_after: 0.5 "),
                   "perception.noise", "perception.sensor");
  ExpectOneProblem(testing::Replace(paper, "quantum_efficiency: 0.65", "quantum_efficiency: 1.3"),
                   "perception.sensor.quantum_efficiency", "[0, 1]");
  ExpectOneProblem(testing::Replace(paper, "bit_depth: 12", "bit_depth: 4"), "perception.sensor.bit_depth", "[8, 16]");
  // The shortest exposure must fit in every watcher's frame period (30 fps: 33.3 ms).
  const auto slow = Problems(testing::Replace(testing::Replace(paper, "exposure_min_ms: 0.02", "exposure_min_ms: 40"),
                                              "exposure_max_ms: 30.0", "exposure_max_ms: 50"));
  ASSERT_EQ(slow.size(), 2u);  // one per watcher, each named
  EXPECT_NE(slow[0].find("perception.sensor.exposure_min_ms: 40 ms is longer than watchers[0] (wa1)"), std::string::npos);
  EXPECT_NE(slow[1].find("watchers[1] (wa2)"), std::string::npos);
}

}  // namespace
}  // namespace safecell::scenario
