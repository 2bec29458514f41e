#pragma once
// What the robots' joints allow the shield's catch-up (control/catch_up_profile.h),
// derived once from the scenario, the URDF and the nominal path (declared
// data, never the run's truth). Each robot is traced along the path at
// start-up as the formation's plan assumes it moves: its base carried
// rigidly with the load in plan (the holonomic base does not turn), its arm
// solved to its grasp by Newton steps on the arm's geometric Jacobian from
// the sample before (to 1e-9 m and rad), with the rates exact: the base's
// from the load's plan twist, the arm's from J_arm dq_arm/ds = (the grasp's
// twist) - J_base dq_base/ds. The share at a sample is the largest
// |dq_j/ds| / v_max_j over robots and joints.
//
// This is a model of the plan, not of the run: the controller resolves the
// same motion with a free base and a posture task in the null space, so its
// joints differ from the trace by what the bases drift (measured: a plant
// share of 0.93 where the trace allows 0.90). Where an arm does not solve
// (out of reach, singular, beyond a joint limit) the share is unknown
// (+inf: the nominal rate there), and the trace restarts from the last
// solved configuration. A robot whose first two joints are not prismatic
// along the world's x and y, or whose arm is not six joints, gets +inf
// everywhere (no catch-up faster than nominal).

#include "control/catch_up_profile.h"
#include "sim/cell_model.h"

#include <Eigen/Core>
#include <vector>

namespace safecell::sim {

// The formation traced along its path: at s = k * step, each robot's
// configuration and joint rates per unit s (both empty where not known).
struct FormationTrace {
  double step = 0.02;
  std::vector<std::vector<Eigen::VectorXd>> q, dq_ds;  // [k][robot]
  long unknown = 0;                                     // samples with a robot not solved
};

// `start_q`: each robot's start configuration (SolveStartConfigurations).
FormationTrace TraceFormation(const CellModel& model, const std::vector<Eigen::VectorXd>& start_q,
                              double table_step = 0.02);
// The joints' share per unit rate from a trace (+inf where it is unknown).
control::JointRateUse JointRateUseOf(const CellModel& model, const FormationTrace& trace);
inline control::JointRateUse BuildJointRateUse(const CellModel& model, const std::vector<Eigen::VectorXd>& start_q,
                                               double table_step = 0.02) {
  return JointRateUseOf(model, TraceFormation(model, start_q, table_step));
}

}  // namespace safecell::sim
