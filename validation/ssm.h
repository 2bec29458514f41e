#pragma once
// ISO/TS 15066 speed and separation monitoring: the protective separation
// distance S_p = S_h + S_r + S_s + C + Z_d + Z_r (ISO/TS 15066:2016 5.5.4;
// ISO 13855 for the approach speed), constant-speed form:
//   v_r  the robot's speed toward the person at the closest point (>= 0)
//   S_h  how far she closes over T_r + T_s: her reachable occupancy
//        (control/human_reach.h): her body at the ISO 13855 speed (or her
//        measured body speed when larger), v_h, plus what a limb can add
//        within its reach; for a torso part S_h = v_h (T_r + T_s)
//   S_r = v_r T_r   S_s = v_r^2 / (2 a),  T_s = v_r / a
// The SSM margin is clearance - S_p; a violation is a tick where the robot is
// not at standstill and the margin is negative. Eigen-free, std only.

#include <string>

#include "control/human_reach.h"

namespace safecell::validation {

struct SsmParams {
  double human_speed = 1.6;         // m/s, ISO 13855 walking approach speed, the floor of v_h
  double reaction_time = 0.1;       // s, T_r: the watchers' latency (50 ms) + one frame (33 ms) + one control tick, rounded up
  double robot_deceleration = 1.0;  // m/s^2, a: the formation's braking (bases at 1 m/s stop in 1 s)
  double intrusion = 0.1;           // m, C: ISW's value for a vision pipeline with a human model [shared/ssm-reference.md S2]
  double position_uncertainty = 0.1;  // m, Z_d with ideal perception (a stated constant, [S2])
  double uncertainty_sigmas = 3.0;  // watchers: Z_d = this x the tracker's position std (SaRA's 3 sigma)
  // Where uncertainty_sigmas came from: empty when declared (this default or
  // validation.ssm.uncertainty_sigmas), else the calibration file and its
  // figures (perception.z_d.calibration; `safecell calibrate`).
  std::string z_d_source;
  double robot_uncertainty = 0.001; // m, Z_r [S2]
  double standstill_speed = 1e-3;   // m/s: a robot point slower than this is at standstill
  // Her reachable occupancy (docs/HUMAN_REACH.md); reach.body_speed is human_speed.
  double human_speed_near = 2.0;    // m/s, ISO 13855 within 0.5 m
  double limb_speed = 1.6;          // m/s, a limb's least speed toward the robot (SaRA's model: 2.0)
};

using control::HumanApproach;

struct SsmTerms {
  double v_h = 0, v_r = 0, T_s = 0;                          // m/s, m/s, s
  double S_h = 0, S_r = 0, S_s = 0, C = 0, Z_d = 0, Z_r = 0;  // m
  double S_p = 0;                                             // m, their sum
};

// S_p for a pair whose person approaches as `h` says (h.v_body is v_h) and
// whose robot point approaches at `v_r_toward` (m/s, signed, > 0 closing; a
// robot moving away counts as 0), with sensing uncertainty z_d (m).
SsmTerms ProtectiveSeparation(const SsmParams& p, const HumanApproach& h, double v_r_toward, double z_d);
// The same for a torso part at the ISO 13855 walking speed: v_h =
// max(human_speed, v_h_measured), no limb term.
SsmTerms ProtectiveSeparation(const SsmParams& p, double v_h_measured, double v_r_toward, double z_d);

}  // namespace safecell::validation
