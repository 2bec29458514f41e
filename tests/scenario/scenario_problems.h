#pragma once
// The scenario tests' shared helpers: the paper scenario's text (and that
// text with Z_d declared), the problems the loader reports for a text, and
// the check that there is exactly one, naming its field.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "scenario/scenario.h"
#include "tests/test_util.h"

namespace safecell::scenario::scenario_testing {

inline std::string Paper() { return testing::ReadFile(testing::SourcePath("scenarios/paper.yaml")); }
// paper.yaml with Z_d declared: its calibration (of these very watchers and
// this cell) would not fit a test's other cell or sensor.
inline std::string PaperDeclaredZd() {
  return testing::Replace(Paper(), "  z_d: {calibration: calibration/paper_cell.json}\n", "");
}

// The problems reported for `yaml`, or none.
inline std::vector<std::string> Problems(const std::string& yaml) {
  try {
    LoadScenarioFromString(yaml, "test.yaml", testing::SourcePath("scenarios"));
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos);
    return e.problems();
  }
  return {};
}

// Exactly one problem, starting with the field path `field`, mentioning `what`.
inline void ExpectOneProblem(const std::string& yaml, const std::string& field, const std::string& what) {
  const auto p = Problems(yaml);
  ASSERT_EQ(p.size(), 1u) << (p.empty() ? "no problem reported" : p[0]);
  EXPECT_EQ(p[0].rfind(field + ":", 0), 0u) << p[0];
  EXPECT_NE(p[0].find(what), std::string::npos) << p[0];
}

}  // namespace safecell::scenario::scenario_testing
