#include "control/safety_function.h"

#include <gtest/gtest.h>

#include "control/trajectory_scaling.h"

namespace safecell::control {
namespace {

TEST(SafetyFunction, WeightsAreEquation18) {
  const SafetyFunctionParams p;  // the paper's weights
  EXPECT_NEAR(SafetyWeightA2(p, 3.0, -0.5), 0.5 * (1.0 + std::exp(-0.3 + 0.25)), 1e-15);
  EXPECT_NEAR(SafetyWeightA1(p, 3.0), 2.0 * std::exp(-1.5), 1e-15);
  // At rest, f is a0 d: with a0 = 1 the reference keeps f_min metres away.
  EXPECT_DOUBLE_EQ(SafetyFunction(p, 3.5, 0.0, 0.0), 3.5);
}

// A curved path, a scaled parameter and an accelerating operator: the
// decomposition f = A1 Ds_ddot + A2 against f from finite differences of d(t).
TEST(SafetyFunction, A1AndA2MatchAFiniteDifferenceOfF) {
  const SafetyFunctionParams params;
  auto path = [](double s) { return Vector3(s, 0.3 * s * s, 0.1 * std::sin(s)); };
  auto dpath = [](double s) { return Vector3(1.0, 0.6 * s, 0.1 * std::cos(s)); };
  auto ddpath = [](double s) { return Vector3(0.0, 0.6, -0.1 * std::sin(s)); };
  const Vector3 po0(2.0, 3.0, 1.3), vo(-0.4, 0.2, 0.0), ao(0.3, -0.5, 0.1);
  auto p_o = [&](double t) { return Vector3(po0 + vo * t + 0.5 * ao * t * t); };
  for (double s0 : {0.2, 1.0, 2.5}) {
    for (double s_dot : {0.0, 0.6, 1.2}) {
      for (double s_ddot : {-2.0, 0.0, 0.7}) {
        const double s_n_ddot = 0.3;  // Ds_ddot = s_r_ddot - s_n_ddot
        auto s_r = [&](double t) { return s0 + s_dot * t + 0.5 * s_ddot * t * t; };
        auto d = [&](double t) { return (path(s_r(t)) - p_o(t)).norm(); };
        const double h = 1e-4;
        const double d0 = d(0.0);
        const double d_dot = (d(h) - d(-h)) / (2 * h);
        const double d_ddot = (d(h) - 2 * d0 + d(-h)) / (h * h);
        const double f_fd = SafetyFunction(params, d0, d_dot, d_ddot);

        OperatorEstimate op;
        op.p_WO = po0;
        op.v_WO = vo;
        op.a_WO = ao;
        const ScalingCoefficients c =
            CalcScalingCoefficients(params, PathPoint{path(s0), dpath(s0), ddpath(s0)}, s_dot, s_n_ddot, op);
        EXPECT_NEAR(c.d, d0, 1e-12);
        EXPECT_NEAR(c.d_dot, d_dot, 1e-7);
        // FD error: h^2 d''''/12 ~ 1e-9, rounding 4 eps d / h^2 ~ 1e-7.
        EXPECT_NEAR(c.A1 * (s_ddot - s_n_ddot) + c.A2, f_fd, 2e-6)
            << "s0 " << s0 << " s_dot " << s_dot << " s_ddot " << s_ddot;
      }
    }
  }
}

}  // namespace
}  // namespace safecell::control
