// The validation stage in whole runs: what the summary, the time series and
// the verdict say when a person is touched, when she stands on a carry's
// path or beside a station, and that the motion bound that skips queries
// keeps every reported minimum exact.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "runner/run.h"
#include "scenario/scenario.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

struct Ran {
  RunSummary s;
  nlohmann::json summary;
  testing::Csv csv;
  std::string events, timeseries;
};

Ran RunIt(scenario::ScenarioConfig c, const std::string& tag, std::optional<double> duration = std::nullopt) {
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_validation_" + tag + "_" + std::to_string(getpid()))).string();
  opt.duration = duration;
  Ran r;
  r.s = RunScenario(c, opt);
  r.summary = nlohmann::json::parse(testing::ReadFile(opt.out_dir + "/summary.json"));
  r.csv = testing::ReadCsv(opt.out_dir + "/timeseries.csv", {"state", "clr_pair_a", "clr_pair_b"});
  r.events = testing::ReadFile(opt.out_dir + "/events.csv");
  r.timeseries = testing::ReadFile(opt.out_dir + "/timeseries.csv");
  EXPECT_TRUE(fs::exists(opt.out_dir + "/worst_clearance.png"));
  EXPECT_TRUE(fs::exists(opt.out_dir + "/scenario.resolved.yaml"));
  fs::remove_all(opt.out_dir);
  return r;
}

scenario::ScenarioConfig Load(const std::string& name) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/" + name));
  c.perception.mode = safecell::scenario::PerceptionMode::kIdeal;
  return c;
}

// Without the safety layer an operator standing where the first carry turns
// is hit: a negative true clearance, SSM violations the leader does not
// believe, and a FAIL verdict that names them.
TEST(ValidationRun, APersonHitByARobotIsAFailWithTheNumbers) {
  scenario::ScenarioConfig c = Load("paper.yaml");
  c.controller.safety.enabled = false;
  c.persons[0].script.start = Eigen::Vector2d(1.0, -0.5);
  c.persons[0].script.actions = {{twin::OperatorAction::Kind::kPause, {}, 1.0, 100.0, "stand in the path"}};
  const Ran r = RunIt(c, "hit", 25.0);
  ASSERT_TRUE(r.s.clearance.ran);
  ASSERT_TRUE(r.s.clearance.human.value.has_value());
  EXPECT_LT(*r.s.clearance.human.value, 0.0);
  EXPECT_GT(r.s.ssm.violations, 0);
  EXPECT_GT(r.s.belief_events, 0);  // always nominal: the leader believes her safe
  EXPECT_FALSE(r.s.verdict.pass);
  EXPECT_EQ(r.summary["verdict"]["result"], "FAIL");
  int failed = 0;
  for (const auto& cr : r.summary["verdict"]["criteria"]) failed += cr["pass"].is_boolean() && !cr["pass"].get<bool>();
  EXPECT_GE(failed, 4);  // contact, clearance, SSM, belief vs truth
  EXPECT_NE(r.events.find(",ssm_violation,"), std::string::npos);
  EXPECT_NE(r.events.find(",belief_vs_truth,"), std::string::npos);
  // The time series shows the overlap, with the pair.
  double worst = 1e9;
  for (size_t k = 0; k < r.csv.rows(); ++k) {
    const double v = r.csv["clr_human"][k];
    if (std::isfinite(v)) worst = std::min(worst, v);
  }
  EXPECT_LT(worst, 0.0);
}

// Skipping queries when the motion bound proves nothing can matter gives the
// same minima, violations and verdict as querying every tick.
TEST(ValidationRun, TheMotionBoundKeepsEveryMinimumExact) {
  scenario::ScenarioConfig c = Load("stands_on_path.yaml");
  scenario::ScenarioConfig every = c;
  every.validation.every_tick = true;
  const Ran a = RunIt(c, "bound", 20.0), b = RunIt(every, "every", 20.0);
  EXPECT_LT(a.s.clearance.ticks_checked, b.s.clearance.ticks_checked);
  EXPECT_EQ(b.s.clearance.ticks_bounded, 0);
  ASSERT_TRUE(a.s.clearance.human.value && b.s.clearance.human.value);
  EXPECT_DOUBLE_EQ(*a.s.clearance.human.value, *b.s.clearance.human.value);
  EXPECT_DOUBLE_EQ(*a.s.clearance.human.t, *b.s.clearance.human.t);
  for (const auto& [name, e] : b.s.clearance.per_robot) {
    ASSERT_TRUE(e.value) << name;
    EXPECT_DOUBLE_EQ(*a.s.clearance.per_robot.at(name).value, *e.value) << name;
  }
  ASSERT_TRUE(a.s.clearance.station.value && b.s.clearance.station.value);
  EXPECT_DOUBLE_EQ(*a.s.clearance.station.value, *b.s.clearance.station.value);
  EXPECT_EQ(a.s.ssm.violations, b.s.ssm.violations);
  ASSERT_TRUE(a.s.ssm.worst_margin && b.s.ssm.worst_margin);
  EXPECT_DOUBLE_EQ(*a.s.ssm.worst_margin, *b.s.ssm.worst_margin);
  EXPECT_DOUBLE_EQ(a.s.ssm.violation_time_s, b.s.ssm.violation_time_s);
  EXPECT_EQ(a.s.verdict.pass, b.s.verdict.pass);
}

// With two persons, each one's own minimum (summary.json's per_person) is
// exact too: the bound skips a tick only when every person's pair with the
// mover stays above her own minimum so far, not just the run's.
TEST(ValidationRun, TheMotionBoundKeepsEachPersonsMinimumExact) {
  scenario::ScenarioConfig c = Load("two_operators.yaml");
  scenario::ScenarioConfig every = c;
  every.validation.every_tick = true;
  const Ran a = RunIt(c, "bound2", 40.0), b = RunIt(every, "every2", 40.0);
  EXPECT_LT(a.s.clearance.ticks_checked, b.s.clearance.ticks_checked);
  ASSERT_EQ(a.s.clearance.per_person.size(), 2u);
  ASSERT_EQ(b.s.clearance.per_person.size(), 2u);
  for (size_t p = 0; p < 2; ++p) {
    const auto& [name, e] = b.s.clearance.per_person[p];
    ASSERT_TRUE(e.value && a.s.clearance.per_person[p].second.value) << name;
    EXPECT_DOUBLE_EQ(*a.s.clearance.per_person[p].second.value, *e.value) << name;
    EXPECT_DOUBLE_EQ(*a.s.clearance.per_person[p].second.t, *e.t) << name;
  }
  ASSERT_TRUE(a.s.clearance.human.value && b.s.clearance.human.value);
  EXPECT_DOUBLE_EQ(*a.s.clearance.human.value, *b.s.clearance.human.value);
  EXPECT_EQ(a.s.ssm.violations, b.s.ssm.violations);
}

// Each mover group on its own bound (a tick queries only the robots and the
// load that could matter, the others keep their answers): every extreme the
// summary reports equals an every-tick run's, over cells of 3 and 5 robots
// with a walk, a standing person and a ring.
class MotionBoundPerGroup : public ::testing::TestWithParam<std::pair<const char*, double>> {};

TEST_P(MotionBoundPerGroup, EveryExtremeEqualsAnEveryTickRun) {
  const auto [file, duration] = GetParam();
  scenario::ScenarioConfig c = Load(file);
  // A log row each second: the log's whole queries are then rare, and the
  // bound alone must keep the extremes exact between them.
  c.log_period = 1.0;
  scenario::ScenarioConfig every = c;
  every.validation.every_tick = true;
  const std::string tag = std::string("group_") + std::to_string(static_cast<int>(duration));
  const Ran a = RunIt(c, tag + "_bound", duration), b = RunIt(every, tag + "_every", duration);
  EXPECT_LT(a.s.clearance.ticks_checked, b.s.clearance.ticks_checked);
  auto same = [&](const RunSummary::Extreme& x, const RunSummary::Extreme& y, const std::string& what) {
    ASSERT_EQ(x.value.has_value(), y.value.has_value()) << what;
    if (!x.value) return;
    EXPECT_DOUBLE_EQ(*x.value, *y.value) << what;
    EXPECT_DOUBLE_EQ(*x.t, *y.t) << what;
    EXPECT_EQ(x.body_a, y.body_a) << what;
    EXPECT_EQ(x.body_b, y.body_b) << what;
  };
  same(a.s.clearance.human, b.s.clearance.human, "human");
  same(a.s.clearance.human_moving, b.s.clearance.human_moving, "human_moving");
  same(a.s.clearance.load, b.s.clearance.load, "load");
  same(a.s.clearance.station, b.s.clearance.station, "station");
  same(a.s.clearance.load_station, b.s.clearance.load_station, "load_station");
  for (const auto& [name, e] : b.s.clearance.per_robot) same(a.s.clearance.per_robot.at(name), e, name);
  ASSERT_EQ(a.s.clearance.per_person.size(), b.s.clearance.per_person.size());
  for (size_t p = 0; p < b.s.clearance.per_person.size(); ++p) {
    same(a.s.clearance.per_person[p].second, b.s.clearance.per_person[p].second, b.s.clearance.per_person[p].first);
  }
  ASSERT_EQ(a.s.ssm.worst_margin.has_value(), b.s.ssm.worst_margin.has_value());
  if (b.s.ssm.worst_margin) {
    EXPECT_DOUBLE_EQ(*a.s.ssm.worst_margin, *b.s.ssm.worst_margin);
  }
  EXPECT_EQ(a.s.ssm.violations, b.s.ssm.violations);
  EXPECT_DOUBLE_EQ(a.s.ssm.violation_time_s, b.s.ssm.violation_time_s);
  EXPECT_EQ(a.s.belief_events, b.s.belief_events);
  EXPECT_EQ(a.s.verdict.pass, b.s.verdict.pass);
  // The log's rows are whole queries: the same numbers in both.
  EXPECT_EQ(a.timeseries, b.timeseries);
  EXPECT_EQ(a.events, b.events);
}

INSTANTIATE_TEST_SUITE_P(Cells, MotionBoundPerGroup,
                         ::testing::Values(std::make_pair("random_walk.yaml", 60.0),
                                           std::make_pair("five_ring.yaml", 40.0),
                                           std::make_pair("waits_near_path.yaml", 50.0)));

// A person on the path of the first carry, under the paper's law: its
// centroid distance lets a base come within S_p; the report says so. (The
// protective layer, the scenario's own method, keeps her safe: the scenario
// family's tests in protective_family_test.cc.)
TEST(ValidationRun, APersonStandingOnTheCarrysPathIsFlaggedUnderThePapersLaw) {
  scenario::ScenarioConfig c = Load("stands_on_path.yaml");
  c.controller.method = control::SafetyMethod::kPaper;
  const Ran r = RunIt(c, "stands");
  ASSERT_TRUE(r.s.clearance.human.value);
  EXPECT_GT(r.s.ssm.violations, 0);
  EXPECT_GT(r.s.belief_events, 0);
  EXPECT_FALSE(r.s.verdict.pass);
  EXPECT_EQ(r.s.clearance.unknown_ticks, 0);
}

// A person beside the depositing station while the formation works there.
TEST(ValidationRun, APersonBesideAStationIsMeasured) {
  const Ran r = RunIt(Load("beside_station.yaml"), "beside");
  ASSERT_TRUE(r.s.clearance.human.value);
  EXPECT_LT(*r.s.clearance.human.value, 2.0);  // the robots pass within 2 m of her
  EXPECT_EQ(r.s.clearance.unknown_ticks, 0);
  EXPECT_TRUE(r.summary["ssm"]["worst_margin_m"].is_number());
}

// Before the first estimate arrives the operator is unknown: the logs say so
// with empty fields, never with a placeholder position (it once read 1000 m
// away: f = d = 1415) or a certain covariance; an unbounded scaling bound
// is written as inf, not as 1e300.
TEST(ValidationRun, AnUnknownOperatorIsAnEmptyFieldNotAStandIn) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  c.perception.mode = safecell::scenario::PerceptionMode::kWatchers;
  const Ran r = RunIt(c, "unknown_operator", 0.5);
  size_t unknown_rows = 0;
  for (size_t k = 0; k < r.csv.rows(); ++k) {
    for (const auto& [name, col] : r.csv.num) EXPECT_FALSE(std::abs(col[k]) >= 1e299 && std::isfinite(col[k])) << name;
    if (r.csv["operator_valid"][k] != 0.0) continue;
    ++unknown_rows;
    for (const char* col : {"f", "d", "d_dot", "p_o_x", "p_o_y", "v_o_x", "a_o_x", "p_o_std", "estimate_age"}) {
      EXPECT_TRUE(std::isnan(r.csv[col][k])) << col << " at row " << k;
    }
  }
  EXPECT_GT(unknown_rows, 0u);
  // The run's minima are those of the rows where she was known (the log
  // every 10 ms, the summary every tick: at most the rows' and close to it),
  // never a stand-in's.
  double d_rows = std::numeric_limits<double>::infinity(), f_rows = d_rows;
  for (size_t k = 0; k < r.csv.rows(); ++k) {
    if (!std::isnan(r.csv["d"][k])) d_rows = std::min(d_rows, r.csv["d"][k]);
    if (!std::isnan(r.csv["f"][k])) f_rows = std::min(f_rows, r.csv["f"][k]);
  }
  ASSERT_TRUE(std::isfinite(d_rows) && std::isfinite(f_rows)) << "she is known in some rows";
  const double d = r.summary["min_centroid_chest_distance_m"].get<double>();
  EXPECT_LE(d, d_rows);
  EXPECT_GT(d, d_rows - 0.05);  // 10 ms at the formation's and her speeds
  const double f = r.summary["f_min_observed"].get<double>();
  EXPECT_LE(f, f_rows);
  EXPECT_GT(f, f_rows - 0.5);
}

}  // namespace
}  // namespace safecell::runner
