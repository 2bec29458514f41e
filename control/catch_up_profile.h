#pragma once
// How fast the shield may catch up a delay (after a stop, or after it slowed
// the path): the highest path rate at each s of the path, as a table built
// once.
//
//   cap(s) = min(top_rate, joint_fraction / u(s))   between dwells,
//   cap(s) = 1                                      in a dwell (the load at
//                                                   rest at a waypoint: a
//                                                   grasp or a release takes
//                                                   its declared time),
// where u(s) is the largest share of a joint's velocity limit that one unit
// of path rate takes there (JointRateUse, from the robots' kinematics traced
// along the path: sim/catch_up_limits.h). So catching up never asks a joint
// of the traced plan for more than joint_fraction of its limit (the run's
// controller adds its corrections: about 3 % measured). Only velocities
// are bounded: the URDF gives no acceleration limits, and the reference's
// accelerations grow with the rate squared. Where the nominal program
// already runs the bases near theirs (the middle of a carry) the cap is near
// 1; where the joints move slowly (a move's start and end, a lift) it may
// run the path up to top_rate. The cap is then braked in advance (cap(s)^2
// <= cap(s')^2 + 2 accel (s' - s) for every s' > s), so that a formation at
// the cap can follow it down at `accel` (1/s).
//
// The cap is >= 1 everywhere: the nominal timing is always within it (where
// u(s) > joint_fraction, the nominal program itself uses more of a joint's
// limit; the cap is then 1, no catch-up there).

#include <vector>

#include "control/load_transport_path.h"

namespace safecell::control {

// At s = k * step, the largest share of a joint's velocity limit one unit of
// path rate takes: max over robots and joints of |dq_j/ds| / v_max_j; +inf
// where it is not known (the nominal rate there). Empty: the joints are not
// known, so no catch-up faster than nominal anywhere.
struct JointRateUse {
  double step = 0.02;
  std::vector<double> use;
};

struct CatchUpParams {
  double top_rate = 3.0;        // the highest path rate, >= 1
  double joint_fraction = 0.9;  // share of each joint's velocity limit the catch-up may use, in (0, 1]
  double accel = 1.0;           // 1/s: the catch-up's path acceleration, and its braking ahead of a lower cap
};

class CatchUpProfile {
 public:
  // Throws std::invalid_argument for top_rate < 1 (or not finite),
  // joint_fraction outside (0, 1], accel <= 0 or a table step <= 0.
  CatchUpProfile(const LoadTransportPath& path, const CatchUpParams& params, const JointRateUse& joints = {},
                 double table_step = 0.02);

  // The highest path rate at s: cap^2 interpolated linearly between the
  // table's samples (each the least over its neighbourhood of samples).
  double RateCap(double s) const;
  const CatchUpParams& params() const { return params_; }

 private:
  CatchUpParams params_;
  std::vector<double> cap_;  // at s = k * step_
  double step_ = 0.02;
};

}  // namespace safecell::control
