#pragma once
// What integration advances for one robot (the plant's state), and the
// bookkeeping of its limit hits.

#include <Eigen/Core>
#include <vector>

namespace safecell::sim {

struct RobotState {
  Eigen::VectorXd q, q_dot;  // (n) joint positions (rad or m) and velocities
  // Per joint: time of the last tick spent at a limit (-inf if never). A hit
  // is logged when the joint has been free of that limit for PlantStage::kRearm_s.
  std::vector<double> last_position_limit, last_velocity_limit;  // (n)
  // Per joint: since when it has been held at a position limit without a
  // break (+inf while free): the divergence check's saturation.
  std::vector<double> pinned_since;  // (n)
};

}  // namespace safecell::sim
