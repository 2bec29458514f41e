// sim/world_stage.h, stages 4 and 7 on the paper cell at its start, with
// one body part of the operator posed by hand (every other part 20 m
// away): the world's specification is the model's; a hand 1 cm inside
// wo1's chassis is a standing contact while wo1 stands still and a
// critical one when it moves (at the onset, or later in the episode, or
// when its speed is unknown); an episode re-arms only after kRearm_s
// apart; a hand on a resting load is furniture and becomes her contact with
// the carried load when the formation picks it up; the carried load on its
// own support is planned, on another station unplanned; every detection in
// contact counts one world period; and each contact kind has its event.
#include "sim/world_stage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "scenario/scenario.h"
#include "sim/cell_builder.h"
#include "sim/kinematics_stage.h"
#include "tests/recording_sink.h"
#include "tests/test_util.h"
#include "twin/human_body.h"

namespace safecell::sim {
namespace {

using control::EventKind;
using twin::ContactKind;
using twin::HumanPart;

Eigen::Isometry3d At(const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  return X;
}

class WorldStageTest : public ::testing::Test {
 protected:
  WorldStageTest() : WorldStageTest(scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"))) {}
  explicit WorldStageTest(const scenario::ScenarioConfig& c) : model(BuildCellModel(c)) {
    kinematics = std::make_unique<KinematicsStage>(*model);
    robots = SolveStartConfigurations(*model, kinematics.get());
    kinematics->Run(0.0, robots, nullptr);
    stage = std::make_unique<WorldStage>(*model);
    loads = model->X_W_loads0;
    persons.resize(1);
    for (auto& X : persons[0].body) X = At(Eigen::Vector3d(0.0, -20.0, 0.0));
    far = persons[0].body;
  }
  // Only her right hand, at p (its box hangs 0.189 m below its frame).
  void HandAt(const Eigen::Vector3d& p) {
    persons[0].body = far;
    persons[0].body[static_cast<size_t>(HumanPart::kHandR)] = At(p);
  }
  // The hand 1 cm inside wo1's chassis: its side face is 0.45 m along +x
  // from the base frame, 0.12 .. 0.50 m high (tests/twin/cell_world_test.cc).
  Eigen::Vector3d IntoWo1() const {
    return Eigen::Vector3d(robots[0].q(0) + 0.45 + 0.045 - 0.01, robots[0].q(1), 0.31 + 0.0945);
  }
  // wo1's base moved by dx along x (the kinematics re-run).
  void MoveWo1(double dx) {
    robots[0].q(0) += dx;
    kinematics->Run(0.0, robots, nullptr);
  }
  // Stage 4 and 7 at tick k.
  void Tick(long k, int carried = -1) {
    stage->Pose(*kinematics, loads, persons, carried);
    stage->DetectContacts(k * model->dt, &events);
  }
  int Body(const std::string& name) const {
    const auto& b = stage->world().bodies();
    for (size_t i = 0; i < b.size(); ++i) {
      if (b[i].name == name) return static_cast<int>(i);
    }
    ADD_FAILURE() << "no body " << name;
    return -1;
  }
  const ContactCounts& Count(ContactKind kind) const { return stage->contacts(kind); }
  std::vector<testing::RecordingSink::Event> Person() const {
    std::vector<testing::RecordingSink::Event> out;
    for (const auto& e : events.events) {
      if (e.kind == EventKind::kContactRobotHuman || e.kind == EventKind::kContactLoadHuman) out.push_back(e);
    }
    return out;
  }

  std::unique_ptr<CellModel> model;
  std::unique_ptr<KinematicsStage> kinematics;
  std::vector<RobotState> robots;
  std::unique_ptr<WorldStage> stage;
  std::vector<Eigen::Isometry3d> loads;
  std::vector<OperatorOutput> persons;
  twin::HumanPose far;
  testing::RecordingSink events;
};

TEST(WorldSpec, HasTheModelsSolidStationsOccludersLoadsFloorAndPersons) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  scenario::OccluderConfig pillar;
  pillar.name = "pillar";
  pillar.position = Eigen::Vector2d(1.0, 2.0);
  pillar.size = Eigen::Vector3d(0.4, 0.6, 2.5);
  pillar.yaw = 0.3;
  c.occluders.push_back(pillar);
  const auto model = BuildCellModel(c);
  const twin::WorldSpec spec = MakeWorldSpec(*model);
  EXPECT_EQ(spec.margin, c.world_margin);
  EXPECT_EQ(spec.floor_size, Eigen::Vector2d(16.0, 12.0));
  EXPECT_EQ(spec.floor_mesh, c.mesh_dir + "/cell/floor.glb");
  EXPECT_EQ(spec.human_mesh_dir, c.mesh_dir + "/human");
  // The operator bases and the waypoints have no solid; ps1, ps2, ds do, then the occluder.
  ASSERT_EQ(spec.stations.size(), 4u);
  const char* names[3] = {"ps1", "ps2", "ds"};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(spec.stations[i].name, names[i]);
    EXPECT_EQ(spec.stations[i].mesh, c.mesh_dir + "/cell/station.glb");
    EXPECT_TRUE(spec.stations[i].X_WS.linear().isIdentity(0.0));
    EXPECT_EQ(spec.stations[i].scale, Eigen::Vector3d::Ones());
  }
  EXPECT_EQ(spec.stations[0].X_WS.translation(), Eigen::Vector3d(-3.0, 1.8, 0.0));
  EXPECT_EQ(spec.stations[2].X_WS.translation(), Eigen::Vector3d(3.0, 0.0, 0.0));
  const twin::StationSpec& o = spec.stations[3];
  EXPECT_EQ(o.name, "pillar");
  EXPECT_EQ(o.mesh, c.mesh_dir + "/cell/box.glb");
  EXPECT_EQ(o.X_WS.translation(), Eigen::Vector3d(1.0, 2.0, 0.0));  // standing on the floor
  EXPECT_NEAR(std::atan2(o.X_WS.linear()(1, 0), o.X_WS.linear()(0, 0)), 0.3, 1e-15);
  EXPECT_EQ(o.scale, pillar.size);
  // The loads at their start, by name.
  ASSERT_EQ(spec.loads.size(), 2u);
  for (size_t l = 0; l < 2; ++l) {
    EXPECT_EQ(spec.loads[l].name, c.loads[l].name);
    EXPECT_EQ(spec.loads[l].mesh, c.mesh_dir + "/cell/load.glb");
    EXPECT_TRUE(spec.loads[l].X_WL.isApprox(model->X_W_loads0[l], 0.0));
  }
  EXPECT_EQ(spec.loads[0].X_WL.translation(), Eigen::Vector3d(-3.0, 1.8, 0.85));
  ASSERT_EQ(spec.persons.size(), c.persons.size());
  EXPECT_EQ(spec.persons[0].stature, 1.75);
}

TEST_F(WorldStageTest, TheWorldHoldsEveryBodyAndNobodyTouchesHerFromAfar) {
  // floor + 3 stations + 2 loads + 3 robots x 9 links + 16 body parts.
  const auto& b = stage->world().bodies();
  std::map<twin::BodyKind, int> n;
  for (const auto& body : b) ++n[body.kind];
  EXPECT_EQ(n[twin::BodyKind::kFloor], 1);
  EXPECT_EQ(n[twin::BodyKind::kStation], 3);
  EXPECT_EQ(n[twin::BodyKind::kLoad], 2);
  EXPECT_EQ(n[twin::BodyKind::kRobotLink], 27);
  EXPECT_EQ(n[twin::BodyKind::kHuman], 16);
  ASSERT_EQ(stage->person_contacts().size(), 1u);
  for (long k = 0; k < 5; ++k) Tick(k);
  for (int kind = 0; kind < twin::kNumContactKinds; ++kind) {
    EXPECT_EQ(stage->contacts()[static_cast<size_t>(kind)].onsets, 0) << twin::ToString(static_cast<ContactKind>(kind));
  }
  EXPECT_TRUE(events.events.empty());
}

// Posed from the kinematics: every link body of robot i at its link frame.
TEST_F(WorldStageTest, PoseSetsEveryLinkLoadAndBodyPart) {
  loads[1].translation().z() += 0.5;
  HandAt(Eigen::Vector3d(6.0, 5.0, 1.0));
  stage->Pose(*kinematics, loads, persons, -1);
  const auto& b = stage->world().bodies();
  int links = 0;
  for (const auto& body : b) {
    if (body.kind == twin::BodyKind::kRobotLink) {
      ASSERT_TRUE(body.X_WB.isApprox(kinematics->EvalLinkPoses(body.robot)[static_cast<size_t>(body.index)], 0.0)) << body.name;
      ++links;
    } else if (body.kind == twin::BodyKind::kLoad) {
      EXPECT_TRUE(body.X_WB.isApprox(loads[static_cast<size_t>(body.index)], 0.0)) << body.name;
    } else if (body.kind == twin::BodyKind::kHuman) {
      EXPECT_TRUE(body.X_WB.isApprox(persons[0].body[static_cast<size_t>(body.index)], 0.0)) << body.name;
    }
  }
  EXPECT_EQ(links, 27);
  EXPECT_EQ(stage->world().carried_load(), -1);
  stage->Pose(*kinematics, loads, persons, 1);
  EXPECT_EQ(stage->world().carried_load(), 1);
}

// She puts her hand into wo1's chassis while it stands still: one standing
// onset (its point's speed 0 < 1 mm/s); the episode goes on, one world
// period of contact per detection; then wo1 moves at 1 m/s while touching
// her: the same episode turns critical, with its own event.
TEST_F(WorldStageTest, AStandingRobotTouchedIsAStandingContactThatTurnsCriticalWhenItMoves) {
  Tick(0);  // apart: the poses the first speed is measured against
  HandAt(IntoWo1());
  Tick(1);
  const ContactCounts& rh = Count(ContactKind::kRobotHuman);
  ASSERT_EQ(rh.onsets, 1);
  EXPECT_EQ(rh.standing, 1);
  EXPECT_EQ(rh.critical, 0);
  EXPECT_EQ(stage->person_contacts()[0].standing, 1);
  ASSERT_EQ(Person().size(), 1u);
  const auto e = Person()[0];
  EXPECT_EQ(e.kind, EventKind::kContactRobotHuman);
  EXPECT_NEAR(e.t, model->dt, 1e-15);
  EXPECT_EQ(e.detail.rfind("wo1/base_link <-> ", 0), 0u) << e.detail;
  EXPECT_NE(e.detail.find("standing: wo1/base_link at standstill (0.0000 m/s)"), std::string::npos) << e.detail;
  for (long k = 2; k < 10; ++k) Tick(k);
  EXPECT_EQ(rh.onsets, 1);
  EXPECT_EQ(rh.ticks, 9 * model->world_every);  // 9 detections in contact
  EXPECT_EQ(events.Count(EventKind::kContactCritical), 0);
  // wo1 begins to move: 1 mm in the 1 ms world period, into her hand.
  MoveWo1(0.001);
  Tick(10);
  EXPECT_EQ(rh.onsets, 1);
  EXPECT_EQ(rh.standing, 0);
  EXPECT_EQ(rh.critical, 1);
  EXPECT_EQ(stage->person_contacts()[0].standing, 0);
  EXPECT_EQ(stage->person_contacts()[0].critical, 1);
  ASSERT_EQ(events.Count(EventKind::kContactCritical), 1);
  EXPECT_NE(events.Of(EventKind::kContactCritical)[0].detail.find("began to move (1.0000 m/s)"), std::string::npos)
      << events.Of(EventKind::kContactCritical)[0].detail;
  // Critical once: moving on changes nothing.
  MoveWo1(0.001);
  Tick(11);
  EXPECT_EQ(rh.critical, 1);
  EXPECT_EQ(events.Count(EventKind::kContactCritical), 1);
  EXPECT_EQ(Person().size(), 1u);
}

TEST_F(WorldStageTest, TheSamePoseWithTheRobotMovingIsCriticalAtItsOnset) {
  Tick(0);
  HandAt(IntoWo1());
  MoveWo1(0.001);  // 1 m/s, with the hand where it touched the standing robot above
  Tick(1);
  const ContactCounts& rh = Count(ContactKind::kRobotHuman);
  ASSERT_EQ(rh.onsets, 1);
  EXPECT_EQ(rh.critical, 1);
  EXPECT_EQ(rh.standing, 0);
  EXPECT_EQ(stage->person_contacts()[0].critical, 1);
  ASSERT_EQ(Person().size(), 1u);
  EXPECT_NE(Person()[0].detail.find("critical: wo1/base_link moving at 1.0000 m/s"), std::string::npos) << Person()[0].detail;
  EXPECT_EQ(events.Count(EventKind::kContactCritical), 0);  // critical from the onset: no "began to move"
}

// Unknown speed counts as moving: the first detection ever, and one that
// does not follow the last by one world period.
TEST_F(WorldStageTest, AContactWhoseRobotSpeedIsUnknownIsCritical) {
  HandAt(IntoWo1());
  Tick(0);  // the first detection: no poses one period ago
  ASSERT_EQ(Count(ContactKind::kRobotHuman).critical, 1);
  EXPECT_NE(Person()[0].detail.find("speed unknown"), std::string::npos) << Person()[0].detail;
  // Apart for 0.1 s without detections, then touching again 5 periods after the last one.
  HandAt(IntoWo1() + Eigen::Vector3d(0.1, 0.0, 0.0));
  Tick(1);
  HandAt(IntoWo1());
  Tick(200);
  EXPECT_EQ(Count(ContactKind::kRobotHuman).onsets, 2);
  EXPECT_EQ(Count(ContactKind::kRobotHuman).critical, 2);
  EXPECT_EQ(Count(ContactKind::kRobotHuman).standing, 0);
}

// Touching at tick 1, apart for n - 1 ticks, touching at tick 1 + n: the
// same episode while n dt <= kRearm_s + one world period, a new onset past it.
TEST_F(WorldStageTest, AnEpisodeReArmsOnlyAfterKRearmApart) {
  auto run = [&](long n) {
    stage = std::make_unique<WorldStage>(*model);  // no episode yet
    persons[0].body = far;
    Tick(0);
    HandAt(IntoWo1());
    Tick(1);
    HandAt(IntoWo1() + Eigen::Vector3d(0.1, 0.0, 0.0));  // 9 cm clear of the chassis
    for (long k = 2; k < 1 + n; ++k) Tick(k);
    HandAt(IntoWo1());
    Tick(1 + n);
    const ContactCounts& rh = Count(ContactKind::kRobotHuman);
    EXPECT_EQ(rh.ticks, 2 * model->world_every);
    EXPECT_EQ(rh.critical, 0);
    EXPECT_EQ(rh.standing, rh.onsets);
    return rh.onsets;
  };
  ASSERT_EQ(model->world_every, 1);
  const long rearm = std::lround(WorldStage::kRearm_s / model->dt);  // 50 ticks
  EXPECT_EQ(run(2), 1);
  EXPECT_EQ(run(rearm), 1);
  EXPECT_EQ(run(rearm + 3), 2);
}

// load1 rests on ps1 with the formation's grippers on it; her right hand
// 5 mm into its top face (its frame) at the centre, between the grippers.
TEST_F(WorldStageTest, AHandOnARestingLoadIsFurnitureAndOnTheCarriedLoadHers) {
  const Eigen::Vector3d top = loads[0].translation() + Eigen::Vector3d(0.0, 0.0, 0.189 - 0.005);
  Tick(0);
  HandAt(top);
  Tick(1);
  EXPECT_EQ(Count(ContactKind::kLoadHuman).onsets, 0);
  ASSERT_EQ(Count(ContactKind::kHumanStation).onsets, 1);
  EXPECT_EQ(Count(ContactKind::kHumanStation).critical + Count(ContactKind::kHumanStation).standing, 0);
  ASSERT_EQ(events.Count(EventKind::kContactHumanStation), 1);
  const std::string d = events.Of(EventKind::kContactHumanStation)[0].detail;
  EXPECT_EQ(d.rfind("load1 <-> hand_r", 0), 0u) << d;
  EXPECT_NE(d.find("furniture: a load resting on ps1"), std::string::npos) << d;
  EXPECT_EQ(stage->person_contacts()[0].standing + stage->person_contacts()[0].critical, 0);
  // The formation picks it up under her hand: the pair's meaning changed, a
  // new onset, hers now, the load still at rest (standing).
  Tick(2, 0);
  ASSERT_EQ(Count(ContactKind::kLoadHuman).onsets, 1);
  EXPECT_EQ(Count(ContactKind::kLoadHuman).standing, 1);
  EXPECT_EQ(Count(ContactKind::kHumanStation).onsets, 1);
  EXPECT_EQ(stage->person_contacts()[0].standing, 1);
  // ... and lifts it 1 mm in a tick: critical.
  loads[0].translation().z() += 0.001;
  Tick(3, 0);
  EXPECT_EQ(Count(ContactKind::kLoadHuman).critical, 1);
  EXPECT_EQ(Count(ContactKind::kLoadHuman).standing, 0);
  EXPECT_EQ(events.Count(EventKind::kContactCritical), 1);
}

// The load plate is 5 cm thick under its frame: at 0.85 m it lies on a
// station's 0.80 m top. Carried there, load1 touches ps1, its pick-up's
// support (planned); carried onto ps2, where load2 lies too, it touches
// ps2 and load2, neither its carry's (unplanned); onto DS, its put-down's
// support (planned). Resting, no load-station pair is tested at all.
TEST_F(WorldStageTest, TheCarriedLoadOnItsOwnSupportIsPlannedElsewhereUnplanned) {
  for (long k = 0; k < 3; ++k) Tick(k);  // resting on ps1, not carried
  EXPECT_EQ(Count(ContactKind::kLoadStation).onsets, 0);
  Tick(3, 0);
  ASSERT_EQ(Count(ContactKind::kLoadStation).onsets, 1);
  EXPECT_EQ(Count(ContactKind::kLoadStation).planned, 1);
  EXPECT_NE(events.Of(EventKind::kContactLoadStation)[0].detail.find("load1 <-> ps1"), std::string::npos);
  EXPECT_NE(events.Of(EventKind::kContactLoadStation)[0].detail.find("planned: the carry's own support"), std::string::npos);
  loads[0].translation() = Eigen::Vector3d(-3.0, -1.8, 0.85 + 0.05);  // on load2 (0.85 top) on ps2
  Tick(4, 0);
  EXPECT_EQ(Count(ContactKind::kLoadLoad).onsets, 1);
  EXPECT_EQ(Count(ContactKind::kLoadLoad).unplanned, 1);
  EXPECT_EQ(Count(ContactKind::kLoadLoad).planned, 0);
  loads[0].translation().z() = 0.85;  // into load2, onto ps2's top
  Tick(5, 0);
  EXPECT_EQ(Count(ContactKind::kLoadStation).onsets, 2);
  EXPECT_EQ(Count(ContactKind::kLoadStation).unplanned, 1);
  loads[0].translation() = Eigen::Vector3d(3.0, 0.0, 0.85);  // on DS
  Tick(6, 0);
  EXPECT_EQ(Count(ContactKind::kLoadStation).onsets, 3);
  EXPECT_EQ(Count(ContactKind::kLoadStation).planned, 2);
  EXPECT_EQ(Count(ContactKind::kLoadStation).unplanned, 1);
  // Every onset is an event of its kind.
  EXPECT_EQ(events.Count(EventKind::kContactLoadStation), 3);
  EXPECT_EQ(events.Count(EventKind::kContactLoadLoad), Count(ContactKind::kLoadLoad).onsets);
}

TEST(WorldStage, EachContactKindHasItsOwnEventInOrder) {
  std::set<EventKind> seen;
  for (int k = 0; k < twin::kNumContactKinds; ++k) {
    const auto kind = static_cast<ContactKind>(k);
    const EventKind e = ContactEvent(kind);
    EXPECT_EQ(std::string(control::ToString(e)), std::string("contact_") + twin::ToString(kind));
    seen.insert(e);
  }
  EXPECT_EQ(seen.size(), static_cast<size_t>(twin::kNumContactKinds));
  EXPECT_EQ(ContactEvent(ContactKind::kRobotHuman), EventKind::kContactRobotHuman);
  EXPECT_EQ(ContactEvent(ContactKind::kLoadLoad), EventKind::kContactLoadLoad);
}

}  // namespace
}  // namespace safecell::sim
