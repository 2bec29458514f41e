#pragma once
// Stage 3, loads (truth): the formation picks a load up or puts it down when
// the leader's path parameter reaches mid-dwell (never while avoiding); a
// carried load follows the grippers as the rigid fit of its grasp points to
// the tool points. Reads: the tool poses of this tick and the leader's s_r
// and mode of the previous tick (a one-tick delay, as a gripper command
// would have). Writes: the load poses, grasp/release events.

#include <Eigen/Geometry>
#include <vector>

#include "control/event_sink.h"
#include "sim/cell_model.h"

namespace safecell::sim {

struct LoadCommand {  // what the leader decided on the previous tick
  double s_r = 0.0;     // its path parameter, s
  bool avoiding = false;  // impedance mode: no grasp or release
};

class LoadStage {
 public:
  explicit LoadStage(const CellModel& model);
  void Run(double t, const LoadCommand& command, const Eigen::VectorXd& x, control::EventSink* events);
  const std::vector<Eigen::Isometry3d>& X_W_loads() const { return X_W_loads_; }  // (num loads)
  int attached_load() const { return attached_load_; }  // -1: none carried

 private:
  // The rigid transform that best maps the grasp points onto the tool points.
  Eigen::Isometry3d FitGraspFrame(const Eigen::VectorXd& x) const;

  const CellModel& model_;
  std::vector<Eigen::Isometry3d> X_W_loads_;
  size_t next_action_ = 0;
  int attached_load_ = -1;
  Eigen::Isometry3d X_fit_load_ = Eigen::Isometry3d::Identity();  // the load in the fitted grasp frame
};

}  // namespace safecell::sim
