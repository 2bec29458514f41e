#pragma once
// What the leader's safety governor decided on one tick, for logs, the
// validation stage and tests; shared by the paper's law and the protective
// layer. Unknown values are NaN.

#include <limits>

#include "control/types.h"

namespace safecell::control {

// kImpedance: the paper's impedance avoidance (30)-(32); kAvoidance: the
// protective layer's evasion. Both leave the path. kFailsafe: the shield's
// committed stop (the path rate and every robot's velocities ramp to zero);
// kStandstill: the robots hold at rest until a step verifies again.
enum class SafetyMode { kNominal, kScaling, kImpedance, kAvoidance, kFailsafe, kStandstill };
const char* ToString(SafetyMode mode);
inline bool IsOffPath(SafetyMode mode) { return mode == SafetyMode::kImpedance || mode == SafetyMode::kAvoidance; }

struct SafetyStatus {
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  SafetyMode mode = SafetyMode::kNominal;
  double s_n = 0.0, s_r = 0.0, s_r_dot = 0.0, s_r_ddot = 0.0;
  double ds = 0.0, ds_dot = 0.0, ds_ddot = 0.0;
  // The paper's safety function (17) on the centroid distance; the
  // protective layer reports it too, for comparison (it does not act on it).
  double f = 0.0, d = 0.0, d_dot = 0.0, d_ddot = 0.0;
  double A1 = 0.0, A2 = 0.0;
  double bound_lo = 0.0, bound_hi = 0.0;  // the paper's safety bounds (27)-(28) on Ds_ddot
  Vector3 p_r = Vector3::Zero(), p_n = Vector3::Zero();
  Vector3 f_r = Vector3::Zero();
  double beta1 = 0.0, beta2 = 0.0;
  Vector3 p_rs = Vector3::Zero();  // p_r(t_s) of the current/last off-path phase
  // The protective layer's separation rule, for the binding person (NaN in
  // the paper's mode and while no person is known).
  double sep_distance = kUnknown;  // m, envelope to her inflated disc
  double sep_required = kUnknown;  // m, S_p at the current path rate
  double sep_margin = kUnknown;    // m, sep_distance - sep_required
  double sep_uncertainty = kUnknown;  // m, Z_d: what her disc is inflated by for the estimate's uncertainty
  double stop_margin = kUnknown;   // m, the rule at the predicted standstill
  double rate_cap = kUnknown;      // the largest path rate the rule allows
  double release_margin = kUnknown;  // m, off the path: the release check's worst margin (>= 0: may return)
  int binding_person = -1;
  // Whether the leader's own rule says the person is safe this tick (the
  // validation stage compares it with the truth).
  bool believes_safe = true;

  // The path's part of the status, on the path: the mode, s_r and its rates,
  // and Ds = s_r - s_n with its rates (s_n_ddot = 0: the nominal parameter runs at rate 1).
  void SetOnPath(SafetyMode m, double s_r_in, double s_r_dot_in, double s_r_ddot_in, double s_n_dot) {
    mode = m;
    s_r = s_r_in;
    s_r_dot = s_r_dot_in;
    s_r_ddot = s_r_ddot_in;
    ds = s_r - s_n;
    ds_dot = s_r_dot - s_n_dot;
    ds_ddot = s_r_ddot;
  }
};

}  // namespace safecell::control
