#include "control/trajectory_scaling.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace safecell::control {

ScalingCoefficients CalcScalingCoefficients(const SafetyFunctionParams& params, const PathPoint& path,
                                            double s_r_dot, double s_n_ddot, const OperatorEstimate& op) {
  ScalingCoefficients c;
  const Vector3 r = path.p - op.p_WO;
  c.d = std::max(r.norm(), 1e-9);
  c.n = r / c.d;
  const Vector3 rd = path.dp * s_r_dot - op.v_WO;
  c.d_dot = c.n.dot(rd);
  c.a2 = SafetyWeightA2(params, c.d, c.d_dot);
  c.a1 = SafetyWeightA1(params, c.d);
  const double n_dp = c.n.dot(path.dp);
  c.A1 = c.a2 * n_dp;
  const double curvature = (rd.squaredNorm() - c.d_dot * c.d_dot) / c.d;
  c.A2 = c.a2 * (n_dp * s_n_ddot + c.n.dot(path.ddp) * s_r_dot * s_r_dot - c.n.dot(op.a_WO) + curvature) +
         c.a1 * c.d_dot + params.a0 * c.d;
  return c;
}

DsBounds CalcSafetyBounds(const ScalingCoefficients& c, double f_min, double a1_eps) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  DsBounds b{-kInf, kInf};
  if (c.A1 > a1_eps) {
    b.lo = (f_min - c.A2) / c.A1;
  } else if (c.A1 < -a1_eps) {
    b.hi = (f_min - c.A2) / c.A1;
  }
  return b;
}

DsBounds CalcHardConstraintBounds(const PathConstraints& c, double s_r, double s_r_dot, double dt) {
  DsBounds b;
  b.lo = std::max(-s_r_dot / dt, -c.max_path_accel);                      // (20)
  b.hi = std::min(((c.s_final - s_r) / dt - s_r_dot) / dt, c.max_path_accel);  // (21)
  return b;
}

double CalcCatchUpBound(const PathConstraints& c, double s_r_dot, double dt) {
  return std::min((c.max_rate - s_r_dot) / dt, c.max_accel);
}

ScalingDecision DecideScaling(const ScalingCoefficients& c, const DsBounds& safety, const DsBounds& hard,
                              double catch_up_hi, double recovery, double f_min, double f_tol) {
  ScalingDecision out;
  const double lo = std::max(safety.lo, hard.lo);
  // The catch-up limit yields to the overall lower bound (safety and hard
  // constraints): above max_rate it asks for braking, which must not make
  // the interval empty (an empty one picked full acceleration).
  const double hi = std::min({safety.hi, hard.hi, std::max(catch_up_hi, lo)});
  if (lo <= hi) {
    out.ds_ddot = std::clamp(recovery, lo, hi);
  } else {
    // S and the hard constraints are disjoint: the best f within the
    // constraints (it may still be within f_tol of f_min: a numerical tie).
    out.ds_ddot = c.A1 >= 0.0 ? hard.hi : hard.lo;
  }
  // With |A1| ~ 0 (the path does not move p_r towards or away from the
  // operator, e.g. at rest on a dwell) S is unbounded but f = A2 regardless.
  out.feasible = c.A1 * out.ds_ddot + c.A2 >= f_min - f_tol;
  return out;
}

}  // namespace safecell::control
