#include "validation/run_statistics.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace safecell::validation {

RunStatistics::RunStatistics(double f_min, double dt, std::optional<ErrorRatioHistogram> ratios)
    : f_min_(f_min), dt_(dt), ratios_(std::move(ratios)) {}

void RunStatistics::Add(const TickSample& tick) {
  const control::SafetyStatus& st = *tick.status;
  const double t = tick.t;
  RunFigures& s = figures_;
  // Phases: every stretch of a mode other than nominal.
  if (st.mode != prev_mode_) {
    if (st.mode == control::SafetyMode::kFailsafe) ++s.shield.failsafes;
    if (prev_mode_ != control::SafetyMode::kNominal) s.phases.back().t_end = t;
    if (st.mode != control::SafetyMode::kNominal) s.phases.push_back({control::ToString(st.mode), t, t});
    prev_mode_ = st.mode;
  }
  s.f_min_observed = std::min(s.f_min_observed, st.f);
  // Scaling ticks with an estimate (without one the leader brakes to a stop
  // on the path and f says nothing). There, a non-finite f is an unbounded
  // undershoot, never a pass.
  if (st.mode == control::SafetyMode::kScaling && tick.any_estimate) {
    s.f_min_observed_scaling = std::min(s.f_min_observed_scaling, st.f);
    const double under = std::isfinite(st.f) ? f_min_ - st.f : std::numeric_limits<double>::infinity();
    s.worst_scaling_undershoot = std::max(s.worst_scaling_undershoot, under);
    s.had_scaling = true;
  }
  s.min_operator_distance = std::min(s.min_operator_distance, st.d);
  // The shield's standstill, measured from the plant: every joint of every robot at rest.
  if (st.mode == control::SafetyMode::kFailsafe) s.shield.failsafe_s += dt_;
  if (st.mode == control::SafetyMode::kStandstill) {
    s.shield.standstill_s += dt_;
    s.shield.standstill_max_joint_speed = std::max(s.shield.standstill_max_joint_speed, tick.fastest_joint_speed);
    if (tick.fastest_joint_speed > kStandstillJointSpeed) s.shield.standstill_moving_s += dt_;
  }
  if (!std::isnan(st.sep_margin)) {
    s.sep_margin_min = std::isnan(s.sep_margin_min) ? st.sep_margin : std::min(s.sep_margin_min, st.sep_margin);
    // Short beyond what the estimate's own uncertainty (Z_d, which her disc
    // is inflated by) and the one-tick-ahead cap (1 mm) can account for: an
    // estimate that jumps between camera frames moves D by a few sigma.
    if (st.sep_margin < -(kRuleTolerance + st.sep_uncertainty)) {
      s.sep_short_s += dt_;
      if (!control::IsOffPath(st.mode) && st.s_r_dot > 1e-9) s.sep_short_moving_s += dt_;
    }
  }
  // The estimates against the truth, over every person.
  for (const PersonSample& p : tick.persons) {
    const control::OperatorEstimate& est = *p.estimate;
    if (est.valid) {
      const double ep = (est.p_WO - p.p_true).squaredNorm();
      errors_.position_sq += ep;
      errors_.velocity_sq += (est.v_WO - p.v_true).squaredNorm();
      errors_.acceleration_sq += (est.a_WO - p.a_true).squaredNorm();
      errors_.max_position_error = std::max(errors_.max_position_error, std::sqrt(ep));
      errors_.age_sum += t - est.t_capture;
      ++errors_.valid_ticks;
      errors_.valid_ticks_on_script += p.on_script;
      if (ratios_ && p.on_script) ratios_->Add(std::sqrt(ep), std::sqrt(est.position_cov.trace()), p.p_true.head<2>());
      consistency_.Add((est.p_WO - p.p_true).head<2>(), est.position_cov.topLeftCorner<2, 2>(), p.p_true.head<2>(),
                       p.v_true.head<2>().norm());
    } else {
      errors_.lost_s += dt_;
    }
  }
  if (first_) s.observer_error_initial = tick.observer_error;
  first_ = false;
  s.task_error_max = std::max(s.task_error_max, tick.task_error);
  if (s.completion_time_s < 0.0 && !control::IsOffPath(st.mode) && st.s_r >= tick.path_end_s - 1e-9) {
    s.completion_time_s = t;
  }
}

void RunStatistics::Finish(double t_end, double task_error_final, double observer_error_final) {
  RunFigures& s = figures_;
  if (!s.phases.empty() && prev_mode_ != control::SafetyMode::kNominal) s.phases.back().t_end = t_end;
  s.task_error_final = task_error_final;
  s.observer_error_final = observer_error_final;
  // The task is done when the reference reached the end of the path and the
  // cell tracks it (task error under 1 cm / 0.01 rad, as a norm).
  s.task_completed = s.completion_time_s >= 0.0 && s.task_error_final < 1e-2;
  errors_.consistency = consistency_.Figures();
}

void RunStatistics::FillVerdictInputs(VerdictInputs* in) const {
  const RunFigures& s = figures_;
  in->standstill_s = s.shield.standstill_s;
  in->standstill_moving_s = s.shield.standstill_moving_s;
  in->standstill_max_joint_speed = s.shield.standstill_max_joint_speed;
  in->rule_short_moving_s = s.sep_short_moving_s;
  in->rule_min_margin = std::isnan(s.sep_margin_min) ? 0.0 : s.sep_margin_min;
  in->had_scaling = s.had_scaling;
  in->worst_scaling_undershoot = s.worst_scaling_undershoot;
  in->task_completed = s.task_completed;
  in->perception_max_error = errors_.max_position_error;
  in->perception_ticks = errors_.valid_ticks;
  in->perception_ticks_on_script = errors_.valid_ticks_on_script;
}

}  // namespace safecell::validation
