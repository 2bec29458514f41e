// Overrides (--set PATH=VALUE): a field set in a list and in a mapping, the
// value read as YAML, and the same checks as the file's (a misspelled key, a
// wrong type, an index out of range, a malformed override).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "scenario/scenario.h"
#include "tests/scenario/scenario_problems.h"
#include "tests/test_util.h"

namespace safecell::scenario {
namespace {

using namespace scenario_testing;  // Paper, Problems, ExpectOneProblem (scenario_problems.h)

// ---- Overrides (--set PATH=VALUE): the same checks as the file ----

ScenarioConfig WithSet(const std::vector<std::string>& sets) {
  std::vector<FieldOverride> o;
  for (const auto& s : sets) o.push_back(ParseOverride(s));
  return LoadScenarioFromString(Paper(), "test.yaml", testing::SourcePath("scenarios"), o);
}

std::vector<std::string> SetProblems(const std::vector<std::string>& sets) {
  try {
    WithSet(sets);
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  return {};
}

TEST(ScenarioOverride, SetsAFieldInAListAndInAMapping) {
  const ScenarioConfig c = WithSet({"operator.script[3].speed=1.4", "network.drop_probability=0.1", "seed=9"});
  EXPECT_DOUBLE_EQ(c.persons[0].script.actions[3].speed, 1.4);
  EXPECT_DOUBLE_EQ(c.controller.bus.drop_probability, 0.1);
  EXPECT_EQ(c.seed, 9u);
}

TEST(ScenarioOverride, TheValueIsYaml) {
  const ScenarioConfig c = WithSet({"cell.floor_size=[15, 11]", "perception.z_d=~"});
  EXPECT_DOUBLE_EQ(c.floor_size.x(), 15.0);
  EXPECT_DOUBLE_EQ(c.floor_size.y(), 11.0);
}

TEST(ScenarioOverride, AMisspelledKeyListsTheValidKeysAtThatLevel) {
  const auto p = SetProblems({"network.drop_probabilty=0.1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("network.drop_probabilty:", 0), 0u) << p[0];
  EXPECT_NE(p[0].find("drop_probability"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("delay_ticks"), std::string::npos) << p[0];
}

TEST(ScenarioOverride, AWrongTypeIsTheFilesError) {
  const auto p = SetProblems({"control.k_o=fast"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("control.k_o:", 0), 0u) << p[0];
}

TEST(ScenarioOverride, AnIndexOutOfRangeOrIntoAMappingIsRefused) {
  auto p = SetProblems({"operator.script[99].speed=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("--set operator.script[99].speed"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("out of range"), std::string::npos) << p[0];
  p = SetProblems({"network[0]=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("not a list"), std::string::npos) << p[0];
  p = SetProblems({"duration.x=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("not a mapping"), std::string::npos) << p[0];
}

TEST(ScenarioOverride, AMalformedOverrideIsRefused) {
  EXPECT_THROW(ParseOverride("duration"), ScenarioError);
  EXPECT_THROW(ParseOverride("=3"), ScenarioError);
  const auto p = SetProblems({"operator..speed=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("empty key"), std::string::npos) << p[0];
}

}  // namespace
}  // namespace safecell::scenario
