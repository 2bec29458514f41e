#pragma once
// The cell's static obstacles as the leader knows them: the stations, the
// occluders and the floor outside its edge, as plan boxes with heights
// (built from the scenario by sim/formation_geometry.h). The protective
// layer's barriers and the shield's evasion room keep the formation off them.

#include <string>
#include <vector>

#include "control/plan_geometry.h"

namespace safecell::control {

struct CellObstacles {
  std::vector<PlanBox> boxes;
  std::vector<std::string> names;
};

}  // namespace safecell::control
