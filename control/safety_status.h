#pragma once
// What the leader's safety governor decided on one tick, for logs, the
// validation stage and tests; shared by the paper's law, the protective
// layer and the shield. Unknown values are NaN.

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

// The leader's safety status of one tick, written by the safety method in
// force (safety_layer.cc: the paper's law; protective_layer.cc; shield.cc)
// and read by the log (timeseries.csv), the run's figures and the
// validation stage (belief vs truth). A common core every method writes,
// then a part per method; a field a method does not compute is NaN
// (kUnknown), never a stand-in number.
struct SafetyStatus {
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

  // ---- The core: every method ----
  SafetyMode mode = SafetyMode::kNominal;
  // The path parameter: nominal s_n (s, runs at rate 1), reference s_r (s)
  // with its rate (-) and acceleration (1/s); Ds = s_r - s_n and its rates.
  double s_n = 0.0, s_r = 0.0, s_r_dot = 0.0, s_r_ddot = 0.0;
  double ds = 0.0, ds_dot = 0.0, ds_ddot = 0.0;
  // The paper's safety function (17) on the centroid distance d (m) and its
  // rates (m/s, m/s^2): the paper's law acts on it; the protective layer and
  // the shield report it for comparison (they do not act on it). NaN while
  // no person is known (the shield, the protective layer).
  double f = 0.0, d = 0.0, d_dot = 0.0, d_ddot = 0.0;
  Vector3 p_r = Vector3::Zero(), p_n = Vector3::Zero();  // m, the reference and the nominal load position
  Vector3 p_rs = Vector3::Zero();  // m, p_r(t_s): where the current/last off-path phase left the path
  // Whether the leader's own method says the persons are safe this tick
  // (the validation stage compares it with the truth: belief vs truth).
  // Every method sets it each tick; false until one has.
  bool believes_safe = false;

  // ---- The paper's law (safety_layer.cc); NaN under the other methods ----
  // Scaling: f's one-step prediction f(Ds_ddot) = A1 Ds_ddot + A2 (23),
  // and the safety bounds (27)-(28) on Ds_ddot (1/s).
  double A1 = 0.0, A2 = 0.0;
  double bound_lo = 0.0, bound_hi = 0.0;
  // Impedance avoidance (30)-(32): the repulsive force f_r of the impedance
  // model M p_r_ddot = f_r - D Dp_dot - K Dp (N, with M in kg) and its
  // smooth gates beta1 (distance), beta2 (approach speed), in [0, 1]. The protective layer writes here its
  // evasion offset's acceleration (m/s^2; it has no force) and leaves the
  // gates 0.
  Vector3 f_r = Vector3::Zero();
  double beta1 = 0.0, beta2 = 0.0;

  // ---- The separation rule (protective_layer.cc, shield.cc) for the ----
  // ---- binding person; NaN under the paper's law and while no one is known ----
  double sep_distance = kUnknown;     // m, the formation's envelope to her inflated disc
  double sep_required = kUnknown;     // m, S_p at the current path rate
  double sep_margin = kUnknown;       // m, sep_distance - sep_required (the shield: its verification's slack)
  double sep_uncertainty = kUnknown;  // m, Z_d: what her disc is inflated by for the estimate's uncertainty
  double stop_margin = kUnknown;      // m, the rule at the predicted standstill (protective)
  double rate_cap = kUnknown;         // the largest path rate the rule allows (protective)
  double release_margin = kUnknown;   // m, off the path: the release check's worst margin (>= 0: may return)
  int binding_person = -1;            // the person the rule binds on (scenario order), -1 none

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
