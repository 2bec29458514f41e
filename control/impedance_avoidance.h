#pragma once
// Impedance avoidance (30)-(32): the reference centroid leaves the path,
//   p_r = p_r(t_s) + Dp,   M Dp'' + D Dp' + K Dp = f_r,
//   f_r = beta1(d) (k_r1 + k_r2 beta2(d_dot)) grad f,  grad f = a2 n,
// with Dp(t_s) = 0 and Dp'(t_s) = p_r_dot(t_s^-).
// beta1 = 1 while d < d(t_s) + Delta_d, then falls to 0 over beta1_width;
// beta2 = 1 while d_dot < 0, then falls to 0 over beta2_width. Both falls
// are half cosines (C1, monotone); the paper gives the shapes only in a
// figure the text lost.

#include <Eigen/Core>

#include "control/operator_estimate.h"
#include "control/safety_function.h"
#include "control/types.h"

namespace safecell::control {

struct ImpedanceParams {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d D = 6.5 * Eigen::Matrix3d::Identity();
  Eigen::Matrix3d K = 10.0 * Eigen::Matrix3d::Identity();
  double k_r1 = 6.0;
  double k_r2 = 12.0;
  double delta_d = 1.5;        // m
  double beta1_width = 0.5;    // m
  double beta2_width = 0.2;    // m/s
  double return_tol_p = 1e-3;  // m: |Dp| below this to return to the path
  double return_tol_v = 1e-3;  // m/s: |Dp'| below this to return
};

// 1 for x <= x0, half-cosine fall to 0 at x0 + width, 0 beyond.
double SmoothStepDown(double x, double x0, double width);

struct ImpedanceState {
  Vector3 p_rs = Vector3::Zero();  // p_r(t_s)
  double d_s = 0.0;                // d(t_s)
  Vector3 dp = Vector3::Zero();    // Dp
  Vector3 dp_dot = Vector3::Zero();
};

struct ImpedanceOutput {
  Vector3 p_r, p_r_dot, p_r_ddot;
  Vector3 f_r;
  double beta1 = 0.0, beta2 = 0.0;
  double d = 0.0, d_dot = 0.0, d_ddot = 0.0, a2 = 0.0, a1 = 0.0, f = 0.0;
};

// Evaluates the impedance reference at the current state (no integration).
ImpedanceOutput CalcImpedance(const ImpedanceParams& params, const SafetyFunctionParams& safety,
                              const ImpedanceState& state, const OperatorEstimate& op);

// Advances Dp by dt with the acceleration of `out` (semi-implicit Euler).
void AdvanceImpedance(const ImpedanceOutput& out, double dt, ImpedanceState* state);

}  // namespace safecell::control
