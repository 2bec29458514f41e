// Composable scenarios: `base:` (maps merge, lists replace unless addressed
// by index, null removes), --set on top, and the resolved text.
#include <filesystem>
#include <cmath>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "scenario/scenario.h"
#include "tests/test_util.h"

namespace safecell::scenario {
namespace {

namespace fs = std::filesystem;

// A scratch folder for scenario files, removed at the end of the test.
class ScenarioBase : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("safecell_base_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
  static std::string Paper() { return testing::SourcePath("scenarios/paper.yaml"); }
  // The problems of loading `path`, or none.
  static std::vector<std::string> Problems(const std::string& path) {
    try {
      LoadScenario(path);
    } catch (const ScenarioError& e) {
      return e.problems();
    }
    return {};
  }
  fs::path dir_;
};

TEST_F(ScenarioBase, AFieldChangedOverABaseIsThatFieldSetOnTheBase) {
  const std::string f = Write("fast.yaml", "base: " + Paper() + "\nnetwork: {drop_probability: 0.1}\nseed: 9\n");
  const ScenarioConfig derived = LoadScenario(f);
  const ScenarioConfig set = LoadScenario(Paper(), {{"network.drop_probability", "0.1"}, {"seed", "9"}});
  EXPECT_EQ(derived.resolved_text, set.resolved_text);
  EXPECT_DOUBLE_EQ(derived.controller.bus.drop_probability, 0.1);
  EXPECT_EQ(derived.seed, 9u);
  // Everything else is the base's.
  const ScenarioConfig paper = LoadScenario(Paper());
  EXPECT_EQ(derived.workers.size(), paper.workers.size());
  EXPECT_EQ(derived.controller.bus.delay_ticks, paper.controller.bus.delay_ticks);
  EXPECT_DOUBLE_EQ(derived.controller.gains.estimator.k1, paper.controller.gains.estimator.k1);
}

TEST_F(ScenarioBase, AListIsReplacedWholeUnlessItsItemsAreAddressedByIndex) {
  const ScenarioConfig paper = LoadScenario(Paper());
  ASSERT_GE(paper.persons[0].script.actions.size(), 6u);
  const std::string by_index = Write("a.yaml", "base: " + Paper() + "\noperator:\n  script:\n    5: {speed: 1.4}\n");
  const ScenarioConfig a = LoadScenario(by_index);
  ASSERT_EQ(a.persons[0].script.actions.size(), paper.persons[0].script.actions.size());
  for (std::size_t i = 0; i < a.persons[0].script.actions.size(); ++i) {
    const double expect = i == 5 ? 1.4 : paper.persons[0].script.actions[i].speed;
    EXPECT_DOUBLE_EQ(a.persons[0].script.actions[i].speed, expect) << "item " << i;
    EXPECT_EQ(a.persons[0].script.actions[i].kind, paper.persons[0].script.actions[i].kind) << "item " << i;
  }
  const std::string whole = Write("b.yaml", "base: " + Paper() + "\noperator:\n  script: [{pause: 3.0}]\n");
  EXPECT_EQ(LoadScenario(whole).persons[0].script.actions.size(), 1u);
  // An index the base's list does not have is an error naming it.
  const auto p = Problems(Write("c.yaml", "base: " + Paper() + "\noperator: {script: {40: {speed: 1.0}}}\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("operator.script[40]:", 0), 0u) << p[0];
  EXPECT_NE(p[0].find("has 8 items"), std::string::npos) << p[0];
}

TEST_F(ScenarioBase, ANullRemovesTheBasesKey) {
  const std::string f = Write("two.yaml", "base: " + Paper() + R"(
operator: ~
operators:
  - {name: ana, start: bs1, stature: 1.75, script: [{pause: 1.0}]}
  - {name: ben, start: bs2, stature: 1.80, script: [{pause: 1.0}]}
)");
  const ScenarioConfig c = LoadScenario(f);
  ASSERT_EQ(c.persons.size(), 2u);
  EXPECT_EQ(c.persons[1].name, "ben");
  EXPECT_EQ(c.resolved_text.find("\noperator:"), std::string::npos) << c.resolved_text;
}

TEST_F(ScenarioBase, BasesChainAndPathsStayRelativeToTheFileThatStatesThem) {
  // sub/b.yaml extends a copy of paper.yaml in another folder whose relative
  // paths (meshes, URDF) point back into the source tree.
  std::string text = testing::ReadFile(Paper());
  text = testing::Replace(text, "../assets/meshes", testing::SourcePath("assets/meshes"));
  text = testing::Replace(text, "../assets/worker/smart5six_worker.urdf", "urdf/worker.urdf");
  fs::create_directories(dir_ / "base/urdf");
  fs::copy(testing::SourcePath("assets/worker"), dir_ / "base/urdf", fs::copy_options::recursive);
  fs::rename(dir_ / "base/urdf/smart5six_worker.urdf", dir_ / "base/urdf/worker.urdf");
  // perception.z_d.calibration too: relative to the base's own folder.
  fs::create_directories(dir_ / "base/calibration");
  fs::copy(testing::SourcePath("scenarios/calibration/paper_cell.json"), dir_ / "base/calibration/paper_cell.json");
  Write("base/a.yaml", text);
  Write("sub/b.yaml", "base: ../base/a.yaml\nseed: 4\n");
  const std::string c = Write("sub/deeper/c.yaml", "base: ../b.yaml\nduration: 50.0\n");
  const ScenarioConfig cfg = LoadScenario(c);
  EXPECT_EQ(cfg.seed, 4u);
  EXPECT_DOUBLE_EQ(cfg.duration, 50.0);
  EXPECT_EQ(fs::path(cfg.urdf_path), (dir_ / "base/urdf/worker.urdf").lexically_normal());
  // The resolved text runs from anywhere: its paths are absolute.
  EXPECT_NE(cfg.resolved_text.find((dir_ / "base/urdf/worker.urdf").lexically_normal().string()), std::string::npos);
  EXPECT_NE(cfg.resolved_text.find((dir_ / "base/calibration/paper_cell.json").lexically_normal().string()),
            std::string::npos);
  EXPECT_NE(cfg.validation.ssm.z_d_source.find("paper_cell.json"), std::string::npos);
}

TEST_F(ScenarioBase, ALoopOfBasesOrAMissingBaseIsAnErrorNamingTheFiles) {
  const std::string a = Write("a.yaml", "base: b.yaml\nseed: 1\n");
  Write("b.yaml", "base: a.yaml\nseed: 2\n");
  auto p = Problems(a);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("loops"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("b.yaml"), std::string::npos) << p[0];
  p = Problems(Write("self.yaml", "base: self.yaml\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("loops"), std::string::npos) << p[0];
  p = Problems(Write("m.yaml", "base: nowhere.yaml\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find((dir_ / "nowhere.yaml").string()), std::string::npos) << p[0];
  p = Problems(Write("n.yaml", "base: [paper.yaml]\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("base: must be the file"), std::string::npos) << p[0];
  // A base's own problems name the base file.
  Write("broken.yaml", "scenario: x\nseed: 1\nseed: 2\n");
  try {
    LoadScenario(Write("d.yaml", "base: broken.yaml\n"));
    FAIL() << "a base with a key given twice was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("given twice"), std::string::npos) << e.what();
  }
}

TEST_F(ScenarioBase, TheResolvedTextLoadsToTheSameScenario) {
  for (const char* name : {"paper.yaml", "two_operators.yaml", "stands_on_path.yaml"}) {
    const ScenarioConfig c =
        LoadScenario(testing::SourcePath(std::string("scenarios/") + name), {{"network.drop_probability", "0.05"}});
    const std::string again = Write("resolved.yaml", c.resolved_text);
    const ScenarioConfig d = LoadScenario(again);
    EXPECT_EQ(d.resolved_text, c.resolved_text) << name;
    EXPECT_EQ(d.urdf_path, c.urdf_path) << name;
    EXPECT_EQ(d.mesh_dir, c.mesh_dir) << name;
    EXPECT_DOUBLE_EQ(d.controller.bus.drop_probability, 0.05) << name;
    EXPECT_EQ(d.persons.size(), c.persons.size()) << name;
    EXPECT_EQ(d.waypoints.size(), c.waypoints.size()) << name;
  }
}

TEST_F(ScenarioBase, ASetAppliesAfterTheBaseAndAWrongPathListsTheKeysAtThatLevel) {
  const std::string f = Write("d.yaml", "base: " + Paper() + "\nnetwork: {drop_probability: 0.1}\n");
  EXPECT_DOUBLE_EQ(LoadScenario(f, {{"network.drop_probability", "0.2"}}).controller.bus.drop_probability, 0.2);
  try {
    LoadScenario(f, {{"network.drop_probabilty", "0.2"}});
    FAIL() << "a misspelled --set path was accepted";
  } catch (const ScenarioError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("network.drop_probabilty"), std::string::npos) << w;
    EXPECT_NE(w.find("drop_probability"), std::string::npos) << w;
    EXPECT_NE(w.find("delay_ticks"), std::string::npos) << w;
  }
}

// robots.formation: N workers around the load, their graph, as if listed.
TEST_F(ScenarioBase, AFormationLaysOutNWorkersTheirGraspsAndTheirGraph) {
  auto formation = [&](const std::string& f) {
    return Write("f.yaml", "base: " + Paper() + "\nrobots: {workers: ~, formation: " + f + "}\ngraph: ~\n");
  };
  const ScenarioConfig c = LoadScenario(formation("{count: 5, radius: 1.45, graph: ring, start_deg: 0}"));
  ASSERT_EQ(c.workers.size(), 5u);
  const Eigen::Vector2d ps1(-3.0, 1.8);  // the first waypoint's station
  for (std::size_t k = 0; k < 5; ++k) {
    const double th = 2.0 * M_PI * static_cast<double>(k) / 5.0;
    EXPECT_EQ(c.workers[k].name, "wo" + std::to_string(k + 1));
    EXPECT_NEAR((c.workers[k].base_start - ps1).norm(), 1.45, 1e-4) << k;
    EXPECT_NEAR(std::atan2(c.workers[k].base_start.y() - ps1.y(), c.workers[k].base_start.x() - ps1.x()),
                std::atan2(std::sin(th), std::cos(th)), 1e-4)
        << k;
    EXPECT_NEAR(c.workers[k].grasp_p_L.head<2>().norm(), 0.45, 1e-4) << k;
    EXPECT_NEAR(c.workers[k].grasp_p_L.z(), 0.0, 1e-12);
    // The first joint towards the load, within (-180, 180].
    EXPECT_NEAR(c.workers[k].arm_seed(0), std::atan2(std::sin(th), std::cos(th)), 1e-4) << k;
  }
  ASSERT_EQ(c.edges.size(), 5u);  // a ring
  std::set<std::pair<int, int>> ring(c.edges.begin(), c.edges.end());
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(ring.count({k, (k + 1) % 5}) || ring.count({(k + 1) % 5, k})) << k;
  EXPECT_EQ(c.leader, 0);
  EXPECT_NE(c.resolved_text.find("name: wo5"), std::string::npos) << "config shows the generated workers";
  EXPECT_EQ(LoadScenario(formation("{count: 4, radius: 1.45, graph: complete}")).edges.size(), 6u);
  EXPECT_EQ(LoadScenario(formation("{count: 6, radius: 1.45, graph: path}")).edges.size(), 5u);
  // Eight bases on a 1.45 m circle stand 1.11 m apart: their chassis overlap.
  auto p = Problems(formation("{count: 8, radius: 1.45}"));
  ASSERT_FALSE(p.empty());
  EXPECT_NE(p[0].find("1.15"), std::string::npos) << p[0];
  EXPECT_EQ(LoadScenario(formation("{count: 8, radius: 1.6}")).workers.size(), 8u);
}

TEST_F(ScenarioBase, AFormationBesideListedWorkersOrEdgesIsRefused) {
  auto p = Problems(Write("a.yaml", "base: " + Paper() + "\nrobots: {formation: {count: 3, radius: 1.45}}\n"));
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("not both"), std::string::npos) << p[0];
  EXPECT_NE(p[1].find("graph.edges"), std::string::npos) << p[1];
  p = Problems(Write("b.yaml", "base: " + Paper() + "\nrobots: {workers: ~, formation: {count: 1, radius: 1.45}}\ngraph: ~\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("robots.formation.count:", 0), 0u) << p[0];
  p = Problems(Write("c.yaml", "base: " + Paper() +
                                   "\nrobots: {workers: ~, formation: {count: 3, radius: 1.45, graph: star}}\ngraph: ~\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("ring, complete or path"), std::string::npos) << p[0];
}

}  // namespace
}  // namespace safecell::scenario
