#pragma once
// Stage 9, the robot plant (truth): each robot's joint accelerations y_i are
// integrated over one step (semi-implicit Euler; Assumption 1: the inner
// loops track the commanded accelerations), the velocity then the position
// limits enforced; a hit is an event when the joint was free for kRearm_s.
// Reads: y (N), the joint limits. Writes: q, q_dot at t + dt.

#include <vector>

#include "control/event_sink.h"
#include "sim/cell_model.h"
#include "sim/robot_state.h"

namespace safecell::sim {

class PlantStage {
 public:
  static constexpr double kRearm_s = 0.05;

  explicit PlantStage(const CellModel& model) : model_(model) {}
  // Advances `robots` from t to t_next = t + dt.
  void Run(double t_next, const std::vector<Eigen::VectorXd>& y, std::vector<RobotState>* robots,
           control::EventSink* events);
  long limit_hits() const { return limit_hits_; }
  // The largest |q_dot_j| / v_max_j of any robot's joint so far (after the
  // velocity limit: at most 1).
  double joint_speed_share_max() const { return joint_speed_share_max_; }

 private:
  const CellModel& model_;
  long limit_hits_ = 0;
  double joint_speed_share_max_ = 0.0;
};

}  // namespace safecell::sim
