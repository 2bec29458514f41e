#pragma once
// The failsafe's stop, as each robot executes it: the leader broadcasts a
// stop on the cell's safety channel (like a safety fieldbus's stop line: not
// the consensus bus, no loss, no delay), and every worker ramps each of its
// joint velocities linearly from what it was at the stop to zero over the
// same duration T, then holds it at zero. One duration for every robot
// scales the whole formation's motion by one factor (1 - tau / T), so the
// robots brake together along the motion they had, and at tau = T every
// joint velocity is exactly zero: no observer or posture correction moves a
// robot while the stop lasts.

#include <algorithm>

#include "control/types.h"

namespace safecell::control {

struct StopCommand {
  bool active = false;    // the robots ramp to, or hold, a standstill
  long id = 0;            // each new stop has a new id (the robots take their velocities then)
  double t0 = 0.0;        // s, the tick the ramp began
  double duration = 0.0;  // s, T
};

// One robot's side of the stop.
class SafeStopRamp {
 public:
  // The joint accelerations y that make q_dot, integrated as the plant does
  // (q_dot += dt y), follow q_dot0 max(0, 1 - (t + dt - t0) / T) exactly;
  // q_dot0 is q_dot at the stop's first tick.
  void Command(const StopCommand& cmd, double t, double dt, const Vector& q_dot, Vector* y) {
    if (cmd.id != id_) {
      id_ = cmd.id;
      q_dot0_ = q_dot;
    }
    const double scale = cmd.duration > 0.0 ? std::max(0.0, 1.0 - (t + dt - cmd.t0) / cmd.duration) : 0.0;
    *y = (scale * q_dot0_ - q_dot) / dt;
  }

 private:
  long id_ = -1;
  Vector q_dot0_;
};

}  // namespace safecell::control
