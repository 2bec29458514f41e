// Scenario validation: one test per class of error, each checking that the
// message names the field; and that every problem is reported at once; the
// paper scenario and every scenario of the library valid; several operators.
// (Z_d calibrations, --set overrides, hostile input and the method-specific
// fields: scenario_*_test.cc.)
#include "scenario/scenario.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/scenario/scenario_problems.h"
#include "tests/test_util.h"

namespace safecell::scenario {
namespace {

using namespace scenario_testing;  // Paper, Problems, ExpectOneProblem (scenario_problems.h)
using testing::Replace;

TEST(Scenario, ThePaperScenarioIsValid) {
  const ScenarioConfig c = LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  EXPECT_EQ(c.workers.size(), 3u);
  EXPECT_EQ(c.leader, 0);
  EXPECT_EQ(c.controller.gains.estimator.k1, 200.0);
  EXPECT_EQ(c.controller.gains.observer.k_o, 20.0);
  EXPECT_EQ(c.controller.safety.f_min, 3.5);
  EXPECT_EQ(c.controller.safety.f.g2, 0.5);
  EXPECT_EQ(c.controller.safety.impedance.D(1, 1), 6.5);
  EXPECT_EQ(c.waypoints.size(), 13u);
  EXPECT_EQ(c.loads.size(), 2u);
  EXPECT_EQ(c.waypoints[0].grasp, "load1");
  EXPECT_DOUBLE_EQ(c.persons[0].stature, 1.75);
  EXPECT_TRUE(c.world_enabled);
  EXPECT_EQ(c.watchers.size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(c.urdf_path));
}

TEST(Scenario, EveryScenarioInTheLibraryIsValid) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(testing::SourcePath("scenarios"))) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(LoadScenario(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 3);
}

TEST(Scenario, TheValidationSection) {
  const ScenarioConfig d = LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  EXPECT_TRUE(d.validation.enabled);
  EXPECT_EQ(d.validation.backend, "fcl");
  EXPECT_DOUBLE_EQ(d.validation.ssm.human_speed, 1.6);  // ISO 13855
  const ScenarioConfig c = LoadScenarioFromString(
      Paper() + "\nvalidation:\n  backend: bullet\n  min_human_clearance: 0.2\n  ssm: {reaction_time: 0.3, intrusion: 0.208}\n",
      "test.yaml", testing::SourcePath("scenarios"));
  EXPECT_EQ(c.validation.backend, "bullet");
  EXPECT_DOUBLE_EQ(c.validation.min_human_clearance, 0.2);
  EXPECT_DOUBLE_EQ(c.validation.ssm.reaction_time, 0.3);
  EXPECT_DOUBLE_EQ(c.validation.ssm.intrusion, 0.208);
  ExpectOneProblem(Paper() + "\nvalidation: {backend: ode}\n", "validation.backend", "fcl");
  ExpectOneProblem(Paper() + "\nvalidation: {ssm: {robot_deceleration: 0}}\n", "validation.ssm.robot_deceleration", "> 0");
}

TEST(Scenario, UnknownKey) {
  ExpectOneProblem(Replace(Paper(), "  k_o: 20.0", "  k_o: 20.0\n  k_0: 20.0"), "control.k_0", "unknown key");
}

TEST(Scenario, MissingField) {
  ExpectOneProblem(Replace(Paper(), "  k_o: 20.0\n", ""), "control.k_o", "missing");
}

TEST(Scenario, WrongType) {
  ExpectOneProblem(Replace(Paper(), "k_o: 20.0", "k_o: fast"), "control.k_o", "must be a number, got 'fast'");
  ExpectOneProblem(Replace(Paper(), "k_o: 20.0", "k_o: [1, 2]"), "control.k_o", "must be a number");
  ExpectOneProblem(Replace(Paper(), "k_o: 20.0", "k_o: .nan"), "control.k_o", "finite");
  ExpectOneProblem(Replace(Paper(), "base_start: [-3.0, 3.25]", "base_start: [-3.0]"),
                   "robots.workers[0].base_start", "list of 2 numbers");
}

TEST(Scenario, DisconnectedGraph) {
  ExpectOneProblem(Replace(Paper(), "edges: [[wo1, wo2], [wo2, wo3], [wo3, wo1]]", "edges: [[wo1, wo2]]"),
                   "graph.edges", "not connected");
}

TEST(Scenario, LeaderThatIsNotAWorker) {
  const auto p = Problems(Replace(Paper(), "leader: wo1", "leader: wa1"));
  ASSERT_GE(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("graph.leader:", 0), 0u) << p[0];
  EXPECT_NE(p[0].find("'wa1' is not a worker"), std::string::npos) << p[0];
}

TEST(Scenario, NonPositiveGain) {
  ExpectOneProblem(Replace(Paper(), "k_sigma: 10.0", "k_sigma: -1"), "control.k_sigma", "got -1 (a gain (> 0))");
  ExpectOneProblem(Replace(Paper(), "k_r2: 12.0", "k_r2: 0"), "safety.impedance.k_r2", "must be > 0");
  ExpectOneProblem(Replace(Paper(), "K: [10.0, 10.0, 10.0]", "K: [10.0, 0.0, 10.0]"), "safety.impedance.K",
                   "positive definite");
}

TEST(Scenario, NegativeFMin) {
  ExpectOneProblem(Replace(Paper(), "f_min: 3.5", "f_min: -0.5"), "safety.f_min", "got -0.5 (the paper requires f_min >= 0)");
}

TEST(Scenario, FileThatDoesNotExist) {
  try {
    LoadScenario("/no/such/scenario.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/scenario.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

TEST(Scenario, MissingUrdfNamesTheResolvedPath) {
  ExpectOneProblem(Replace(Paper(), "../assets/worker/smart5six_worker.urdf", "../assets/nope.urdf"), "robots.urdf",
                   "assets/nope.urdf' does not exist");
}

TEST(Scenario, NotYaml) {
  const auto p = Problems("scenario: [unclosed\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("line"), std::string::npos) << p[0];
}

TEST(Scenario, TheCellsSections) {
  ExpectOneProblem(Replace(Paper(), "grasp: load1}", "grasp: load9}"), "task.waypoints[0].grasp", "not one of task.loads");
  ExpectOneProblem(Replace(Paper(), "stature: 1.75", "stature: 3.0"), "operator.stature", "[1, 2.2] m");
  ExpectOneProblem(Replace(Paper(), "margin: 0.001", "margin: 0.04"), "world.margin", "[0, 0.01] m");
  ExpectOneProblem(Replace(Paper(), "meshes: ../assets/meshes", "meshes: ../assets/nothing"), "cell.meshes", "does not exist");
  ExpectOneProblem(Replace(Paper(), "kind: depositing", "kind: conveyor"), "cell.stations[2].kind", "must be one of");
}

// cell.occluders: boxes on the floor, each named, sized and (optionally) turned.
TEST(Scenario, Occluders) {
  const std::string stations = "    - {name: w2, kind: waypoint, position: [-1.559, -2.630]}\n";
  auto with = [&](const std::string& occluders) {
    return Replace(PaperDeclaredZd(), stations, stations + "  occluders:\n" + occluders);
  };
  const ScenarioConfig c = LoadScenarioFromString(
      with("    - {name: pillar, position: [1.0, 2.0], size: [0.4, 0.5, 3.0], yaw_deg: 90}\n"), "occluders.yaml",
      testing::SourcePath("scenarios"));
  ASSERT_EQ(c.occluders.size(), 1u);
  EXPECT_EQ(c.occluders[0].name, "pillar");
  EXPECT_EQ(c.occluders[0].position, Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(c.occluders[0].size, Eigen::Vector3d(0.4, 0.5, 3.0));
  EXPECT_DOUBLE_EQ(c.occluders[0].yaw, M_PI / 2);
  ExpectOneProblem(with("    - {name: pillar, position: [1.0, 2.0]}\n"), "cell.occluders[0].size", "missing");
  ExpectOneProblem(with("    - {name: pillar, position: [1.0, 2.0], size: [0.4, 0.0, 3.0]}\n"),
                   "cell.occluders[0].size[1]", "[0.01, 50] m");
  ExpectOneProblem(with("    - {name: ds, position: [1.0, 2.0], size: [0.4, 0.4, 3.0]}\n"), "cell.occluders[0].name",
                   "already names a station or an occluder");
  ExpectOneProblem(with("    - {name: pillar, position: [1.0, 2.0], size: [0.4, 0.4, 3.0], colour: red}\n"),
                   "cell.occluders[0].colour", "unknown key");
}

TEST(Scenario, EveryProblemIsReportedAtOnce) {
  std::string y = Paper();
  y = Replace(y, "k_sigma: 10.0", "k_sigma: -1");
  y = Replace(y, "f_min: 3.5", "f_min: -0.5");
  y = Replace(y, "  k_o: 20.0", "  k_o: 20.0\n  gain_typo: 1");
  y = Replace(y, "{walk_to: bs2, speed: 1.2}", "{walk_to: bs9, speed: 1.2}");
  const auto p = Problems(y);
  ASSERT_EQ(p.size(), 4u);
  std::string all;
  for (const auto& s : p) all += s + "\n";
  for (const char* field : {"control.k_sigma:", "safety.f_min:", "control.gain_typo:", "operator.script[5].walk_to:"}) {
    EXPECT_NE(all.find(field), std::string::npos) << field << " not in\n" << all;
  }
}

TEST(Scenario, AKeyThatIsAListOrAMappingIsAProblemNotACrash) {
  auto p = Problems(Replace(Paper(), "network:\n", "network:\n  ? [a, b]\n  : 1\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("a key must be a plain name"), std::string::npos) << p[0];
  p = Problems(Replace(Paper(), "network:\n", "network:\n  {x: 1}: 2\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("a key must be a plain name"), std::string::npos) << p[0];
}


// Several persons: `operators:` a list of named persons (vests orange then
// yellow by default); the two forms are exclusive; names are unique; two
// may share a vest (the watchers then associate, not match colours).
TEST(Scenario, SeveralOperatorsAreAListOfNamedPersons) {
  const std::string two = testing::ReadFile(testing::SourcePath("scenarios/two_operators.yaml"));
  const ScenarioConfig c = LoadScenarioFromString(two, "two_operators.yaml", testing::SourcePath("scenarios"));
  ASSERT_EQ(c.persons.size(), 2u);
  EXPECT_EQ(c.persons[0].name, "ana");
  EXPECT_EQ(c.persons[1].name, "ben");
  EXPECT_EQ(c.persons[1].vest, twin::Vest::kYellow);
  EXPECT_DOUBLE_EQ(c.persons[1].stature, 1.85);
  EXPECT_EQ(c.persons[1].script.actions.size(), 4u);
  const ScenarioConfig p = LoadScenarioFromString(Paper(), "paper.yaml", testing::SourcePath("scenarios"));
  ASSERT_EQ(p.persons.size(), 1u);
  EXPECT_EQ(p.persons[0].name, "operator");
  EXPECT_EQ(p.persons[0].vest, twin::Vest::kOrange);

  EXPECT_TRUE(Problems(Replace(two, "    vest: yellow", "    vest: orange")).empty());
  ExpectOneProblem(Replace(two, "    vest: yellow", "    vest: green"), "operators[1].vest", "'orange' or 'yellow'");
  ExpectOneProblem(Replace(two, "  - name: ben", "  - name: ana"), "operators[1].name", "already");
  ExpectOneProblem(Replace(two, "  - name: ben\n", "  - \n"), "operators[1].name", "missing");
  ExpectOneProblem(two + "\noperator: {start: bs1, stature: 1.75, script: [{pause: 1}]}\n", "operators", "not both");
}

}  // namespace
}  // namespace safecell::scenario
