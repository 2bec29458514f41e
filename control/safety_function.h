#pragma once
// The safety function (17)-(18) of the leader:
//   f  = a2(d, d_dot) d_ddot + a1(d) d_dot + a0 d
//   a2 = k_a2 (1 + exp(-g1 d - g2 d_dot)),  a1 = k_a1 exp(-g3 d),  a0 const
// d = ||p_r - p_o||: reference centroid to the operator's chest. The paper
// calls g1..g3 gamma_1..gamma_3 and reuses gamma_1, gamma_2 in (23); here the
// weights are g1..g3 and the coefficients of (23) are not named gamma.

namespace safecell::control {

struct SafetyFunctionParams {
  double g1 = 0.1;   // 1/m
  double g2 = 0.5;   // s/m
  double g3 = 0.5;   // 1/m
  double k_a1 = 2.0;
  double k_a2 = 0.5;
  double a0 = 1.0;
};

double SafetyWeightA2(const SafetyFunctionParams& p, double d, double d_dot);
double SafetyWeightA1(const SafetyFunctionParams& p, double d);
double SafetyFunction(const SafetyFunctionParams& p, double d, double d_dot, double d_ddot);

}  // namespace safecell::control
