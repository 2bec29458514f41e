#pragma once
// A person's reachable occupancy over a horizon T, as the SSM criterion
// (validation/) and the safety shield assume it: her body approaches at the
// ISO 13855 speeds, or at her measured body speed when that is larger, and
// each limb reaches no farther from its root joint (shoulder, hip) than its
// length. Sources and the derivation: docs/HUMAN_REACH.md.
//
// For a robot point r and a body part whose nearest point is d from r:
//   torso parts (pelvis, abdomen, chest, head): she closes by v_body T;
//   a limb part with root joint at distance d_root from r and reach R: its
//   point q(T) lies within R of the root's point root(T), and the root moves
//   with her body, so  |r - q(T)| >= d_root - v_body T - R;  it also moves
//   at most v_limb T relative to her body, so  |r - q(T)| >= d - v_body T -
//   v_limb T. She closes by at most
//     v_body T + min(v_limb T, max(0, d - d_root + R)).
// A foot in mid-swing (5 m/s) is held to its leg's reach from the hip,
// while her whole body still approaches at walking speed or faster.
// Std only.

#include <algorithm>

namespace safecell::control {

struct HumanReachParams {
  double body_speed = 1.6;       // m/s, ISO 13855 K = 1600 mm/s: the walking approach, beyond near_distance
  double body_speed_near = 2.0;  // m/s, ISO 13855 K = 2000 mm/s, within near_distance
  double near_distance = 0.5;    // m, where ISO 13855 switches K (S <= 500 mm)
  double limb_speed = 2.0;       // m/s, a limb relative to her body (SaRA's 2 m/s per joint)
};

// The approach speed of her body at separation d (m) from a robot point:
// the ISO 13855 figure for d, or the measured speed toward it when larger.
inline double BodyApproachSpeed(const HumanReachParams& p, double separation, double measured_toward) {
  const double iso = separation <= p.near_distance ? p.body_speed_near : p.body_speed;
  return std::max(iso, measured_toward);
}

// The person's side of one robot point's separation (what S_h needs).
struct HumanApproach {
  double v_body = 1.6;     // m/s, her body toward the point (BodyApproachSpeed)
  double v_limb = 0.0;     // m/s, the part relative to her body toward the point (0: a torso part)
  double limb_room = 0.0;  // m, max(0, d - d_root + R): how much closer the limb can get than her body (0: torso)
};

// How far she can close on the point over T seconds.
inline double Closing(const HumanApproach& h, double T) {
  return h.v_body * T + std::min(h.v_limb * T, h.limb_room);
}

}  // namespace safecell::control
