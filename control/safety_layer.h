#pragma once
// The leader's safety layer: the state machine of Fig. 2 over trajectory
// scaling (19)-(29) and impedance avoidance (30)-(32). Each tick it turns the
// nominal path, the clock and the operator estimate into the reference
// sigma_r and its first two time derivatives.
//
//   NOMINAL   -> SCALING    the nominal step would give f <= f_min
//   SCALING   -> NOMINAL    Ds, Ds_dot back within ds_return_tol and the
//                           nominal step keeps f > f_min
//   SCALING   -> IMPEDANCE  no Ds_ddot within the path constraints ((20),
//                           (21), catch-up) keeps f >= f_min (Remark 1)
//   IMPEDANCE -> SCALING    f_r = 0 (beta1 = 0) and |Dp|, |Dp'| within
//                           return tolerances: p_r snaps (by < tol) back to
//                           p_r(t_s), s_r resumes where it stopped
// A lost operator (estimate not valid) is treated conservatively: on the
// path the leader brakes to a stop as hard as the constraints allow and
// stays stopped until the operator is seen again; in IMPEDANCE it keeps
// avoiding the last known position and does not return to the path.
// Every transition is reported to the EventSink with its time and cause.

#include <string>

#include "control/event_sink.h"
#include "control/impedance_avoidance.h"
#include "control/operator_estimate.h"
#include "control/reference_path.h"
#include "control/safety_governor.h"
#include "control/protective_params.h"
#include "control/shield_params.h"
#include "control/trajectory_scaling.h"

namespace safecell::control {

struct SafetyLayerParams {
  bool enabled = true;         // false: always NOMINAL (for showing what the layer prevents)
  SafetyFunctionParams f;
  double f_min = 3.5;
  double k_d = 4.5;            // 1/s
  double k_p = 5.0;            // 1/s^2
  double max_rate = 1.25;      // catch-up: s_r_dot <= max_rate
  double max_accel = 0.5;      // catch-up: s_r_ddot <= max_accel (1/s)
  double max_path_accel = 4.0; // |s_r_ddot| <= max_path_accel always (1/s)
  double ds_return_tol = 1e-3; // s and s/s: SCALING -> NOMINAL
  double f_tol = 1e-6;         // numerical slack on f >= f_min
  ImpedanceParams impedance;
  ProtectiveParams protective;  // used by the protective layer only
  ShieldParams shield;          // used by the shield only
};

// The paper's f (17) on the centroid distance from the reference (its first
// three entries) to the person `op`, with d and its rates, into `st`: the
// other methods report it for comparison (they do not act on it).
void SetComparisonF(const SafetyFunctionParams& p, const Vector& sigma_r, const Vector& sigma_r_dot,
                    const Vector& sigma_r_ddot, const OperatorEstimate& op, SafetyStatus* st);

class SafetyLayer final : public SafetyGovernor {
 public:
  // The first three entries of the path's sigma are the centroid position.
  SafetyLayer(const ReferencePath& path, const SafetyLayerParams& params);

  void Step(double t, const OperatorEstimate& op, double dt, EventSink* events);
  // The paper's law knows one operator: with several, it acts on the
  // nearest valid one (by the centroid distance d), or on a lost one when
  // none is valid.
  void Step(double t, const std::vector<OperatorEstimate>& persons, double dt, EventSink* events) override;

  const Vector& sigma_r() const override { return sigma_r_; }
  const Vector& sigma_r_dot() const override { return sigma_r_dot_; }
  const Vector& sigma_r_ddot() const override { return sigma_r_ddot_; }
  const SafetyStatus& status() const override { return status_; }
  double f_min() const override { return params_.f_min; }
  const SafetyLayerParams& params() const { return params_; }

 private:
  void Transition(SafetyMode to, double t, const std::string& cause, EventSink* events);
  PathPoint PathPointAt(double s);
  void StepImpedance(double dt, double s_n, double s_n_dot, const ImpedanceOutput& out);
  // No estimate has ever arrived: brake on the path, everything about the operator unknown.
  void StepNeverSeen(double t, double dt, double s_n_dot, EventSink* events);
  void EnterImpedance(double t, const std::string& cause, const ScalingCoefficients& c, EventSink* events);

  const ReferencePath& path_;
  SafetyLayerParams params_;
  SafetyMode mode_ = SafetyMode::kNominal;
  bool lost_ = false, have_valid_ = false;
  OperatorEstimate last_valid_;
  double s_r_ = 0.0, s_r_dot_ = 0.0;
  ImpedanceState imp_;
  Vector sigma_frozen_;  // sigma_r(t_s): orientation and formation held in IMPEDANCE
  PathSample sample_;
  Vector sigma_r_, sigma_r_dot_, sigma_r_ddot_;
  SafetyStatus status_;
};

}  // namespace safecell::control
