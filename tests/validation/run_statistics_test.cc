// validation/run_statistics.cc: the run's statistics from plain tick
// samples. Synthetic runs whose figures are known in closed form: the
// phases and the failsafes, the paper's scaling invariant (a non-finite f is
// an unbounded undershoot, ticks without an estimate do not count), the
// shield's standstill from the plant, the protective rule's shortfall, the
// perception errors summed against the truth (the calibration's histogram
// on her script's ticks), the task's completion.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "validation/run_statistics.h"

namespace safecell::validation {
namespace {

using control::SafetyMode;
constexpr double kDt = 0.001;

// A run of `modes.size()` ticks, one mode each; the rest nominal and still.
struct SyntheticRun {
  std::vector<control::SafetyStatus> status;
  std::vector<control::OperatorEstimate> estimates;  // one person
  std::vector<Eigen::Vector3d> truth, truth_v;
  std::vector<double> joint_speed;

  explicit SyntheticRun(const std::vector<SafetyMode>& modes) {
    for (const SafetyMode m : modes) {
      control::SafetyStatus st;
      st.mode = m;
      st.f = 1.0;
      st.d = 2.0;
      st.sep_margin = std::numeric_limits<double>::quiet_NaN();
      status.push_back(st);
      control::OperatorEstimate e;
      e.valid = true;
      e.p_WO = Eigen::Vector3d(1.0, 0.0, 1.3);
      estimates.push_back(e);
      truth.emplace_back(1.0, 0.0, 1.3);
      truth_v.emplace_back(0.0, 0.0, 0.0);
      joint_speed.push_back(0.0);
    }
  }
  RunStatistics Run(double f_min = 0.5, double path_end = 1e9) const {
    RunStatistics stats(f_min, kDt);
    TickSample tick;
    tick.path_end_s = path_end;
    tick.persons.resize(1);
    for (size_t k = 0; k < status.size(); ++k) {
      tick.t = static_cast<double>(k) * kDt;
      tick.status = &status[k];
      tick.task_error = 0.001;
      tick.observer_error = k == 0 ? 0.05 : 0.001;
      tick.fastest_joint_speed = joint_speed[k];
      tick.any_estimate = estimates[k].valid;
      tick.persons[0].estimate = &estimates[k];
      tick.persons[0].p_true = truth[k];
      tick.persons[0].v_true = truth_v[k];
      stats.Add(tick);
    }
    stats.Finish(static_cast<double>(status.size() - 1) * kDt, 0.001, 0.001);
    return stats;
  }
};

std::vector<SafetyMode> Modes(std::initializer_list<std::pair<SafetyMode, int>> runs) {
  std::vector<SafetyMode> out;
  for (const auto& [m, n] : runs) out.insert(out.end(), static_cast<size_t>(n), m);
  return out;
}

TEST(RunStatistics, EveryStretchOfAModeOtherThanNominalIsOnePhaseWithItsTimes) {
  using M = SafetyMode;
  const SyntheticRun run(Modes({{M::kNominal, 10}, {M::kScaling, 20}, {M::kFailsafe, 5}, {M::kStandstill, 30},
                                {M::kScaling, 10}, {M::kNominal, 25}, {M::kFailsafe, 4}, {M::kStandstill, 6}}));
  const RunStatistics s = run.Run();
  const auto& ph = s.figures().phases;
  // Each phase starts on the tick its mode does and ends on the tick the
  // next one starts; the last one at the run's end (tick 109).
  const std::vector<std::tuple<std::string, int, int>> want = {
      {"scaling", 10, 30}, {"failsafe", 30, 35}, {"standstill", 35, 65},
      {"scaling", 65, 75}, {"failsafe", 100, 104}, {"standstill", 104, 109}};
  ASSERT_EQ(ph.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(ph[i].state, std::get<0>(want[i])) << i;
    EXPECT_DOUBLE_EQ(ph[i].t_start, std::get<1>(want[i]) * kDt) << i;
    EXPECT_DOUBLE_EQ(ph[i].t_end, std::get<2>(want[i]) * kDt) << i;
  }
  const ShieldFigures& sh = s.figures().shield;
  EXPECT_EQ(sh.failsafes, 2);
  EXPECT_NEAR(sh.failsafe_s, 9 * kDt, 1e-12);
  EXPECT_NEAR(sh.standstill_s, 36 * kDt, 1e-12);
  EXPECT_EQ(sh.standstill_moving_s, 0.0);
}

TEST(RunStatistics, TheStandstillIsMeasuredFromThePlantOnStandstillTicksOnly) {
  using M = SafetyMode;
  SyntheticRun run(Modes({{M::kNominal, 5}, {M::kStandstill, 10}, {M::kScaling, 5}}));
  for (size_t k = 0; k < run.joint_speed.size(); ++k) run.joint_speed[k] = 0.3;  // moving while not held
  for (size_t k = 5; k < 15; ++k) run.joint_speed[k] = 0.0;
  run.joint_speed[7] = 2e-6;   // above kStandstillJointSpeed: one tick moving while held
  run.joint_speed[9] = 0.5e-6;  // below: at rest
  const ShieldFigures sh = run.Run().figures().shield;
  EXPECT_NEAR(sh.standstill_s, 10 * kDt, 1e-12);
  EXPECT_NEAR(sh.standstill_moving_s, 1 * kDt, 1e-12);
  EXPECT_DOUBLE_EQ(sh.standstill_max_joint_speed, 2e-6);  // the 0.3 rad/s of the moving ticks never counts
  VerdictInputs in;
  run.Run().FillVerdictInputs(&in);
  EXPECT_DOUBLE_EQ(in.standstill_max_joint_speed, 2e-6);
  EXPECT_NEAR(in.standstill_moving_s, kDt, 1e-12);
}

TEST(RunStatistics, TheScalingInvariantCountsScalingTicksWithAnEstimateAndANonFiniteFAsUnbounded) {
  using M = SafetyMode;
  SyntheticRun run(Modes({{M::kNominal, 3}, {M::kScaling, 6}, {M::kNominal, 3}}));
  run.status[4].f = 0.4;  // 0.1 below f_min = 0.5
  run.status[5].f = 0.45;
  run.status[1].f = 0.1;  // nominal: the run's least f, not the scaling one
  {
    const RunFigures f = run.Run(0.5).figures();
    EXPECT_TRUE(f.had_scaling);
    EXPECT_DOUBLE_EQ(f.f_min_observed, 0.1);
    EXPECT_DOUBLE_EQ(f.f_min_observed_scaling, 0.4);
    EXPECT_NEAR(f.worst_scaling_undershoot, 0.1, 1e-15);
  }
  // Without an estimate the leader brakes on the path: f says nothing there.
  run.estimates[4].valid = false;
  EXPECT_NEAR(run.Run(0.5).figures().worst_scaling_undershoot, 0.05, 1e-15);
  // A non-finite f on a scaling tick with an estimate is never a pass.
  run.status[6].f = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(run.Run(0.5).figures().worst_scaling_undershoot, std::numeric_limits<double>::infinity());
  // No scaling tick with an estimate: nothing to judge.
  SyntheticRun none(Modes({{M::kNominal, 5}, {M::kScaling, 2}}));
  for (auto& e : none.estimates) e.valid = false;
  const RunFigures f = none.Run().figures();
  EXPECT_FALSE(f.had_scaling);
  EXPECT_EQ(f.worst_scaling_undershoot, 0.0);
}

TEST(RunStatistics, TheRuleIsShortOnlyBeyondItsToleranceAndTheEstimatesUncertainty) {
  using M = SafetyMode;
  SyntheticRun run(Modes({{M::kScaling, 8}}));
  for (auto& st : run.status) {
    st.sep_margin = 0.2;
    st.sep_uncertainty = 0.05;
    st.s_r_dot = 0.5;
  }
  run.status[2].sep_margin = -0.04;  // within the uncertainty: not short
  run.status[3].sep_margin = -0.06;  // short, moving
  run.status[4].sep_margin = -0.07;  // short, at rest on the path
  run.status[4].s_r_dot = 0.0;
  const RunFigures f = run.Run().figures();
  EXPECT_DOUBLE_EQ(f.sep_margin_min, -0.07);
  EXPECT_NEAR(f.sep_short_s, 2 * kDt, 1e-12);
  EXPECT_NEAR(f.sep_short_moving_s, 1 * kDt, 1e-12);
  // Never known (another method): NaN, and the verdict's input is 0.
  SyntheticRun paper(Modes({{M::kScaling, 3}}));
  const RunStatistics p = paper.Run();
  EXPECT_TRUE(std::isnan(p.figures().sep_margin_min));
  VerdictInputs in;
  p.FillVerdictInputs(&in);
  EXPECT_EQ(in.rule_min_margin, 0.0);
}

TEST(RunStatistics, ThePerceptionErrorsAreSummedAgainstTheTruthOverValidTicks) {
  using M = SafetyMode;
  SyntheticRun run(Modes({{M::kNominal, 10}}));
  for (size_t k = 0; k < 10; ++k) {
    run.estimates[k].p_WO = run.truth[k] + Eigen::Vector3d(0.03, 0.04, 0.0);  // 5 cm off
    run.estimates[k].v_WO = Eigen::Vector3d(0.1, 0.0, 0.0);
    run.estimates[k].t_capture = static_cast<double>(k) * kDt - 0.02;  // 20 ms old
    run.estimates[k].position_cov = Eigen::Matrix3d::Identity() * 1e-4;
  }
  run.estimates[9].p_WO = run.truth[9] + Eigen::Vector3d(0.0, 0.0, 0.12);
  for (size_t k = 6; k < 8; ++k) run.estimates[k].valid = false;
  const RunStatistics s = run.Run();
  const EstimateErrors& e = s.errors();
  EXPECT_EQ(e.valid_ticks, 8);
  EXPECT_NEAR(e.lost_s, 2 * kDt, 1e-12);
  EXPECT_NEAR(e.position_sq, 7 * 0.0025 + 0.0144, 1e-12);
  EXPECT_NEAR(e.position_rmse(), std::sqrt((7 * 0.0025 + 0.0144) / 8), 1e-12);
  EXPECT_NEAR(e.velocity_rmse(), 0.1, 1e-12);
  EXPECT_NEAR(e.max_position_error, 0.12, 1e-12);
  EXPECT_NEAR(e.mean_latency(), 0.02, 1e-12);
  EXPECT_EQ(e.consistency.samples, 8);
  // She stands still at one spot on all of them: one draw.
  EXPECT_EQ(e.consistency.standing, 8);
  EXPECT_EQ(e.consistency.standing_spots, 1);
  EXPECT_NEAR(e.consistency.n_eff, 1.0, 1e-12);
  VerdictInputs in;
  s.FillVerdictInputs(&in);
  EXPECT_EQ(in.perception_ticks, 8);
  EXPECT_NEAR(in.perception_max_error, 0.12, 1e-12);
}

TEST(RunStatistics, AStandstillsTicksAreGroupedBySpotAndAWalksAreNot) {
  using M = SafetyMode;
  SyntheticRun run(Modes({{M::kNominal, 30}}));
  for (size_t k = 0; k < 30; ++k) {
    run.estimates[k].p_WO = run.truth[k] + Eigen::Vector3d(0.01, 0.0, 0.0);
    run.estimates[k].position_cov = Eigen::Matrix3d::Identity() * 1e-4;
  }
  // Ticks 10-19 she walks at 1.2 m/s (a tick's travel 1.2 mm); 20-29 she stands 2 m on.
  for (size_t k = 10; k < 20; ++k) {
    run.truth[k].x() += 0.0012 * static_cast<double>(k - 9);
    run.truth_v[k] = Eigen::Vector3d(1.2, 0.0, 0.0);
  }
  for (size_t k = 20; k < 30; ++k) run.truth[k].x() += 2.0;
  for (size_t k = 0; k < 30; ++k) run.estimates[k].p_WO = run.truth[k] + Eigen::Vector3d(0.01, 0.0, 0.0);
  const ConsistencyFigures f = run.Run().errors().consistency;
  EXPECT_EQ(f.samples, 30);
  EXPECT_EQ(f.standing, 20);
  EXPECT_EQ(f.standing_spots, 2);
  // 30^2 / (10^2 + 10^2 + 10 2 tau), tau = 1/2 for the walk's ten: 4.29.
  EXPECT_NEAR(f.n_eff, 900.0 / 210.0, 1e-9);
}

// The calibration's histogram counts her script's ticks only: a random
// walk's stand at its exit after the walk is left out (the other figures keep it).
TEST(RunStatistics, TheErrorOverSigmaHistogramCountsTheTicksOnHerScriptOnly) {
  RunStatistics stats(0.5, kDt, ErrorRatioHistogram(FloorGrid::Centred(Eigen::Vector2d(10.0, 10.0), 0.5), 0.1));
  control::SafetyStatus st;
  st.mode = SafetyMode::kNominal;
  st.sep_margin = std::numeric_limits<double>::quiet_NaN();
  control::OperatorEstimate e;
  e.valid = true;
  e.position_cov = Eigen::Matrix3d::Identity() * 1e-4;  // sigma = sqrt(3) cm
  TickSample tick;
  tick.status = &st;
  tick.persons.resize(1);
  tick.persons[0].estimate = &e;
  for (int k = 0; k < 20; ++k) {
    tick.t = k * kDt;
    tick.any_estimate = true;
    tick.persons[0].on_script = k < 12;
    // On her script 1 cm off (r = 0.58); after it 20 cm off (r = 11.5).
    e.p_WO = Eigen::Vector3d(1.0, 0.0, 1.3) + Eigen::Vector3d(k < 12 ? 0.01 : 0.2, 0.0, 0.0);
    tick.persons[0].p_true = Eigen::Vector3d(1.0, 0.0, 1.3);
    stats.Add(tick);
  }
  ASSERT_TRUE(stats.ratios().has_value());
  EXPECT_EQ(stats.ratios()->ticks(), 12);
  EXPECT_EQ(stats.ratios()->Above(1.0), 0);
  EXPECT_NEAR(stats.ratios()->max_ratio(), 0.01 / std::sqrt(3e-4), 1e-9);
  EXPECT_EQ(stats.errors().valid_ticks, 20);  // the run's errors count every tick
}

TEST(RunStatistics, TheTaskCompletesWhenOnThePathAtItsEndAndTheCellTracksIt) {
  using M = SafetyMode;
  SyntheticRun run(Modes({{M::kNominal, 4}, {M::kImpedance, 3}, {M::kNominal, 3}}));
  for (size_t k = 0; k < run.status.size(); ++k) run.status[k].s_r = static_cast<double>(k);
  // The path ends at s = 5: reached on tick 5, but off the path (impedance)
  // until tick 7, so it completes there.
  const RunStatistics s = run.Run(0.5, 5.0);
  EXPECT_DOUBLE_EQ(s.figures().completion_time_s, 7 * kDt);
  EXPECT_TRUE(s.figures().task_completed);
  EXPECT_DOUBLE_EQ(s.figures().observer_error_initial, 0.05);
  // Never reached: not completed, time -1.
  const RunStatistics never = run.Run(0.5, 50.0);
  EXPECT_EQ(never.figures().completion_time_s, -1.0);
  EXPECT_FALSE(never.figures().task_completed);
  // Reached, but the cell does not track the reference at the end (1 cm).
  RunStatistics late(0.5, kDt);
  TickSample tick;
  tick.status = &run.status.back();
  tick.path_end_s = 0.0;
  late.Add(tick);
  late.Finish(0.0, 0.02, 0.0);
  EXPECT_DOUBLE_EQ(late.figures().completion_time_s, 0.0);
  EXPECT_FALSE(late.figures().task_completed);
}

}  // namespace
}  // namespace safecell::validation
