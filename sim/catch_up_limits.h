#pragma once
// What the robots' joints allow the shield's catch-up (control/catch_up_profile.h),
// derived once from the scenario, the URDF and the nominal path (declared
// data, never the run's truth): each robot traced along the path at start-up
// as the formation's plan assumes it moves, its base carried rigidly with the
// load in plan (the holonomic base does not turn) and its arm solved to its
// grasp (Newton steps on the arm's geometric Jacobian from the sample before,
// to 1e-9), and at each sample the largest share of a joint's URDF velocity
// limit that one unit of path rate takes, max over robots and joints of
// |dq_j/ds| / v_max_j, with the rates exact: the base's from the load's plan
// twist, the arm's from J_arm dq_arm/ds = (the grasp's twist) - J_base
// dq_base/ds. Where an arm does not solve (out of reach, singular, beyond a
// joint limit) the share is unknown (+inf: the nominal rate there); a robot
// whose base is not two prismatic plan axes with a six-joint arm gets +inf
// everywhere (no catch-up faster than nominal).

#include "control/catch_up_profile.h"
#include "sim/cell_model.h"

#include <Eigen/Core>
#include <vector>

namespace safecell::sim {

// `start_q`: each robot's start configuration (SolveStartConfigurations).
control::JointRateUse BuildJointRateUse(const CellModel& model, const std::vector<Eigen::VectorXd>& start_q,
                                        double table_step = 0.02);

}  // namespace safecell::sim
