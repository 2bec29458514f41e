#pragma once
// A person's reachable occupancy over a horizon T, as the SSM criterion
// (validation/) and the safety shield assume it: her body approaches at the
// ISO 13855 speeds, or at her measured body speed when that is larger, and
// each limb reaches no farther from its root joint (shoulder, hip) than its
// length. Sources and the derivation: docs/HUMAN_REACH.md.
//
// For a robot point r and a body part whose nearest point is d from r:
//   torso parts (pelvis, abdomen, chest, head): she closes by v_body T;
//   a limb part moves toward r at most at v_limb (limb_speed, or its
//   measured speed, or her body's, when larger), so
//   |r - q(T)| >= d - v_limb T;  and its point
//   q(T) lies within its reach R of its root joint (shoulder, hip), which
//   moves with her body, so  |r - q(T)| >= d_root - v_body T - R. She
//   closes by at most
//     min(v_limb T, v_body T + max(0, d - d_root + R)).
// A foot in mid-swing (5 m/s) is held to its leg's reach from the hip,
// while her whole body still approaches at walking speed or faster.
// Std only.

#include <algorithm>

namespace safecell::control {

struct HumanReachParams {
  double body_speed = 1.6;       // m/s, ISO 13855 K = 1600 mm/s: the walking approach, beyond near_distance
  double body_speed_near = 2.0;  // m/s, ISO 13855 K = 2000 mm/s, within near_distance
  double near_distance = 0.5;    // m, where ISO 13855 switches K (S <= 500 mm)
  // m/s, the least speed of a limb toward the robot (besides her body's and
  // its measured one). ISO/TS 15066's 1.6 m/s; SaRA's model takes 2 m/s for
  // every joint (and ISO 13855 2.0 m/s for upper limbs near a hazard, which
  // body_speed_near gives every part within 0.5 m).
  double limb_speed = 1.6;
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
  bool limb = false;       // the part is a limb's (else a torso part: v_limb and limb_room unused)
  double v_limb = 0.0;     // m/s, the limb toward the point: max(limb_speed, its measured speed)
  double limb_room = 0.0;  // m, max(0, d - d_root + R): how much closer the limb can get than her body
};

// How far her body can close over T seconds when the separation it starts
// from is not known in advance (the shield's case): ISO 13855's rule for
// the distance itself, S = 2000 mm/s T while that is at most 500 mm, else
// 1600 mm/s T but not less than 500 mm; or her measured speed, or a limb's
// least speed, over T when larger.
inline double ApproachDistance(const HumanReachParams& p, double T, double measured_speed) {
  const double near = p.body_speed_near * T;
  const double iso = near <= p.near_distance ? near : std::max(p.near_distance, p.body_speed * T);
  return std::max(iso, std::max(measured_speed, p.limb_speed) * T);
}

// How far she can close on the point over T seconds.
inline double Closing(const HumanApproach& h, double T) {
  if (!h.limb) return h.v_body * T;
  return std::min(std::max(h.v_limb, h.v_body) * T, h.v_body * T + h.limb_room);
}

}  // namespace safecell::control
