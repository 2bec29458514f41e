// The chest tracker on the avatar's own gait (the paper scenario's walk:
// set-offs, stops, the stride's bob and sway), measured at 30 Hz with 2 cm
// noise per axis, as the two-view fusion delivers it. The acceleration at
// every onset (each walk's start and stop, the 0.5 s after) is what the
// paper's safety function reads (d_ddot); the constant-acceleration filter
// overshoots there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "perception/chest_tracker.h"
#include "tests/perception/gait_walks.h"
#include "twin/human_avatar.h"

namespace safecell::perception {
namespace {

struct TrackFigures {
  double position_rmse = 0, velocity_rmse = 0, acceleration_rmse = 0;
  double onset_worst = 0;  // the largest |a - a_true| within 0.5 s after any onset
  double onset_rmse = 0;
  double onset_peak = 0, true_peak = 0;  // the largest |a| estimated, and true, within those windows
};

TrackFigures Track(const twin::HumanAvatar& avatar, const TrackerParams& params, std::uint64_t seed) {
  ChestTracker tracker(params);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.02);
  const Eigen::Matrix3d R = 0.02 * 0.02 * Eigen::Matrix3d::Identity();
  std::vector<double> onsets;
  for (const auto& leg : avatar.script().legs()) {
    if (leg.length > 0.0) {
      onsets.push_back(leg.t0);
      onsets.push_back(leg.t1);
    }
  }
  TrackFigures f;
  double sp = 0, sv = 0, sa = 0, so = 0;
  long count = 0, count_onset = 0;
  const double t_end = avatar.script().end_time() + 2.0;
  for (long k = 0;; ++k) {
    const double t = k / 30.0;
    if (t > t_end) break;
    const twin::OperatorState truth = avatar.Chest(t);
    tracker.Update(t, truth.p_WC + Eigen::Vector3d(n(rng), n(rng), n(rng)), R);
    if (t < 1.0) continue;  // the filter's start-up
    const auto& x = tracker.x();
    sp += (x.head<3>() - truth.p_WC).squaredNorm();
    sv += (x.segment<3>(3) - truth.v_WC).squaredNorm();
    const double ea = (x.tail<3>() - truth.a_WC).norm();
    sa += ea * ea;
    ++count;
    for (double t0 : onsets) {
      if (t >= t0 && t <= t0 + 0.5) {
        f.onset_worst = std::max(f.onset_worst, ea);
        f.onset_peak = std::max(f.onset_peak, x.tail<3>().norm());
        f.true_peak = std::max(f.true_peak, truth.a_WC.norm());
        so += ea * ea;
        ++count_onset;
        break;
      }
    }
  }
  f.position_rmse = std::sqrt(sp / count);
  f.velocity_rmse = std::sqrt(sv / count);
  f.acceleration_rmse = std::sqrt(sa / count);
  f.onset_rmse = std::sqrt(so / std::max(count_onset, 1L));
  return f;
}

// Before (constant acceleration) and after (IMM), over 10 noise seeds, on
// the paper scenario's walk and on a brisk one (1.6 m/s, 0.6 s ramps: a true peak of 4 m/s^2).
TEST(ChestTracker, FollowsTheWalkBetterThanTheConstantAccelerationFilterAndItsOnsetsNoWorse) {
  for (const auto& cs : testing::PaperAndBriskWalks()) {
    const twin::HumanAvatar avatar(cs.script, cs.stature);
    TrackerParams ca, imm;
    ca.motion = TrackerParams::Motion::kConstantAcceleration;
    imm.motion = TrackerParams::Motion::kInteracting;
    TrackFigures worst_ca, worst_imm, mean_ca, mean_imm;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const TrackFigures a = Track(avatar, ca, seed), b = Track(avatar, imm, seed);
      worst_ca.onset_worst = std::max(worst_ca.onset_worst, a.onset_worst);
      worst_imm.onset_worst = std::max(worst_imm.onset_worst, b.onset_worst);
      worst_ca.onset_peak = std::max(worst_ca.onset_peak, a.onset_peak);
      worst_imm.onset_peak = std::max(worst_imm.onset_peak, b.onset_peak);
      worst_imm.true_peak = std::max(worst_imm.true_peak, b.true_peak);
      mean_ca.acceleration_rmse += a.acceleration_rmse / 10;
      mean_imm.acceleration_rmse += b.acceleration_rmse / 10;
      mean_ca.onset_rmse += a.onset_rmse / 10;
      mean_imm.onset_rmse += b.onset_rmse / 10;
      mean_ca.position_rmse += a.position_rmse / 10;
      mean_imm.position_rmse += b.position_rmse / 10;
      mean_ca.velocity_rmse += a.velocity_rmse / 10;
      mean_imm.velocity_rmse += b.velocity_rmse / 10;
    }
    std::printf("%s, 10 seeds: acceleration RMSE %.2f -> %.2f m/s^2, at onsets %.2f -> %.2f m/s^2, worst at an onset "
                "%.2f -> %.2f m/s^2, peak |a| estimated there %.2f -> %.2f m/s^2 (true peak %.2f); position RMSE %.4f -> %.4f m, velocity %.3f -> %.3f m/s (constant acceleration -> IMM)\n",
                cs.name, mean_ca.acceleration_rmse, mean_imm.acceleration_rmse, mean_ca.onset_rmse, mean_imm.onset_rmse,
                worst_ca.onset_worst, worst_imm.onset_worst, worst_ca.onset_peak, worst_imm.onset_peak,
                worst_imm.true_peak, mean_ca.position_rmse, mean_imm.position_rmse,
                mean_ca.velocity_rmse, mean_imm.velocity_rmse);
    // The IMM against the constant-acceleration filter alone. Its
    // constant-velocity model is quiet (accel_psd 0.02 m^2/s^3, so that it
    // wins a standstill and the velocity covariance is not held wide):
    // position and velocity errors fall to 0.7 and 0.4 of the filter's (they
    // were 0.96 and 0.86 at accel_psd 0.8). The price, at an onset the
    // constant-acceleration model takes over and its acceleration overshoots
    // as that filter's does (peak 3.95 for a true 2.26 m/s^2 on the paper
    // walk; 1.62 at accel_psd 0.8); the shield does not read it, the paper's
    // law does (d_ddot), and the estimate's 66 ms extrapolation moves 4 mm per
    // 2 m/s^2 of it. Held: no worse a spike than that filter's (within 5 %),
    // a smaller worst and mean error over the onsets' windows, and the
    // errors above over the walk.
    EXPECT_GT(worst_ca.onset_peak, worst_imm.true_peak + 1.5) << cs.name << ": the test no longer sees the overshoot";
    EXPECT_LE(worst_imm.onset_peak, 1.05 * worst_ca.onset_peak) << cs.name;
    EXPECT_LT(worst_imm.onset_worst, worst_ca.onset_worst) << cs.name;
    EXPECT_LT(mean_imm.onset_rmse, mean_ca.onset_rmse) << cs.name;
    EXPECT_LT(mean_imm.acceleration_rmse, 0.7 * mean_ca.acceleration_rmse) << cs.name;
    EXPECT_LT(mean_imm.position_rmse, 0.8 * mean_ca.position_rmse) << cs.name;
    EXPECT_LT(mean_imm.velocity_rmse, 0.5 * mean_ca.velocity_rmse) << cs.name;
  }
}

}  // namespace
}  // namespace safecell::perception
