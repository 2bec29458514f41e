// The method-specific fields (safety.shield.*, safety.protective.*,
// safety.impedance.*): each honoured under its own safety method and refused
// under the others, and their values reaching their method.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "scenario/field_bounds.h"
#include "scenario/scenario.h"
#include "tests/test_util.h"

namespace safecell::scenario {
namespace {

// Every field that only one safety method reads (the table of field bounds:
// safety.shield.* for the shield, safety.protective.* for the protective
// layer, safety.impedance.* for the paper's law) is honoured under its own
// method and refused, with the reason and the way out, under each other.
// Fields the table does not bound (the impedance matrices) are walked by
// hand.
struct MethodScenario {
  std::string section;                     // "safety.shield."
  std::string file;                        // a scenario of that method ...
  std::vector<FieldOverride> method;       // ... with these overrides
};

std::vector<MethodScenario> MethodScenarios() {
  const std::string head_on = testing::SourcePath("scenarios/head_on.yaml");  // the default method, the shield
  return {{"safety.shield.", head_on, {}},
          {"safety.protective.", head_on, {{"safety.method", "protective"}}},
          {"safety.impedance.", testing::SourcePath("scenarios/paper.yaml"), {}}};  // method: paper
}

TEST(MethodFields, EachMethodSpecificFieldIsHonouredUnderItsMethodAndRefusedUnderTheOthers) {
  std::vector<std::pair<std::string, std::string>> fields;  // path, a valid value
  for (const FieldBound& b : FieldBounds()) {
    const std::string path = b.path;
    bool specific = false;
    for (const auto& m : MethodScenarios()) specific = specific || path.rfind(m.section, 0) == 0;
    if (!specific || path.find("[]") != std::string::npos) continue;
    // A value inside the bounds that no check beyond them refuses: the midpoint, or just above lo.
    double v = std::isfinite(b.hi) ? 0.5 * (b.lo + b.hi) : b.lo + 1.0;
    if (path == "safety.protective.v_human") v = 2.0;
    if (path == "safety.protective.brake_accel") v = 1.0;   // <= max_path_accel
    if (path == "safety.protective.switch_margin") v = 0.1;  // <= release_margin
    if (path == "safety.protective.release_margin") v = 0.5;
    if (path == "safety.shield.human_speed") v = 2.0;        // >= 1.6
    if (path == "safety.shield.human_speed_near") v = 2.5;   // >= 2.0
    if (path == "safety.shield.limb_speed") v = 2.0;         // >= 1.6
    if (path == "safety.shield.brake_accel") v = 0.5;        // <= stop_decel
    if (path == "safety.shield.catch_up_accel") v = 1.5;     // <= scaling.max_path_accel
    fields.emplace_back(path, b.integer ? std::to_string(static_cast<long>(v)) : std::to_string(v));
  }
  for (const char* m : {"M", "D", "K"}) fields.emplace_back(std::string("safety.impedance.") + m, "[2.0, 2.0, 2.0]");
  std::map<std::string, int> count;
  for (const auto& [path, value] : fields) {
    for (const auto& m : MethodScenarios()) {
      std::vector<FieldOverride> with = m.method;
      with.push_back({path, value});
      const std::string section = path.substr(0, path.find('.', 7) + 1);
      if (section == m.section) {
        // Its own method reads it: the scenario loads, and a value changed is a config changed.
        ++count[section];
        const ScenarioConfig base = LoadScenario(m.file, m.method);
        ScenarioConfig loaded;
        ASSERT_NO_THROW(loaded = LoadScenario(m.file, with)) << path << " = " << value;
        EXPECT_NE(loaded.resolved_text, base.resolved_text) << path;
        continue;
      }
      // Another method refuses the section, naming it, the method and the way out.
      try {
        LoadScenario(m.file, with);
        ADD_FAILURE() << path << " accepted under " << m.section;
      } catch (const ScenarioError& e) {
        const std::string name = section.substr(0, section.size() - 1) + ":";
        bool named = false;
        for (const std::string& p : e.problems()) {
          named = named || (p.rfind(name, 0) == 0 && p.find("read only under method:") != std::string::npos &&
                            p.find("~") != std::string::npos);
        }
        EXPECT_TRUE(named) << path << " under " << m.section << ": " << e.what();
      }
    }
  }
  EXPECT_GE(count["safety.protective."], 20);
  EXPECT_GE(count["safety.impedance."], 10);
  EXPECT_GE(count["safety.shield."], 15);
}

// The impedance section's values reach the paper's law; the protective
// layer's and the shield's reach theirs (a spot check of the walk above).
TEST(MethodFields, TheValuesReachTheirMethod) {
  const ScenarioConfig p = LoadScenario(testing::SourcePath("scenarios/paper.yaml"), {{"safety.impedance.k_r1", "7.5"}});
  EXPECT_EQ(p.controller.safety.impedance.k_r1, 7.5);
  const ScenarioConfig q = LoadScenario(testing::SourcePath("scenarios/head_on.yaml"),
                                        {{"safety.method", "protective"}, {"safety.protective.evade_speed", "0.7"}});
  EXPECT_EQ(q.controller.method, control::SafetyMethod::kProtective);
  EXPECT_EQ(q.controller.safety.protective.evade_speed, 0.7);
  const ScenarioConfig s =
      LoadScenario(testing::SourcePath("scenarios/head_on.yaml"), {{"safety.shield.reach_radius", "0.9"}});
  EXPECT_EQ(s.controller.method, control::SafetyMethod::kShield);
  EXPECT_EQ(s.controller.safety.shield.reach_radius, 0.9);
  const ScenarioConfig c = LoadScenario(testing::SourcePath("scenarios/head_on.yaml"),
                                        {{"safety.shield.catch_up_rate", "2.5"},
                                         {"safety.shield.catch_up_joint_fraction", "0.8"},
                                         {"safety.shield.catch_up_accel", "0.75"}});
  EXPECT_EQ(c.controller.safety.shield.catch_up.top_rate, 2.5);
  EXPECT_EQ(c.controller.safety.shield.catch_up.joint_fraction, 0.8);
  EXPECT_EQ(c.controller.safety.shield.catch_up.accel, 0.75);
}

// The catch-up brakes ahead of its bound at catch_up_accel: an acceleration
// the path may not brake at is refused, with both fields named.
TEST(MethodFields, ACatchUpFasterThanThePathMayBrakeIsRefused) {
  try {
    LoadScenario(testing::SourcePath("scenarios/head_on.yaml"), {{"safety.shield.catch_up_accel", "5"}});
    ADD_FAILURE() << "catch_up_accel 5 > max_path_accel 4 accepted";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("catch_up_accel"), std::string::npos) << what;
    EXPECT_NE(what.find("max_path_accel"), std::string::npos) << what;
  }
  for (const char* bad : {"0.5", "nan"}) {
    EXPECT_THROW(LoadScenario(testing::SourcePath("scenarios/head_on.yaml"), {{"safety.shield.catch_up_rate", bad}}),
                 ScenarioError)
        << bad;
  }
  EXPECT_THROW(LoadScenario(testing::SourcePath("scenarios/head_on.yaml"),
                            {{"safety.shield.catch_up_joint_fraction", "1.5"}}),
               ScenarioError);
}

}  // namespace
}  // namespace safecell::scenario
