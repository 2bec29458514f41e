#pragma once
// The nominal reference of a cooperative transport: the load's pose (position
// and yaw) moves through waypoints, resting at each for a dwell time, with
// quintic (minimum-jerk) timing between them; the workers hold it in a fixed
// formation, each gripping it at a fixed grasp frame of the load. Hence
//   x_i(s) = [ p_L(s) + Rz(yaw(s)) p_LGi ;  o_Gi + (yaw(s), 0, 0) ]
// (a pure yaw of the load adds to the ZYX yaw of every grasp frame), and
// sigma_d(s) = J_sigma x(s), all derivatives analytic.

#include <vector>

#include "control/reference_path.h"
#include "control/task_function.h"

namespace safecell::control {

struct LoadWaypoint {
  Vector3 p_WL = Vector3::Zero();  // load frame origin, world
  double yaw = 0.0;                // rad, load yaw about world z
  double move_duration = 0.0;      // s, from the previous waypoint (ignored for the first)
  double dwell = 0.0;              // s, at rest here after arriving
};

struct GraspFrame {
  Vector3 p_LG = Vector3::Zero();  // grasp point in the load frame
  Vector3 o_G = Vector3::Zero();   // ZYX Euler of the tool frame when load yaw = 0
};

class LoadTransportPath final : public ReferencePath {
 public:
  // Throws std::invalid_argument for fewer than 2 waypoints, a non-positive
  // move duration, a negative dwell, or grasp count != task.num_workers().
  LoadTransportPath(const TaskFunction& task, std::vector<LoadWaypoint> waypoints, std::vector<GraspFrame> grasps);

  int dim() const override { return task_.dim(); }
  double final_s() const override { return final_s_; }
  void SampleAt(double s, PathSample* out) const override;

  // The load's own pose and its derivatives at s.
  struct LoadSample {
    Vector3 p, dp, ddp;
    double yaw = 0.0, dyaw = 0.0, ddyaw = 0.0;
  };
  LoadSample LoadAt(double s) const;
  // Stacked end-effector poses x(s) and derivatives, (Np) each.
  void PosesAt(double s, Vector* x, Vector* dx, Vector* ddx) const;

  const std::vector<LoadWaypoint>& waypoints() const { return waypoints_; }
  // Path parameter at which the load arrives at waypoint k.
  double ArrivalS(int k) const { return arrival_s_[static_cast<size_t>(k)]; }
  // The end of the dwell that s lies in (the load at rest at a waypoint,
  // [arrival, arrival + dwell)), or s itself between dwells: over [s,
  // DwellEnd(s)] the reference, and so every robot, does not move.
  double DwellEnd(double s) const;

 private:
  const TaskFunction& task_;
  std::vector<LoadWaypoint> waypoints_;
  std::vector<GraspFrame> grasps_;
  std::vector<double> arrival_s_;
  double final_s_ = 0.0;
  mutable Vector x_, dx_, ddx_;  // scratch for SampleAt
};

}  // namespace safecell::control
