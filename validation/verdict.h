#pragma once
// The run's verdict: each criterion with its threshold, its measured value and
// PASS / FAIL / not measured. The verdict is PASS only when every judged
// criterion passed: a criterion that could not be measured is never a pass.
// A reported row (judged = false) is shown with its value and never decides
// the verdict: contacts that are not about her safety (she walked into a
// robot at standstill), or a method invariant with the safety layer off.

#include <optional>
#include <string>
#include <vector>

namespace safecell::validation {

struct Criterion {
  std::string name, threshold, value;
  std::optional<bool> pass;  // empty: not measured (judged rows only)
  bool judged = true;        // false: a reported row, not a criterion
};

struct Verdict {
  bool pass = false;
  std::vector<Criterion> criteria;
};

// What the verdict reads, measured over the whole run. Empty optionals are
// figures that were not measured (no world, validation off, no estimate).
struct VerdictInputs {
  // The Bullet world's contact episodes (sim/world_stage.h, docs/CONTACTS.md).
  std::optional<long> critical_contacts;        // robot-human + load-human with the robot or carried load moving
  std::optional<long> standing_contacts;        // ... at standstill: she walked into it (reported)
  std::optional<long> furniture_contacts;       // robot-station, robot-load, carried load vs station/load: unplanned
  std::optional<double> min_human_clearance;    // m, FCL, over every checked tick, of movers that moved (+inf: none did)
  double min_human_clearance_threshold = 0.1;   // m
  std::optional<long> ssm_violations;           // onsets
  double ssm_violation_time = 0.0;              // s
  std::optional<long> belief_events;            // onsets
  std::optional<long> unknown_clearance_ticks;
  long checked_ticks = 0;
  // The method's own invariant: the paper's f >= f_min on scaling ticks, the
  // protective layer's rule D >= S_p while the formation moves on its path,
  // or the shield's standstill: every robot joint at rest while it holds.
  bool protective = false;
  bool shield = false;
  double standstill_s = 0.0;                    // s the shield held the robots at a standstill
  double standstill_moving_s = 0.0;             // ... with a joint faster than kStandstillJointSpeed
  double standstill_max_joint_speed = 0.0;      // rad/s or m/s, the fastest joint on a standstill tick
  bool safety_layer_on = true;                  // false (safety.enabled: false): the invariant is reported only
  bool had_scaling = false;                     // any scaling tick
  double worst_scaling_undershoot = 0.0;        // max(f_min - f) over scaling ticks
  double rule_short_moving_s = 0.0;             // s with D - S_p < -(kRuleTolerance + Z_d), moving on the path
  double rule_min_margin = 0.0;                 // m, the least D - S_p over the run
  bool task_completed = false;
  // The sensing error against the Z_d the SSM assumed (per person and tick):
  // over Z_d is reported (a calibrated Z_d leaves a budgeted share of ticks
  // over, kCalibratedExceedance); over Z_d with a true SSM margin smaller than
  // the error is judged: there the error could have hidden a violation.
  std::optional<long> perception_over_z_d;      // ticks whose position error exceeded the Z_d assumed
  long perception_over_z_d_uncovered = 0;       // ... of them with the true SSM margin below the error
  double perception_over_z_d_worst_excess = 0;  // m, the largest error - margin among those (inf: margin unknown)
  double perception_max_error = 0.0;            // m
  long perception_ticks = 0;                    // ticks with an estimate
  // The same within her script's time (a random walk's: until she reaches
  // its exit), what a calibration budgets; the share is given when these ticks are.
  long perception_over_z_d_on_script = 0, perception_ticks_on_script = 0;
};

// 1e-6: the scaling's own feasibility tolerance (control/trajectory_scaling.cc).
inline constexpr double kScalingUndershootTolerance = 1e-6;
// 1 mm: the rule's cap is computed one tick ahead from first-order motion.
inline constexpr double kRuleTolerance = 1e-3;

// 1e-6 rad/s (or m/s): a joint this slow moves no robot point (levers under
// 3 m, 8 joints) faster than 3e-5 m/s, well below the 1 mm/s standstill
// speed; the stop's ramp ends at exactly zero, up to rounding.
inline constexpr double kStandstillJointSpeed = 1e-6;

// The share of tracked ticks a calibrated Z_d may leave over it
// (`safecell calibrate`'s target; issue: at most 1e-4).
inline constexpr double kCalibratedExceedance = 1e-4;

Verdict Judge(const VerdictInputs& in);

}  // namespace safecell::validation
