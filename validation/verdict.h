#pragma once
// The run's verdict: each criterion with its threshold, its measured value and
// PASS / FAIL / not measured. The verdict is PASS only when every criterion
// passed: a criterion that could not be measured is never a pass.

#include <optional>
#include <string>
#include <vector>

namespace safecell::validation {

struct Criterion {
  std::string name, threshold, value;
  std::optional<bool> pass;  // empty: not measured
};

struct Verdict {
  bool pass = false;
  std::vector<Criterion> criteria;
};

// What the verdict reads, measured over the whole run. Empty optionals are
// figures that were not measured (no world, validation off, no estimate).
struct VerdictInputs {
  std::optional<long> human_contacts;           // robot-human + load-human contact onsets (Bullet world)
  std::optional<double> min_human_clearance;    // m, FCL, over every checked tick
  double min_human_clearance_threshold = 0.1;   // m
  std::optional<long> ssm_violations;           // onsets
  double ssm_violation_time = 0.0;              // s
  std::optional<long> belief_events;            // onsets
  std::optional<long> unknown_clearance_ticks;
  long checked_ticks = 0;
  // The method's own invariant: the paper's f >= f_min on scaling ticks, or
  // the protective layer's rule D >= S_p while the formation moves on its path.
  bool protective = false;
  bool had_scaling = false;                     // any scaling tick
  double worst_scaling_undershoot = 0.0;        // max(f_min - f) over scaling ticks
  double rule_short_moving_s = 0.0;             // s with D - S_p < -(kRuleTolerance + Z_d), moving on the path
  double rule_min_margin = 0.0;                 // m, the least D - S_p over the run
  bool task_completed = false;
  std::optional<long> perception_over_z_d;      // ticks whose position error exceeded the Z_d assumed
  double perception_max_error = 0.0;            // m
  long perception_ticks = 0;                    // ticks with an estimate
};

// 1e-6: the scaling's own feasibility tolerance (control/trajectory_scaling.cc).
inline constexpr double kScalingUndershootTolerance = 1e-6;
// 1 mm: the rule's cap is computed one tick ahead from first-order motion.
inline constexpr double kRuleTolerance = 1e-3;

Verdict Judge(const VerdictInputs& in);

}  // namespace safecell::validation
