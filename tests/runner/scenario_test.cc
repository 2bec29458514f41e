// Scenario validation: one test per class of error, each checking that the
// message names the field; and that every problem is reported at once.
#include "runner/scenario.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace safecell::runner {
namespace {

using testing::Replace;

std::string Paper() { return testing::ReadFile(testing::SourcePath("scenarios/paper.yaml")); }

// The problems reported for `yaml`, or none.
std::vector<std::string> Problems(const std::string& yaml) {
  try {
    LoadScenarioFromString(yaml, "test.yaml", testing::SourcePath("scenarios"));
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos);
    return e.problems();
  }
  return {};
}

// Exactly one problem, starting with the field path `field`, mentioning `what`.
void ExpectOneProblem(const std::string& yaml, const std::string& field, const std::string& what) {
  const auto p = Problems(yaml);
  ASSERT_EQ(p.size(), 1u) << (p.empty() ? "no problem reported" : p[0]);
  EXPECT_EQ(p[0].rfind(field + ":", 0), 0u) << p[0];
  EXPECT_NE(p[0].find(what), std::string::npos) << p[0];
}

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
  EXPECT_DOUBLE_EQ(c.stature, 1.75);
  EXPECT_TRUE(c.world_enabled);
  EXPECT_EQ(c.watchers.size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(c.urdf_path));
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
  ExpectOneProblem(Replace(Paper(), "k_sigma: 10.0", "k_sigma: -1"), "control.k_sigma", "must be > 0");
  ExpectOneProblem(Replace(Paper(), "k_r2: 12.0", "k_r2: 0"), "safety.impedance.k_r2", "must be > 0");
  ExpectOneProblem(Replace(Paper(), "K: [10.0, 10.0, 10.0]", "K: [10.0, 0.0, 10.0]"), "safety.impedance.K",
                   "positive definite");
}

TEST(Scenario, NegativeFMin) {
  ExpectOneProblem(Replace(Paper(), "f_min: 3.5", "f_min: -0.5"), "safety.f_min", "must be >= 0");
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
  ExpectOneProblem(Replace(Paper(), "stature: 1.75", "stature: 3.0"), "operator.stature", "[1.0, 2.2]");
  ExpectOneProblem(Replace(Paper(), "margin: 0.001", "margin: 0.04"), "world.margin", "(0, 0.01]");
  ExpectOneProblem(Replace(Paper(), "meshes: ../assets/meshes", "meshes: ../assets/nothing"), "cell.meshes", "does not exist");
  ExpectOneProblem(Replace(Paper(), "kind: depositing", "kind: conveyor"), "cell.stations[2].kind", "must be one of");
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

}  // namespace
}  // namespace safecell::runner
