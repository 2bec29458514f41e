#pragma once
// The shield's parameters (scenario: safety.shield). Every default is a
// stated design decision; docs/SHIELD.md gives the reasons. The human
// model's figures are at least the verdict's (validation.ssm), so that
// what the shield verifies is never weaker than what the run is judged by.

#include "control/catch_up_profile.h"
#include "control/human_reach.h"

namespace safecell::control {

struct ShieldParams {
  HumanReachParams reach;          // her approach: ISO 13855 (1.6 m/s; 2.0 m/s within 0.5 m), limbs 1.6 m/s
  // m: how far her body reaches from her chest point in plan, limbs
  // included (SaRA's arm reach, 0.825 m; it also covers a foot stepping out,
  // which the verdict's leg reach allows): the watchers see her vest, not
  // where her hands and feet are.
  double reach_radius = 0.825;
  // Her disc grows by Z_d = max(z_d_min, sigma_k sqrt(trace of the estimate's
  // position covariance)), the verdict's Z_d; unwritten in a scenario, both
  // follow validation.ssm (a calibration's k), and may not be written lower.
  double sigma_k = 3.0;
  double z_d_min = 0.1;            // m (the verdict's Z_d with ideal perception)
  double t_reaction = 0.1;         // s: from her estimate to the robots acting on it, besides its age (T_r)
  double intrusion = 0.1;          // m: C, kept between her reachable set and the formation's swept envelope
  double stop_decel = 2.0;         // 1/s^2: the failsafe's path-rate deceleration (the robots' velocities ramp with it)
  double stop_time_min = 0.1;      // s: the shortest failsafe ramp (what a creeping robot gets to stop in)
  double brake_accel = 1.0;        // 1/s^2: the hardest path braking the shield asks for before the failsafe
  double crawl_rate = 0.05;        // braking below this path rate, the shield stops (the failsafe) rather than creep on
  double reserve_margin = 0.05;    // m: the gentle braking kept in reserve verifies with this much to spare (estimate noise)
  double interval = 0.05;          // s: the failsafe's horizon is verified in time intervals this long (at most)
  double resume_margin = 0.1;      // m: a stop ends once the resume step verifies with this much to spare ...
  double resume_hold = 0.5;        // s: ... for this long (hysteresis: no stop-and-go under noisy estimates)
  // The catch-up after a stop or a slow-down (control/catch_up_profile.h):
  // up to catch_up.top_rate where every joint then stays within
  // catch_up.joint_fraction of its URDF velocity limit, at catch_up.accel (1/s).
  CatchUpParams catch_up;
};

}  // namespace safecell::control
