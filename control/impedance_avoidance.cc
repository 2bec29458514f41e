#include "control/impedance_avoidance.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace safecell::control {

double SmoothStepDown(double x, double x0, double width) {
  if (x <= x0) return 1.0;
  if (width <= 0.0 || x >= x0 + width) return 0.0;
  return 0.5 * (1.0 + std::cos(M_PI * (x - x0) / width));
}

ImpedanceOutput CalcImpedance(const ImpedanceParams& params, const SafetyFunctionParams& safety,
                              const ImpedanceState& state, const OperatorEstimate& op) {
  ImpedanceOutput out;
  out.p_r = state.p_rs + state.dp;
  out.p_r_dot = state.dp_dot;
  const Vector3 r = out.p_r - op.p_WO;
  out.d = std::max(r.norm(), 1e-9);
  const Vector3 n = r / out.d;
  const Vector3 rd = out.p_r_dot - op.v_WO;
  out.d_dot = n.dot(rd);
  out.a2 = SafetyWeightA2(safety, out.d, out.d_dot);
  out.a1 = SafetyWeightA1(safety, out.d);

  // Virtual repulsive force along grad f = df/dp_r_ddot = a2 n.
  out.beta1 = SmoothStepDown(out.d, state.d_s + params.delta_d, params.beta1_width);
  out.beta2 = SmoothStepDown(out.d_dot, 0.0, params.beta2_width);
  out.f_r = out.beta1 * (params.k_r1 + params.k_r2 * out.beta2) * out.a2 * n;

  // Impedance dynamics (31).
  out.p_r_ddot = params.M.partialPivLu().solve(out.f_r - params.D * state.dp_dot - params.K * state.dp);

  // The safety value of this reference motion.
  out.d_ddot = n.dot(out.p_r_ddot - op.a_WO) + (rd.squaredNorm() - out.d_dot * out.d_dot) / out.d;
  out.f = out.a2 * out.d_ddot + out.a1 * out.d_dot + safety.a0 * out.d;
  return out;
}

void AdvanceImpedance(const ImpedanceOutput& out, double dt, ImpedanceState* state) {
  state->dp_dot += dt * out.p_r_ddot;
  state->dp += dt * state->dp_dot;
}

}  // namespace safecell::control
