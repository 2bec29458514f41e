#pragma once
// The protective layer's parameters (scenario: safety.protective). Every
// default is a stated design decision; docs/PROTECTIVE.md gives the reasons.

#include "control/separation_rule.h"

namespace safecell::control {

struct ProtectiveParams {
  SeparationParams separation;     // v_h, T_r, a_b, C of the rule
  double body_radius = 0.35;       // m: her plan disc around the chest point (shoulders, swinging hands)
  double sigma_k = 3.0;            // the disc grows by sigma_k times the estimate's largest plan std
  double z_d_min = 0.05;           // m: ... and by at least this (Z_d)
  double switch_margin = 0.2;      // m: leave the path when the rule at the predicted standstill has less
  double release_margin = 0.3;     // m: return once the rule at the path point has this much ...
  double release_hold = 1.0;       // s: ... for this long, and the path ahead is clear ...
  double release_horizon = 3.0;    // s: ... over this much of the path (nominal seconds)
  double evade_speed = 0.5;        // m/s: the largest evasion speed
  double evade_accel = 1.0;        // m/s^2: the largest evasion acceleration
  double evade_gain = 2.0;         // 1/s: evasion speed per metre of shortfall
  double response_time = 0.25;     // s: how fast the offset's velocity follows its command
  double return_speed = 0.3;       // m/s: the largest speed back to the path
  double return_gain = 2.0;        // 1/s: return speed per metre of offset
  double return_tol = 2e-3;        // m, m/s: |Dp|, |Dp'| below which the offset snaps to zero
  double obstacle_clearance = 0.05;  // m: plan clearance kept from stations and the floor's edge
  double obstacle_rate = 2.0;      // 1/s: approach speed allowed per metre above that clearance
};

}  // namespace safecell::control
