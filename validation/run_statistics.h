#pragma once
// The run's statistics, fed by the tick: what the verdict and summary.json
// read besides the validation stage's clearances and the world's contacts.
// The runner hands each tick's plain sample (the leader's status, the
// estimates beside the truth, the plant's fastest joint, the task error) to
// Add, in order, then calls Finish once; this class alone turns them into
// figures (the safety phases, the method's invariant, the shield's
// standstill measured from the plant, the perception error against the
// truth, the task's completion) and its part of the verdict's inputs.
// Eigen and control's plain types only (below sim/).

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/operator_estimate.h"
#include "control/safety_status.h"
#include "validation/error_calibration.h"
#include "validation/estimate_consistency.h"
#include "validation/phase_record.h"
#include "validation/verdict.h"

namespace safecell::validation {

// The shield's interventions (safety.method: shield; zero otherwise).
struct ShieldFigures {
  long failsafes = 0;                       // failsafes committed (no step verified)
  double failsafe_s = 0.0;                  // s in FAILSAFE (the ramps)
  double standstill_s = 0.0;                // s in STANDSTILL (held)
  double standstill_max_joint_speed = 0.0;  // the largest |q_dot| of any robot joint on a standstill tick (rad/s, m/s)
  double standstill_moving_s = 0.0;         // s in STANDSTILL with a joint faster than kStandstillJointSpeed
};

// The estimates' error against the truth, over every person and tick.
struct EstimateErrors {
  double position_sq = 0, velocity_sq = 0, acceleration_sq = 0;  // sums of squared errors (m^2, ...)
  double max_position_error = 0;                                 // m
  double age_sum = 0;                                            // s, the estimates' ages summed
  double lost_s = 0;                                             // s x persons without a valid estimate
  long valid_ticks = 0;                                          // person-ticks with a valid estimate
  long valid_ticks_on_script = 0;                                // ... within her script's time (PersonSample::on_script)
  // The estimate's plan error in its own covariance (estimate_consistency.h).
  ConsistencyFigures consistency;
  // Over the ticks with a valid estimate.
  double Mean(double sum) const { return sum / static_cast<double>(std::max<long>(valid_ticks, 1)); }
  double position_rmse() const { return std::sqrt(Mean(position_sq)); }
  double velocity_rmse() const { return std::sqrt(Mean(velocity_sq)); }
  double acceleration_rmse() const { return std::sqrt(Mean(acceleration_sq)); }
  double mean_latency() const { return Mean(age_sum); }
};

// What Finish leaves; each figure over the whole run.
struct RunFigures {
  std::vector<PhaseRecord> phases;
  double f_min_observed = std::numeric_limits<double>::infinity();          // the least f
  double f_min_observed_scaling = std::numeric_limits<double>::infinity();  // ... over scaling ticks with an estimate
  double worst_scaling_undershoot = 0.0;  // max(f_min - f) over those ticks, >= 0 (+inf for a non-finite f)
  bool had_scaling = false;               // any such tick
  double min_operator_distance = std::numeric_limits<double>::infinity();  // min of the leader's d (not a clearance), m
  ShieldFigures shield;
  // The protective layer's own rule (NaN in the other modes / never known).
  double sep_margin_min = std::numeric_limits<double>::quiet_NaN();  // m, min of D - S_p
  double sep_short_s = 0.0;         // s with D - S_p short beyond the estimate's uncertainty and kRuleTolerance
  double sep_short_moving_s = 0.0;  // ... while moving on its path
  bool task_completed = false;      // the reference reached the path's end and the cell tracks it (< 1 cm)
  double completion_time_s = -1.0;  // first t with s_r at the path's end (on the path); -1 if never
  double task_error_final = 0.0, task_error_max = 0.0;
  double observer_error_initial = 0.0, observer_error_final = 0.0;
};

// One person on one tick: what the leader was told, and her truth (the chest).
struct PersonSample {
  const control::OperatorEstimate* estimate = nullptr;
  Eigen::Vector3d p_true = Eigen::Vector3d::Zero(), v_true = Eigen::Vector3d::Zero(),
                  a_true = Eigen::Vector3d::Zero();
  // Within her script's time (a random walk's ends when she reaches its
  // exit). The error-over-sigma histogram counts these ticks only: a walk's
  // stand at its exit for the rest of the run is one spot, not the cell's floor.
  bool on_script = true;
};

// One control tick, as the runner saw it after the tick's evaluation.
struct TickSample {
  double t = 0.0;                          // s
  const control::SafetyStatus* status = nullptr;  // the leader's
  double path_end_s = 0.0;                 // the path parameter at its end
  double task_error = 0.0;                 // the task's tracking error (norm of position m and angle rad)
  double observer_error = 0.0;             // the distributed observer's error
  double fastest_joint_speed = 0.0;        // the largest |q_dot| of any robot joint (the plant), rad/s or m/s
  bool any_estimate = false;               // any person's estimate valid to the leader
  std::vector<PersonSample> persons;       // every person (the scenario's order)
};

class RunStatistics {
 public:
  // `f_min`: the paper's threshold; `dt`: the control tick, s; `ratios`:
  // the error-over-sigma histogram to fill (watchers, `safecell calibrate`)
  // with the ticks each person is on her script (PersonSample::on_script).
  RunStatistics(double f_min, double dt, std::optional<ErrorRatioHistogram> ratios = std::nullopt);

  void Add(const TickSample& tick);  // every tick, in order
  // After the last tick (which Add has seen): closes the open phase, and
  // the task's completion from the final errors.
  void Finish(double t_end, double task_error_final, double observer_error_final);

  const RunFigures& figures() const { return figures_; }
  const EstimateErrors& errors() const { return errors_; }
  const std::optional<ErrorRatioHistogram>& ratios() const { return ratios_; }

  // The verdict's inputs this class measures: the method's invariant (the
  // paper's scaling, the protective rule, the shield's standstill), the
  // task's completion, the perception error.
  void FillVerdictInputs(VerdictInputs* in) const;

 private:
  double f_min_, dt_;
  RunFigures figures_;
  EstimateErrors errors_;
  EstimateConsistency consistency_;
  std::optional<ErrorRatioHistogram> ratios_;
  control::SafetyMode prev_mode_ = control::SafetyMode::kNominal;
  bool first_ = true;
};

}  // namespace safecell::validation
