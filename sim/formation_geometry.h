#pragma once
// What the leader's protective layer is told about the cell, derived once
// from the scenario and the URDF (the declared geometry, never the run's
// truth):
//  - the formation's envelope in the load frame: per robot a base disc
//    (base_link, arm_base, shoulder: what stays round the joint-1 axis) and
//    an arm capsule from that axis to its grasp point (the arm works in the
//    vertical plane through both), plus a disc round the load; radii from
//    the collision meshes' vertices at the start configuration, plus
//    `safety.protective.envelope_margin` for tracking error and the base's
//    drift relative to the load;
//  - the static obstacles: each solid station's plan box (its mesh's
//    bounds) and the floor's outside (four boxes beyond its edges).

#include <vector>

#include "control/formation_envelope.h"
#include "control/protective_layer.h"
#include "sim/cell_model.h"
#include "sim/kinematics_stage.h"

namespace safecell::sim {

// `kinematics` holds the robots' start configurations (SolveStartConfigurations).
control::FormationEnvelope BuildFormationEnvelope(const CellModel& model, const KinematicsStage& kinematics);
control::CellObstacles BuildCellObstacles(const CellModel& model);

}  // namespace safecell::sim
