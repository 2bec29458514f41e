#include "control/impedance_avoidance.h"

#include <gtest/gtest.h>

namespace safecell::control {
namespace {

TEST(ImpedanceAvoidance, ActivationShapes) {
  EXPECT_EQ(SmoothStepDown(1.0, 2.0, 0.5), 1.0);
  EXPECT_EQ(SmoothStepDown(2.0, 2.0, 0.5), 1.0);
  EXPECT_NEAR(SmoothStepDown(2.25, 2.0, 0.5), 0.5, 1e-15);
  EXPECT_EQ(SmoothStepDown(2.5, 2.0, 0.5), 0.0);
  EXPECT_EQ(SmoothStepDown(9.0, 2.0, 0.5), 0.0);
  for (double x = 2.0; x < 2.5; x += 0.01) EXPECT_GE(SmoothStepDown(x, 2.0, 0.5), SmoothStepDown(x + 0.01, 2.0, 0.5));
}

TEST(ImpedanceAvoidance, ForcePushesAwayAlongTheGradientOfF) {
  const ImpedanceParams ip;
  const SafetyFunctionParams sp;
  ImpedanceState s;
  s.p_rs = Vector3(0, 0, 1);
  s.d_s = 3.0;
  OperatorEstimate op;
  op.p_WO = Vector3(3, 0, 1);
  op.v_WO = Vector3(-1, 0, 0);  // approaching: d_dot < 0, beta2 = 1
  const ImpedanceOutput out = CalcImpedance(ip, sp, s, op);
  EXPECT_EQ(out.beta1, 1.0);
  EXPECT_EQ(out.beta2, 1.0);
  const double a2 = SafetyWeightA2(sp, 3.0, -1.0);
  EXPECT_TRUE(out.f_r.isApprox(Vector3(-(6.0 + 12.0) * a2, 0, 0)));  // grad f = a2 n, n = (p_r - p_o)/d
  EXPECT_TRUE(out.p_r_ddot.isApprox(out.f_r));                     // M = I, at rest
  // f of this motion: a2 d_ddot + a1 d_dot + a0 d with d_ddot = n . (p_r_ddot - a_o).
  EXPECT_NEAR(out.f, a2 * (-out.p_r_ddot.x()) + SafetyWeightA1(sp, 3.0) * -1.0 + 3.0, 1e-12);
}

TEST(ImpedanceAvoidance, WithoutForceTheDisplacementDecaysToZero) {
  const ImpedanceParams ip;
  const SafetyFunctionParams sp;
  ImpedanceState s;
  s.p_rs = Vector3(0, 0, 1);
  s.d_s = 3.0;
  s.dp = Vector3(0.5, -0.2, 0.1);
  s.dp_dot = Vector3(0.3, 0.0, 0.0);
  OperatorEstimate op;
  op.p_WO = Vector3(50, 0, 1);  // far: beta1 = 0
  for (int k = 0; k < 10000; ++k) AdvanceImpedance(CalcImpedance(ip, sp, s, op), 1e-3, &s);
  // Slowest pole of s^2 + 6.5 s + 10 is -2.5: e^-25 after 10 s.
  EXPECT_LT(s.dp.norm(), 1e-9);
  EXPECT_LT(s.dp_dot.norm(), 1e-9);
}

}  // namespace
}  // namespace safecell::control
