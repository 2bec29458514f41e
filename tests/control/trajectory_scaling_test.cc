#include "control/trajectory_scaling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

namespace safecell::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

ScalingCoefficients Coeffs(double A1, double A2) {
  ScalingCoefficients c;
  c.A1 = A1;
  c.A2 = A2;
  return c;
}

TEST(TrajectoryScaling, BoundsAreEquations27And28) {
  // A1 > 0: moving along the path raises f: a lower bound.
  DsBounds b = CalcSafetyBounds(Coeffs(2.0, 3.0), 3.5);
  EXPECT_DOUBLE_EQ(b.lo, 0.25);
  EXPECT_EQ(b.hi, kInf);
  // A1 < 0: moving towards the operator: an upper bound (slow down).
  b = CalcSafetyBounds(Coeffs(-0.5, 3.0), 3.5);
  EXPECT_EQ(b.lo, -kInf);
  EXPECT_DOUBLE_EQ(b.hi, -1.0);
  // A1 = 0: no bound either way.
  b = CalcSafetyBounds(Coeffs(0.0, 1.0), 3.5);
  EXPECT_EQ(b.lo, -kInf);
  EXPECT_EQ(b.hi, kInf);
}

TEST(TrajectoryScaling, HardConstraintsAndCatchUp) {
  const PathConstraints pc{10.0, 1.25, 0.5, 4.0};
  const double dt = 1e-3;
  // Moving at s_r_dot = 0.002: (20) allows braking to a stop, -2, within max_path_accel.
  DsBounds h = CalcHardConstraintBounds(pc, 5.0, 0.002, dt);
  EXPECT_DOUBLE_EQ(h.lo, -2.0);
  EXPECT_DOUBLE_EQ(h.hi, 4.0);
  // Fast: braking limited by max_path_accel.
  h = CalcHardConstraintBounds(pc, 5.0, 1.0, dt);
  EXPECT_DOUBLE_EQ(h.lo, -4.0);
  // Near the end: (21) stops s_r at s_final.
  h = CalcHardConstraintBounds(pc, 10.0 - 5e-4, 1.0, dt);
  EXPECT_NEAR(h.hi, (0.5 - 1.0) / dt, 1e-6);
  // Catch-up: no faster than 1.25, no harder than 0.5.
  EXPECT_DOUBLE_EQ(CalcCatchUpBound(pc, 0.0, dt), 0.5);
  EXPECT_NEAR(CalcCatchUpBound(pc, 1.2499, dt), 0.1, 1e-9);
}

TEST(TrajectoryScaling, RecoveryIsSaturatedBySafety) {
  const DsBounds hard{-4.0, 4.0};
  // Recovery wants +3 (catching up), safety allows at most -1: -1, and f = f_min.
  const ScalingCoefficients c = Coeffs(-0.5, 3.0);
  ScalingDecision d = DecideScaling(c, CalcSafetyBounds(c, 3.5), hard, 0.5, 3.0, 3.5, 1e-9);
  EXPECT_TRUE(d.feasible);
  EXPECT_DOUBLE_EQ(d.ds_ddot, -1.0);
  EXPECT_DOUBLE_EQ(c.A1 * d.ds_ddot + c.A2, 3.5);
  // Safety slack: the recovery, capped by the catch-up limit.
  const ScalingCoefficients far = Coeffs(-0.5, 6.0);
  d = DecideScaling(far, CalcSafetyBounds(far, 3.5), hard, 0.5, 3.0, 3.5, 1e-9);
  EXPECT_DOUBLE_EQ(d.ds_ddot, 0.5);
  // Safety asks for more than the catch-up limit: safety wins, within the hard bounds.
  const ScalingCoefficients behind = Coeffs(2.0, 1.5);
  d = DecideScaling(behind, CalcSafetyBounds(behind, 3.5), hard, 0.5, 0.0, 3.5, 1e-9);
  EXPECT_TRUE(d.feasible);
  EXPECT_DOUBLE_EQ(d.ds_ddot, 1.0);
}

TEST(TrajectoryScaling, InfeasibleWhenStoppedAndTheBoundAsksToGoBack) {
  // Remark 1: stopped (hard.lo = 0), yet f >= f_min needs Ds_ddot <= -1.
  const ScalingCoefficients c = Coeffs(-0.5, 3.0);
  const ScalingDecision d = DecideScaling(c, CalcSafetyBounds(c, 3.5), DsBounds{0.0, 4.0}, 0.5, 0.0, 3.5, 1e-9);
  EXPECT_FALSE(d.feasible);
  // At rest on a dwell (A1 = 0) with f < f_min: nothing scaling can do.
  const ScalingCoefficients rest = Coeffs(0.0, 3.0);
  EXPECT_FALSE(DecideScaling(rest, CalcSafetyBounds(rest, 3.5), DsBounds{0.0, 4.0}, 0.5, 0.0, 3.5, 1e-9).feasible);
}


TEST(TrajectoryScaling, FasterThanMaxRateWithSafetySlackBrakesNotAccelerates) {
  // Regression: the catch-up cap was intersected with the safety lower bound
  // only. Running at s_r_dot = 2 (> max_rate 1.25) with safety slack
  // (S.lo = -10 below hard.lo = -4), the cap (1.25 - 2)/dt = -750 and the
  // interval [-4, -10] came out empty: the fallback picked hard.hi = +4,
  // full acceleration. The cap yields to the overall lower bound: brake at -4.
  const PathConstraints pc{100.0, 1.25, 0.5, 4.0};
  const double dt = 1e-3;
  const DsBounds hard = CalcHardConstraintBounds(pc, 5.0, 2.0, dt);
  ASSERT_DOUBLE_EQ(hard.lo, -4.0);
  const double catch_up = CalcCatchUpBound(pc, 2.0, dt);
  ASSERT_LT(catch_up, hard.lo);
  const ScalingCoefficients slack = Coeffs(2.0, 23.5);  // f = 2 Ds_ddot + 23.5 >= 3.5: S.lo = -10
  const DsBounds S = CalcSafetyBounds(slack, 3.5);
  ASSERT_DOUBLE_EQ(S.lo, -10.0);
  const ScalingDecision d = DecideScaling(slack, S, hard, catch_up, 0.0, 3.5, 1e-9);
  EXPECT_TRUE(d.feasible);
  EXPECT_DOUBLE_EQ(d.ds_ddot, -4.0);
  // Simulated over 2 s: s_r_dot comes down to max_rate and stays there.
  double s = 5.0, s_dot = 2.0, max_s_dot = s_dot;
  for (int k = 0; k < 2000; ++k) {
    const DsBounds h = CalcHardConstraintBounds(pc, s, s_dot, dt);
    const double cu = CalcCatchUpBound(pc, s_dot, dt);
    const ScalingDecision dk = DecideScaling(slack, S, h, cu, 3.0, 3.5, 1e-9);
    s_dot += dt * dk.ds_ddot;
    s += dt * s_dot;
    max_s_dot = std::max(max_s_dot, s_dot);
  }
  EXPECT_LE(max_s_dot, 2.0);
  EXPECT_NEAR(s_dot, 1.25, 1e-9);
}

}  // namespace
}  // namespace safecell::control
