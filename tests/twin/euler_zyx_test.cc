#include "twin/euler_zyx.h"

#include <gtest/gtest.h>

namespace safecell::twin {
namespace {

TEST(EulerZyx, RoundTripAndBranches) {
  const Vector3 o(2.9, -0.7, 0.4);
  const Matrix3 R = RotationFromEulerZyx(o);
  EXPECT_TRUE(EulerZyxFromRotation(R, o).isApprox(o, 1e-12));
  // Continuity across +-pi: a hint near 3.2 rad picks yaw = 3.2, not -3.08.
  const Vector3 o2(3.2, 0.1, 0.0);
  EXPECT_NEAR(EulerZyxFromRotation(RotationFromEulerZyx(o2), o2).x(), 3.2, 1e-12);
  EXPECT_NEAR(EulerZyxFromRotation(RotationFromEulerZyx(o2)).x(), 3.2 - 2 * M_PI, 1e-12);
}

// omega = T(o) o_dot, checked against omega from finite differences of R.
TEST(EulerZyx, RateMatrixAndItsDerivative) {
  const Vector3 o(0.4, -0.3, 1.1), o_dot(0.7, -0.2, 0.5);
  const double h = 1e-6;
  const Matrix3 dR = (RotationFromEulerZyx(o + h * o_dot) - RotationFromEulerZyx(o - h * o_dot)) / (2 * h);
  const Matrix3 W = dR * RotationFromEulerZyx(o).transpose();  // [omega]x
  const Vector3 omega(W(2, 1), W(0, 2), W(1, 0));
  EXPECT_TRUE((EulerZyxRateMatrix(o) * o_dot).isApprox(omega, 1e-8));
  const Matrix3 dT = (EulerZyxRateMatrix(o + h * o_dot) - EulerZyxRateMatrix(o - h * o_dot)) / (2 * h);
  EXPECT_TRUE(EulerZyxRateMatrixDotTimesRate(o, o_dot).isApprox(dT * o_dot, 1e-8));
}

}  // namespace
}  // namespace safecell::twin
