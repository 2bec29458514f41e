// summary.json's one key table (validation/summary_keys.h) between its writer
// (runner::SummaryJson) and its reader (validation::ParseSummary): a run
// summary with every section filled with distinct values, written and read
// back, gives every value the SummaryRecord holds, field by field (a key
// spelt differently on one side is "not recorded", a key read from another's
// place a different value); null stays unknown; a real run reads back the
// same way; the written file holds every key of the table and no other, so
// a key written without a table entry fails here; and the keys the report
// does not read hold their own values.
#include <gtest/gtest.h>

#include "safecell_build_info.h"

#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "runner/run.h"
#include "runner/summary_json.h"
#include "scenario/scenario.h"
#include "tests/test_util.h"
#include "tests/validation/summary_fixture.h"
#include "validation/run_reader.h"
#include "validation/summary_keys.h"

namespace safecell::runner {
namespace {

namespace keys = validation::summary_keys;
using nlohmann::json;
using testing::ExpectReadBack;
using testing::FullCell;
using testing::FullSummary;
using validation::SummaryRecord;

std::string Listed(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

SummaryRecord WriteAndRead(const RunSummary& s, const scenario::ScenarioConfig& cell) {
  return validation::ParseSummary(SummaryJson(s, cell).dump(2), "summary.json");
}

// ---- the key table against a written file ----

std::string Join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// The table's objects by path ("perception.watchers.*"), each with its keys.
std::map<std::string, std::set<std::string>> Table() {
  std::map<std::string, std::set<std::string>> table;
  for (const keys::Object& o : keys::kObjects) {
    std::string path;
    for (const char* part : o.path) {
      if (part) path = Join(path, part);
    }
    EXPECT_EQ(table.count(path), 0u) << "'" << path << "' twice in the table";
    for (size_t i = 0; i < o.count; ++i) {
      EXPECT_TRUE(table[path].insert(o.keys[i]).second) << "'" << Join(path, o.keys[i]) << "' twice in the table";
    }
  }
  return table;
}

// Walks `v` at `path`: each key it holds is the table's (a name where the
// table has kAnyKey there), recorded in `seen`; the others in `unknown`.
void Walk(const json& v, const std::string& path, const std::map<std::string, std::set<std::string>>& table,
          std::set<std::string>* seen, std::vector<std::string>* unknown) {
  if (v.is_array()) {
    for (const auto& item : v) Walk(item, Join(path, keys::kEachItem), table, seen, unknown);
    return;
  }
  if (!v.is_object()) return;
  const auto it = table.find(path);
  for (const auto& [key, child] : v.items()) {
    std::string as;
    if (it != table.end() && it->second.count(key)) as = key;
    else if (it != table.end() && it->second.count(keys::kAnyKey)) as = keys::kAnyKey;
    if (as.empty()) {
      unknown->push_back(Join(path, key));
      continue;
    }
    seen->insert(Join(path, as));
    Walk(child, Join(path, as), table, seen, unknown);
  }
}

// The key paths of `j` outside the table.
std::vector<std::string> KeysOutsideTheTable(const json& j, std::set<std::string>* seen) {
  std::vector<std::string> unknown;
  Walk(j, "", Table(), seen, &unknown);
  return unknown;
}

// ---- the tests ----

TEST(SummaryKeys, EveryWrittenValueIsReadBackFieldByField) {
  const RunSummary s = FullSummary();
  const scenario::ScenarioConfig cell = FullCell();
  const SummaryRecord r = WriteAndRead(s, cell);
  ExpectReadBack(s, cell, r);
  // The fixture fills every section: nothing the record can hold is unknown.
  EXPECT_TRUE(r.task_start_s && r.contacts && r.perception.position_rmse_m && r.perception.consistency &&
              r.perception.link_sent && r.clearance.load && r.clearance.human.min_m && r.ssm.worst_margin_m);
  for (const auto& [name, w] : r.perception.watchers) EXPECT_TRUE(w.subframes_per_blurred_frame) << name;
}

TEST(SummaryKeys, NullStaysUnknown) {
  RunSummary s = FullSummary();
  s.task_start_s = -1.0;  // the gate never opened
  s.f_min_observed_scaling = std::numeric_limits<double>::infinity();  // no scaling tick
  s.world_enabled = false;
  s.safety_method.reset();
  s.perception.valid_ticks = 0;
  s.perception.consistency = {};
  for (auto& [name, c] : s.perception.cameras) c.blurred = 0;
  s.clearance.human = {};
  s.clearance.human_moving = {};
  s.clearance.load = {};
  s.clearance.station = {};
  s.clearance.per_robot["wa1"] = {};
  s.clearance.per_person.front().second = {};
  s.ssm.worst_margin.reset();
  s.ssm.worst_t.reset();
  s.ssm.worst_sp.reset();
  s.verdict.criteria[0].pass.reset();
  const scenario::ScenarioConfig cell = FullCell();
  const SummaryRecord r = WriteAndRead(s, cell);
  ExpectReadBack(s, cell, r);
  EXPECT_FALSE(r.task_start_s);
  EXPECT_FALSE(r.f_min_observed_scaling);
  EXPECT_FALSE(r.contacts);
  EXPECT_FALSE(r.perception.position_rmse_m);
  EXPECT_FALSE(r.perception.consistency);
  EXPECT_FALSE(r.perception.watchers.at("wa1").subframes_per_blurred_frame);
  EXPECT_FALSE(r.clearance.human.min_m);
  EXPECT_FALSE(r.clearance.witness_robot_W);
  EXPECT_FALSE(r.clearance.load);
  EXPECT_FALSE(r.clearance.per_robot.at("wa1").min_m);
  EXPECT_TRUE(r.clearance.per_robot.at("wa2").min_m);
  EXPECT_FALSE(r.clearance.per_person.at("ana").min_m);
  EXPECT_FALSE(r.ssm.worst_margin_m);
  EXPECT_FALSE(r.verdict.criteria[0].pass);

  // Ideal perception, no validation stage: their sections are not recorded.
  s.perception.mode = scenario::PerceptionMode::kIdeal;
  s.clearance.ran = false;
  const SummaryRecord off = WriteAndRead(s, cell);
  ExpectReadBack(s, cell, off);
  EXPECT_FALSE(off.perception.link_sent);
  EXPECT_FALSE(off.perception.id_swaps);
  EXPECT_FALSE(off.clearance.recorded);
  EXPECT_FALSE(off.ssm.recorded);
  EXPECT_FALSE(off.belief_vs_truth.recorded);
}

TEST(SummaryKeys, TheWrittenFileHoldsEveryKeyOfTheTableAndNoOther) {
  const json j = SummaryJson(FullSummary(), FullCell());
  std::set<std::string> seen;
  const auto unknown = KeysOutsideTheTable(j, &seen);
  EXPECT_TRUE(unknown.empty()) << "written but not in validation/summary_keys.h: " << Listed(unknown);
  std::vector<std::string> unwritten;
  for (const auto& [path, ks] : Table()) {
    for (const auto& k : ks) {
      if (!seen.count(Join(path, k))) unwritten.push_back(Join(path, k));
    }
  }
  EXPECT_TRUE(unwritten.empty()) << "in the table but never written: " << Listed(unwritten);
  EXPECT_GT(seen.size(), 150u);

  // The walk itself: a key the table does not have is found, at any depth.
  json extra = j;
  extra["new_figure"] = 1;
  extra["clearance"]["per_robot"]["wa1"]["new_t"] = 2;
  extra["cell"]["stations"][0]["new_size"] = 3;
  std::set<std::string> ignored;
  EXPECT_EQ(Listed(KeysOutsideTheTable(extra, &ignored)),
            "cell.stations.[].new_size, clearance.per_robot.*.new_t, new_figure");
}

// The keys the report does not read (only the writer uses them): each holds
// its own figure (every value of the fixture is distinct: a swap fails).
TEST(SummaryKeys, TheKeysOnlyTheWriterUsesHoldTheirOwnValues) {
  using twin::ContactKind;
  const RunSummary s = FullSummary();
  const scenario::ScenarioConfig cell = FullCell();
  const json j = SummaryJson(s, cell);
  namespace k = keys;
  EXPECT_EQ(j.at(k::kFMinObserved), s.f_min_observed);
  EXPECT_EQ(j.at(k::kTaskErrorMax), s.task_error_max);
  EXPECT_EQ(j.at(k::kObserverErrorInitial), s.observer_error_initial);
  EXPECT_EQ(j.at(k::kLimitHits), s.limit_hits);
  EXPECT_EQ(j.at(k::kJointSpeedShareMax), s.joint_speed_share_max);
  EXPECT_EQ(j.at(k::kDampingEvents), s.damping_events);
  EXPECT_EQ(j.at(k::kEvents), json(s.event_counts));
  EXPECT_EQ(j.at(k::kMessagesDropped), s.messages_dropped);
  EXPECT_EQ(j.at(k::kMessagesDelivered), s.messages_delivered);
  EXPECT_EQ(j.at(k::kMinCentroidChestDistanceM), s.min_operator_distance);
  EXPECT_EQ(j.at(k::kSafetyMethod), "shield");
  EXPECT_EQ(j.at(k::kWorld), true);
  const json& gc = j.at(k::kGainCondition);
  EXPECT_EQ(gc.at(k::gain_condition::kLambdaL), s.gain_condition.lambda_L);
  EXPECT_EQ(gc.at(k::gain_condition::kBound), s.gain_condition.bound);
  EXPECT_EQ(gc.at(k::gain_condition::kKSigma), s.gain_condition.k_sigma);
  EXPECT_EQ(gc.at(k::gain_condition::kSatisfied), s.gain_condition.satisfied);
  const json& sh = j.at(k::kShield);
  EXPECT_EQ(sh.at(k::shield::kFailsafes), s.shield.failsafes);
  EXPECT_EQ(sh.at(k::shield::kFailsafeS), s.shield.failsafe_s);
  EXPECT_EQ(sh.at(k::shield::kStandstillS), s.shield.standstill_s);
  EXPECT_EQ(sh.at(k::shield::kStandstillMaxJointSpeed), s.shield.standstill_max_joint_speed);
  EXPECT_EQ(sh.at(k::shield::kStandstillMovingS), s.shield.standstill_moving_s);
  const json& sr = j.at(k::kSeparationRule);
  EXPECT_EQ(sr.at(k::separation_rule::kMinMarginM), s.sep_margin_min);
  EXPECT_EQ(sr.at(k::separation_rule::kShortS), s.sep_short_s);
  EXPECT_EQ(sr.at(k::separation_rule::kShortMovingS), s.sep_short_moving_s);
  for (const auto& [name, pc] : s.person_contacts) {
    EXPECT_EQ(j.at(k::kContactsByPerson).at(name).at(k::contacts_by_person::kCritical), pc.critical) << name;
    EXPECT_EQ(j.at(k::kContactsByPerson).at(name).at(k::contacts_by_person::kStanding), pc.standing) << name;
  }
  for (const auto kind : {ContactKind::kRobotStation, ContactKind::kRobotLoad, ContactKind::kLoadStation,
                          ContactKind::kLoadLoad}) {
    EXPECT_EQ(j.at(k::kContacts).at(twin::ToString(kind)).at(k::contacts::kPlanned), s.contacts.at(kind).planned);
  }

  namespace pk = k::perception;
  const auto& p = s.perception;
  const json& per = j.at(k::kPerception);
  EXPECT_EQ(per.at(pk::kVelocityRmseMS), p.velocity_rmse());
  EXPECT_EQ(per.at(pk::kAccelerationRmseMS2), p.acceleration_rmse());
  EXPECT_EQ(per.at(pk::kMeanLatencyS), p.mean_latency());
  EXPECT_EQ(per.at(pk::kTimeLostS), p.lost_s);
  EXPECT_EQ(per.at(pk::kDetectionRate), json(p.detection_rate));
  EXPECT_EQ(per.at(pk::kFrames), json(p.frames));
  for (const auto& [name, c] : p.cameras) {
    const json& w = per.at(pk::kWatchers).at(name);
    EXPECT_EQ(w.at(pk::watchers::kFramesDark), c.dark) << name;
    EXPECT_EQ(w.at(pk::watchers::kFramesFrozen), c.frozen) << name;
    EXPECT_EQ(w.at(pk::watchers::kExposureMs), c.exposure_ms) << name;
    EXPECT_EQ(w.at(pk::watchers::kFramesSearchedWhole), c.searched_whole) << name;
    EXPECT_EQ(w.at(pk::watchers::kFramesSearchedPredicted), c.searched_predicted) << name;
  }
  EXPECT_EQ(per.at(pk::kTrackBirths), p.track_births);
  const json& con = per.at(pk::kConsistency);
  EXPECT_EQ(con.at(pk::consistency::kSamples), p.consistency.samples);
  EXPECT_EQ(con.at(pk::consistency::kSingular), p.consistency.singular);
  EXPECT_EQ(con.at(pk::consistency::kNeesDof), 2);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(con.at(pk::consistency::kExceedKSigmaRadius).at(pk::consistency::kByK[i]),
              p.consistency.exceed_radius[i]);
  }
  EXPECT_EQ(per.at(pk::kFusedTwoViews), p.fused_two);
  EXPECT_EQ(per.at(pk::kFusedOneView), p.fused_one);
  EXPECT_EQ(per.at(pk::kPartialViews), p.partial_views);
  EXPECT_EQ(per.at(pk::kDroppedViews), p.dropped_views);
  EXPECT_EQ(per.at(pk::kBiasExcessDropped), p.bias_excess_dropped);
  const json& oz = per.at(pk::kOverZD);
  EXPECT_EQ(oz.at(pk::over_z_d::kTicks), s.z_d_check.over);
  EXPECT_EQ(oz.at(pk::over_z_d::kTrackedTicks), p.valid_ticks);
  EXPECT_EQ(oz.at(pk::over_z_d::kFraction), static_cast<double>(s.z_d_check.over) / p.valid_ticks);
  EXPECT_EQ(oz.at(pk::over_z_d::kUncovered), s.z_d_check.uncovered);
  EXPECT_EQ(oz.at(pk::over_z_d::kWorstExcessM), s.z_d_check.worst_excess);

  namespace ck = k::clearance;
  const auto& c = s.clearance;
  const json& cl = j.at(k::kClearance);
  EXPECT_EQ(cl.at(ck::kMinHumanMoving).at(ck::minimum::kMinM), *c.human_moving.value);
  EXPECT_EQ(cl.at(ck::kMinHumanMoving).at(ck::minimum::kTS), *c.human_moving.t);
  EXPECT_EQ(cl.at(ck::kMinHumanMoving).at(ck::minimum::kPair), json({c.human_moving.body_a, c.human_moving.body_b}));
  EXPECT_EQ(cl.at(ck::kMinCarriedLoadStationM), *c.load_station.value);
  EXPECT_EQ(cl.at(ck::kFailures).at(ck::failures::kByBackend), json(c.failures));
  EXPECT_EQ(cl.at(ck::kFailures).at(ck::failures::kFallback), c.fallback);
  EXPECT_EQ(cl.at(ck::kFailures).at(ck::failures::kAnsweredByFallback), c.rescued);
  EXPECT_EQ(cl.at(ck::kFailures).at(ck::failures::kUnanswered), c.unanswered);
  EXPECT_EQ(cl.at(ck::kTicksBounded), c.ticks_bounded);
  EXPECT_EQ(j.at(k::kProgram).at(k::program::kBuildType), SAFECELL_BUILD_TYPE);
  for (size_t i = 0; i < cell.occluders.size(); ++i) {
    EXPECT_EQ(j.at(k::kCell).at(k::cell::kOccluders).at(i).at(k::cell::occluders::kHeight), cell.occluders[i].size.z());
  }
}

// A short real run (the paper's cell, 2 s, the watchers) through the file it
// wrote: every key in the table, every value read back.
TEST(SummaryKeys, ARealRunReadsBackWhole) {
  const scenario::ScenarioConfig config = scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  RunOptions opt;
  opt.out_dir = testing::FreshTempDir("summary_keys").string();
  opt.duration = 2.0;
  opt.perception = scenario::PerceptionMode::kWatchers;
  const RunSummary s = RunScenario(config, opt);
  ASSERT_EQ(s.perception.cameras.size(), config.watchers.size());
  ASSERT_FALSE(s.perception.cameras.empty());
  ASSERT_TRUE(s.clearance.ran);
  ASSERT_TRUE(s.world_enabled);
  const std::string text = testing::ReadFile(opt.out_dir + "/summary.json");
  std::set<std::string> seen;
  const auto unknown = KeysOutsideTheTable(json::parse(text), &seen);
  EXPECT_TRUE(unknown.empty()) << "written but not in validation/summary_keys.h: " << Listed(unknown);
  ExpectReadBack(s, config, validation::ParseSummary(text, "summary.json"));
  std::filesystem::remove_all(opt.out_dir);
}

}  // namespace
}  // namespace safecell::runner
