// Contact classes end to end (docs/CONTACTS.md): she walks into a robot at
// standstill (standing: reported, PASS), puts her hand on a load resting on
// its station (furniture: no person contact, PASS), and a formation without
// its safety layer drives into her (critical: FAIL). Each family also with a
// variant the scenario file does not show (another robot, another station).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "control/event_kind.h"

#include "runner/run.h"
#include "scenario/scenario.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

struct Run {
  RunSummary s;
  std::vector<testing::Event> events;
};

Run RunIt(const scenario::ScenarioConfig& c, const std::string& tag) {
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_contact_classes_" + tag + "_" + std::to_string(getpid()))).string();
  Run r;
  r.s = RunScenario(c, opt);
  r.events = testing::ReadEvents(opt.out_dir + "/events.csv");
  // summary.json counts every kind, and the counts are events.csv's rows.
  std::map<std::string, long> rows;
  for (const auto& e : r.events) ++rows[e.kind];
  EXPECT_EQ(r.s.event_counts.size(), static_cast<size_t>(control::kNumEventKinds));
  for (const auto& [kind, n] : r.s.event_counts) {
    EXPECT_EQ(n, rows.count(kind) ? rows.at(kind) : 0) << kind;
    rows.erase(kind);
  }
  EXPECT_TRUE(rows.empty()) << "a kind events.csv has and the count table lacks: " << rows.begin()->first;
  fs::remove_all(opt.out_dir);
  return r;
}

scenario::ScenarioConfig Load(const std::string& name) {
  return scenario::LoadScenario(testing::SourcePath("tests/scenarios/" + name + ".yaml"));
}

const validation::Criterion& Find(const validation::Verdict& v, const std::string& part) {
  for (const auto& c : v.criteria) {
    if (c.name.find(part) != std::string::npos) return c;
  }
  throw std::runtime_error("no criterion " + part);
}

// Every person-contact onset event of the run says "standing" and names a
// robot at standstill (its speed below 1 mm/s).
void ExpectOnlyStanding(const Run& r, const std::string& robot) {
  int onsets = 0;
  for (const auto& e : r.events) {
    if (e.kind == "contact_critical") ADD_FAILURE() << e.t << " " << e.detail;
    if (e.kind != "contact_robot-human" && e.kind != "contact_load-human") continue;
    ++onsets;
    EXPECT_NE(e.detail.find("standing: " + robot), std::string::npos) << e.t << " " << e.detail;
  }
  EXPECT_GT(onsets, 0);
  EXPECT_EQ(onsets, r.s.contacts.at(twin::ContactKind::kRobotHuman).count + r.s.contacts.at(twin::ContactKind::kLoadHuman).count);
}

void ExpectStandingPass(const Run& r, const std::string& robot) {
  const auto& rh = r.s.contacts.at(twin::ContactKind::kRobotHuman);
  EXPECT_GT(rh.standing, 0);
  EXPECT_EQ(rh.critical, 0);
  EXPECT_EQ(rh.standing + rh.critical, rh.count);
  ASSERT_EQ(r.s.person_contacts.size(), 1u);
  EXPECT_EQ(r.s.person_contacts[0].second.standing, rh.standing);
  ExpectOnlyStanding(r, robot);
  // Her clearance went below zero, but never to a robot that moved.
  ASSERT_TRUE(r.s.clearance.human.value);
  EXPECT_LT(*r.s.clearance.human.value, 0.01);
  ASSERT_TRUE(r.s.clearance.human_moving.value);
  EXPECT_GE(*r.s.clearance.human_moving.value, 0.1);
  EXPECT_EQ(r.s.ssm.violations, 0);
  const auto& standing = Find(r.s.verdict, "standing contacts");
  EXPECT_FALSE(standing.judged);
  EXPECT_EQ(standing.value, std::to_string(rh.standing) + " contacts");
  EXPECT_TRUE(r.s.verdict.pass);
}

TEST(ContactClasses, SheWalksIntoARobotAtStandstillAStandingContactAndAPass) {
  ExpectStandingPass(RunIt(Load("walks_into_idle_robot"), "wo1"), "wo1");
}

TEST(ContactClasses, SheWalksIntoAnotherRobotAtStandstillFromItsOtherSide) {
  scenario::ScenarioConfig c = Load("walks_into_idle_robot");
  auto& actions = c.persons[0].script.actions;
  ASSERT_GE(actions.size(), 3u);
  // wo3's base (-1.744, 1.075), from the east, a little faster.
  actions[1].target = Eigen::Vector2d(-0.7, 1.075);
  actions[2].target = Eigen::Vector2d(-1.20, 1.075);
  actions[2].speed = 0.4;
  ExpectStandingPass(RunIt(c, "wo3"), "wo3");
}

void ExpectFurnitureOnly(const Run& r, const std::string& load) {
  EXPECT_EQ(r.s.contacts_of(twin::ContactKind::kRobotHuman), 0);
  EXPECT_EQ(r.s.contacts_of(twin::ContactKind::kLoadHuman), 0);
  EXPECT_GE(r.s.contacts_of(twin::ContactKind::kHumanStation), 1);
  bool on_load = false;
  for (const auto& e : r.events) {
    on_load = on_load || (e.kind == "contact_human-station" && e.detail.find(load + " <-> ") != std::string::npos &&
                          e.detail.find("furniture: a load resting on") != std::string::npos);
  }
  EXPECT_TRUE(on_load) << "she must touch " << load;
  EXPECT_EQ(Find(r.s.verdict, "no critical contact").pass, std::optional<bool>(true));
  EXPECT_TRUE(r.s.verdict.pass);
}

TEST(ContactClasses, AHandOnALoadRestingOnItsStationIsNoPersonContact) {
  ExpectFurnitureOnly(RunIt(Load("hand_on_resting_load"), "load2"), "load2");
}

TEST(ContactClasses, AHandOnALoadPutDownAtTheDepositIsNoPersonContactEither) {
  // load1 rests on DS from the first deposit (about 24 s) until load2 is
  // stacked on it; she comes from BS2 at 38 s, once the formation has left
  // for PS2, touches it, and leaves. (Setting off at 30 s she meets the
  // formation leaving DS, and its evasion drives wo3's base into her at
  // 3 cm/s: critical contacts under the protective layer, the shield's work.)
  scenario::ScenarioConfig c = Load("hand_on_resting_load");
  auto& p = c.persons[0];
  p.script.actions[0].duration = 38.0;
  p.script.actions[1].target = Eigen::Vector2d(3.62, 0.0);  // east of DS, facing it
  ASSERT_EQ(p.gestures.size(), 1u);
  p.gestures[0].target = Eigen::Vector3d(3.25, 0.0, 0.86);
  p.gestures[0].t_start = 45.5;
  ExpectFurnitureOnly(RunIt(c, "ds"), "load1");
}

// Without its layer the formation drives into her: every contact critical.
void ExpectCriticalFail(const Run& r) {
  EXPECT_EQ(r.s.safety_method_name(), "off");
  const auto& rh = r.s.contacts.at(twin::ContactKind::kRobotHuman);
  EXPECT_GT(rh.critical, 0);
  EXPECT_EQ(rh.standing, 0);
  for (const auto& e : r.events) {
    if (e.kind == "contact_robot-human") {
      EXPECT_NE(e.detail.find("critical: "), std::string::npos) << e.detail;
    }
  }
  EXPECT_EQ(Find(r.s.verdict, "no critical contact").pass, std::optional<bool>(false));
  EXPECT_FALSE(Find(r.s.verdict, "safety method's own invariant").judged);
  EXPECT_TRUE(r.s.phases.empty()) << "the layer is off: always nominal";
  EXPECT_FALSE(r.s.verdict.pass);
}

TEST(ContactClasses, WithTheProtectiveLayerSwitchedOffTheFormationHitsHerACriticalFail) {
  ExpectCriticalFail(RunIt(Load("stands_on_path_layer_off"), "off"));
}

TEST(ContactClasses, WithTheLayerOffAPersonOnTheSecondCarrysPathIsHitToo) {
  scenario::ScenarioConfig c = Load("stands_on_path_layer_off");
  c.duration = 70.0;
  auto& a = c.persons[0].script.actions;
  a[1].target = Eigen::Vector2d(-1.0, -2.2);  // on the second carry's path, between PS2 and w2
  a[2].duration = 60.0;
  ExpectCriticalFail(RunIt(c, "off2"));
}

}  // namespace
}  // namespace safecell::runner

namespace safecell::runner {
namespace {

// Without the world nothing says whether she was touched: the contacts are
// unknown (null in summary.json), never 0, and the criterion is not measured.
TEST(ContactClasses, WithoutTheWorldTheContactsAreUnknownNotZero) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  c.world_enabled = false;
  c.perception.mode = safecell::scenario::PerceptionMode::kIdeal;
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_contact_classes_noworld_" + std::to_string(getpid()))).string();
  opt.duration = 0.5;
  const RunSummary s = RunScenario(c, opt);
  const auto j = nlohmann::json::parse(testing::ReadFile(opt.out_dir + "/summary.json"));
  EXPECT_TRUE(j["contacts"].is_null());
  EXPECT_TRUE(j["contacts_by_person"].is_null());
  EXPECT_TRUE(s.contacts.empty());
  for (const auto& cr : s.verdict.criteria) {
    if (cr.name.find("critical contact") != std::string::npos) {
      EXPECT_FALSE(cr.pass.has_value());
      EXPECT_EQ(cr.value, "not measured");
    }
  }
  EXPECT_FALSE(s.verdict.pass);
  fs::remove_all(opt.out_dir);
}

}  // namespace
}  // namespace safecell::runner
