#pragma once
// Trajectory scaling (19)-(29): the reference moves along the nominal path
// with s_r = s_n + Ds. The safety function is affine in Ds_ddot,
// f = A1 Ds_ddot + A2, which bounds Ds_ddot; the recovery dynamics (29)
// Ds_ddot = sat(-k_d Ds_dot - k_p Ds, lo, hi) bring Ds back to zero.

#include "control/operator_estimate.h"
#include "control/safety_function.h"
#include "control/types.h"

namespace safecell::control {

// The geometry at the current s_r: p_r and its path derivatives.
struct PathPoint {
  Vector3 p;     // p_r(s_r)
  Vector3 dp;    // dp_r/ds
  Vector3 ddp;   // d2p_r/ds2
};

struct ScalingCoefficients {
  double d = 0.0, d_dot = 0.0;
  Vector3 n = Vector3::Zero();  // (p_r - p_o) / d
  double a2 = 0.0, a1 = 0.0;
  double A1 = 0.0, A2 = 0.0;     // f = A1 Ds_ddot + A2
};

// A1 = a2 (n . p'),
// A2 = a2 (n . p' s_n_ddot + n . p'' s_r_dot^2 - n . a_o + (|rd|^2 - d_dot^2)/d)
//      + a1 d_dot + a0 d,   rd = p' s_r_dot - v_o.
ScalingCoefficients CalcScalingCoefficients(const SafetyFunctionParams& params, const PathPoint& path,
                                            double s_r_dot, double s_n_ddot, const OperatorEstimate& op);

// Bounds (27)-(28) on Ds_ddot from f >= f_min; +-infinity where unbounded.
// |A1| <= a1_eps counts as A1 = 0 (no bound).
struct DsBounds {
  double lo = 0.0, hi = 0.0;
};
DsBounds CalcSafetyBounds(const ScalingCoefficients& c, double f_min, double a1_eps = 1e-9);

// The constraints on s_r over one step of length dt (semi-implicit Euler:
// s_r_dot' = s_r_dot + dt s_r_ddot, s_r' = s_r + dt s_r_dot'), as intervals
// on s_r_ddot:
//   hard:  (20) s_r_dot' >= 0 (no reverse motion),
//          (21) s_r' <= s_final (the end point is not overcome),
//          |s_r_ddot| <= max_path_accel: what the robots can follow (the
//          paper has no such bound; without it a safety bound with A1 ~ 0
//          asks for an unbounded path acceleration)
//   catch-up (ours):     s_r_dot' <= max_rate, s_r_ddot <= max_accel
// The catch-up limits bound the recovery towards the nominal timing only:
// when the safety bound itself asks for a faster motion along the path
// (the operator approaching from behind), safety wins, within (20)-(21).
struct PathConstraints {
  double s_final = 0.0;
  double max_rate = 1.25;   // s_r_dot upper bound for catching up (1 = nominal speed)
  double max_accel = 0.5;   // 1/s, s_r_ddot upper bound for catching up
  double max_path_accel = 4.0;  // 1/s, |s_r_ddot| bound in every case
};
DsBounds CalcHardConstraintBounds(const PathConstraints& c, double s_r, double s_r_dot, double dt);
// Upper bound on s_r_ddot from the catch-up limits (the lower side is -inf).
double CalcCatchUpBound(const PathConstraints& c, double s_r_dot, double dt);

// The scaling decision of one tick, from (29): Ds_ddot = sat(recovery) within
// the safety bounds S, the hard constraints and the catch-up limit. All
// bounds here are on Ds_ddot. feasible = false when no Ds_ddot within the
// hard constraints keeps f >= f_min - f_tol (Remark 1).
struct ScalingDecision {
  bool feasible = true;
  double ds_ddot = 0.0;
};
ScalingDecision DecideScaling(const ScalingCoefficients& c, const DsBounds& safety, const DsBounds& hard,
                              double catch_up_hi, double recovery, double f_min, double f_tol);

}  // namespace safecell::control
