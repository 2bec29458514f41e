#pragma once
// The tracker tests' walks on the avatar's own gait: the paper scenario's
// (set-offs, stops, the stride's bob and sway) and a brisk one (1.6 m/s,
// 0.6 s ramps: a true peak of 4 m/s^2).

#include <vector>

#include "scenario/scenario.h"
#include "tests/test_util.h"
#include "twin/operator_script.h"

namespace safecell::perception::testing {

struct GaitWalk {
  const char* name;
  twin::OperatorScriptConfig script;
  double stature;
};

inline std::vector<GaitWalk> PaperAndBriskWalks() {
  // The paper's walk only: its calibration is of the cell's watchers, which these tests do not use.
  const scenario::ScenarioConfig c =
      scenario::LoadScenario(safecell::testing::SourcePath("scenarios/paper.yaml"), {{"perception.z_d", "~"}});
  const scenario::PersonConfig& person = c.persons.at(0);
  twin::OperatorScriptConfig brisk = person.script;
  brisk.ramp_time = 0.6;
  for (auto& a : brisk.actions)
    if (a.kind == twin::OperatorAction::Kind::kWalk) a.speed = 1.6;
  return {{"paper walk", person.script, person.stature}, {"brisk walk", brisk, person.stature}};
}

}  // namespace safecell::perception::testing
