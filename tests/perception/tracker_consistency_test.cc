// The chest tracker's covariance where the leader reads it: extrapolated
// over the estimate's age (the latency and up to a frame). The position
// block's own prediction (PredictPositionCovariance, evaluated every tick)
// against the whole filter's, and the extrapolated estimate's NEES on the
// avatar's gait against its chi-square band.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>
#include <random>

#include "perception/chest_tracker.h"
#include "tests/perception/gait_walks.h"
#include "twin/human_avatar.h"

namespace safecell::perception {
namespace {

// A tracker fed a walk with a set-off and a stop (both models' probabilities away from 1/2).
ChestTracker WalkedTracker(TrackerParams::Motion motion, double until) {
  TrackerParams params;
  params.motion = motion;
  ChestTracker tracker(params);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.01);
  for (long k = 0;; ++k) {
    const double t = k / 30.0;
    if (t > until) break;
    const double s = t < 1.0 ? 0.0 : t < 3.0 ? 0.7 * (t - 1.0) * (t - 1.0) : 2.8 + 1.4 * (t - 3.0);
    tracker.Update(t, Eigen::Vector3d(s + n(rng), 0.3 * s + n(rng), 1.3 + n(rng)), 1e-4 * Eigen::Matrix3d::Identity());
  }
  return tracker;
}

TEST(ChestTracker, ThePositionBlocksPredictionIsTheWholeFiltersBlock) {
  for (const auto motion : {TrackerParams::Motion::kInteracting, TrackerParams::Motion::kConstantAcceleration}) {
    for (double until : {0.5, 2.0, 5.0}) {
      const ChestTracker tracker = WalkedTracker(motion, until);
      for (double dt : {0.0, 0.001, 0.033, 0.066, 0.2, 1.0}) {
        ChestTracker::Vector9 x;
        ChestTracker::Matrix9 P;
        tracker.PredictTo(tracker.time() + dt, &x, &P);
        const Eigen::Matrix3d block = P.topLeftCorner<3, 3>();
        // The same sums in another order: equal to rounding.
        EXPECT_LT((tracker.PredictPositionCovariance(tracker.time() + dt) - block).norm(), 1e-12 * block.norm())
            << "until " << until << " s, dt " << dt;
      }
    }
  }
}

TEST(ChestTracker, TheExtrapolationRowsAreTheFiltersPredictionUpToTheChanceOfLeavingAManoeuvre) {
  // The constant-acceleration filter alone predicts with exactly those rows.
  const ChestTracker ca = WalkedTracker(TrackerParams::Motion::kConstantAcceleration, 2.0);
  ChestTracker::Vector9 x;
  ChestTracker::Matrix9 P;
  ca.PredictTo(ca.time() + 0.066, &x, &P);
  EXPECT_LT((ChestTracker::ExtrapolationRows(0.066) * ca.x() - x.head<3>()).norm(), 1e-12);
  // The IMM weighs the acceleration by the chance of staying in the
  // constant-acceleration model over dt (the constant-velocity model holds
  // none): p + dt v + exp(-dt / sojourn) dt^2/2 a.
  const ChestTracker imm = WalkedTracker(TrackerParams::Motion::kInteracting, 2.0);
  const ChestTracker::Vector9& s = imm.x();
  ASSERT_GT(s.tail<3>().norm(), 0.01) << "an acceleration to weigh";
  for (double dt : {0.033, 0.066, 0.5}) {
    imm.PredictTo(imm.time() + dt, &x, &P);
    const Eigen::Vector3d expected = s.head<3>() + dt * s.segment<3>(3) + std::exp(-dt / 1.0) * 0.5 * dt * dt * s.tail<3>();
    EXPECT_LT((x.head<3>() - expected).norm(), 1e-12) << dt;
    EXPECT_LT((ChestTracker::ExtrapolationRows(dt) * s - expected - (1.0 - std::exp(-dt)) * 0.5 * dt * dt * s.tail<3>()).norm(), 1e-12) << dt;
  }
}

struct Nees {
  double carried = 0.0, at_capture = 0.0;
  long n = 0;
};

// The estimate the leader holds at each tick of a 1 kHz loop: the newest
// capture that has arrived (latency 50 ms), extrapolated to the tick as
// WatcherObserver::Deliver does (p + v dt + a dt^2 / 2 from the capture's state). Its
// error's NEES (3 dof) over the ticks she walks at, with the covariance
// carried over the age and with the capture's.
Nees DeliveredNees(const twin::HumanAvatar& avatar, std::uint64_t seed, double noise_m) {
  ChestTracker tracker;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise_m);
  const Eigen::Matrix3d R = noise_m * noise_m * Eigen::Matrix3d::Identity();
  const double latency = 0.05, frame = 1.0 / 30.0;
  std::vector<ChestTracker> captures;  // one per frame
  Nees out;
  const double t_end = avatar.script().end_time() + 1.0;
  long next_frame = 0;
  for (long tick = 0;; ++tick) {
    const double t = tick * 1e-3;
    if (t > t_end) break;
    if (t + 1e-9 >= next_frame * frame) {
      const double tc = next_frame * frame;
      tracker.Update(tc, avatar.Chest(tc).p_WC + Eigen::Vector3d(n(rng), n(rng), n(rng)), R);
      captures.push_back(tracker);
      ++next_frame;
    }
    // The newest capture older than the latency.
    const long k = static_cast<long>(std::floor((t - latency) / frame + 1e-9));
    if (k < 30 || k >= static_cast<long>(captures.size())) continue;  // the first second: the filter's start-up
    const twin::OperatorState truth = avatar.Chest(t);
    if (truth.v_WC.head<2>().norm() < 0.1) continue;  // moving ticks
    const ChestTracker& c = captures[static_cast<size_t>(k)];
    const Eigen::Vector3d e = ChestTracker::ExtrapolationRows(t - c.time()) * c.x() - truth.p_WC;
    out.carried += e.dot(c.PredictPositionCovariance(t).ldlt().solve(e));
    out.at_capture += e.dot(c.PredictPositionCovariance(c.time()).ldlt().solve(e));
    ++out.n;
  }
  return out;
}

// The paper scenario's walk and a brisk one (1.6 m/s, 0.6 s ramps), 2 cm
// white noise per axis (the two-view fusion's): the extrapolated estimate
// is consistent with the covariance carried over its age, and
// over-confident with its capture's.
TEST(ChestTracker, TheEstimateExtrapolatedOverItsAgeIsConsistentWithTheCovarianceCarriedWithIt) {
  for (const auto& [name, script, stature] : testing::PaperAndBriskWalks()) {
    const twin::HumanAvatar avatar(script, stature);
    Nees sum;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const Nees r = DeliveredNees(avatar, seed, 0.02);
      sum.carried += r.carried;
      sum.at_capture += r.at_capture;
      sum.n += r.n;
    }
    std::printf("%s, 5 seeds, %ld moving ticks: NEES (3 dof) delivered %.2f with the covariance carried over the "
                "estimate's age, %.2f with its capture's\n",
                name, sum.n, sum.carried / sum.n, sum.at_capture / sum.n);
    // Consistent is 3. The ticks are correlated over about a second: some
    // 400 independent draws in 5 walks, whose mean's 95 % band is 3 +- 0.24.
    // Not over-confident: at most the band's top. Not so wide that Z_d
    // grows by more than sqrt 2 for nothing: at least 1.5 (the IMM's mixture
    // spreads the covariance over both models' predictions: 2.1-2.6 measured).
    EXPECT_LE(sum.carried / sum.n, 3.24) << name;
    EXPECT_GE(sum.carried / sum.n, 1.5) << name;
    // What carrying mends: the capture's covariance is over-confident (5.3-7.2 measured).
    EXPECT_GT(sum.at_capture / sum.n, 4.0) << name;
  }
}

}  // namespace
}  // namespace safecell::perception
