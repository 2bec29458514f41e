#pragma once
// The protective layer (`safety.method: protective`): the leader keeps every
// person's separation rule (control/separation_rule.h) on the distance from
// the formation's declared envelope (control/formation_envelope.h) to her
// inflated disc, and leaves the path in time when braking on it cannot.
//
//   NOMINAL   -> SCALING    the nominal rate breaks the rule for someone, or a
//                           person is lost
//   SCALING   -> NOMINAL    Ds, Ds_dot back within ds_return_tol and the
//                           nominal rate keeps the rule for everyone
//   NOMINAL/SCALING -> AVOIDANCE
//                           the rule at the standstill that braking at a_b
//                           reaches (her moving on at her estimated velocity)
//                           has less than switch_margin: switch now, while
//                           the path still brakes, not once it has stopped
//   AVOIDANCE -> SCALING    released (below) and the offset back within
//                           return_tol: s_r resumes where it stopped
// In AVOIDANCE the path rate keeps braking at a_b to a standstill (the
// braking the rule counts on) and a plan offset Dp of the whole formation
// moves it away from whoever is short of S_p(0) + release_margin, at most
// evade_speed and evade_accel, never towards a station or the floor's edge
// faster than obstacle_rate times the clearance above obstacle_clearance
// (and not at all when already closer: a control barrier per pair).
// Release: the rule at the path point holds with release_margin and the
// path over release_horizon keeps switch_margin, for everyone, for
// release_hold seconds; then Dp returns to zero (return_speed), the evasion
// still acting, without the barriers (the return retraces the offset to the
// path, which the cell's layout keeps clear of the stations). No gain switches between 0 and 1: the evasion speed is
// proportional to the shortfall; the only switches (to AVOIDANCE, release)
// have hysteresis (switch_margin < release_margin, release_hold).
// A lost person: the path brakes as hard as (20) allows and holds; in
// AVOIDANCE the offset stops; no release until she is seen again.

#include <string>
#include <vector>

#include "control/formation_envelope.h"
#include "control/formation_motion.h"
#include "control/load_transport_path.h"
#include "control/person_roster.h"
#include "control/plan_geometry.h"
#include "control/safety_governor.h"
#include "control/safety_layer.h"
#include "control/trajectory_scaling.h"

namespace safecell::control {

// The cell's static obstacles as the leader knows them (stations, the floor
// outside its edge).
struct CellObstacles {
  std::vector<PlanBox> boxes;
  std::vector<std::string> names;
};

class ProtectiveLayer final : public SafetyGovernor {
 public:
  ProtectiveLayer(const LoadTransportPath& path, const SafetyLayerParams& params, FormationEnvelope envelope,
                  CellObstacles obstacles);

  void Step(double t, const std::vector<OperatorEstimate>& persons, double dt, EventSink* events) override;
  const Vector& sigma_r() const override { return sigma_r_; }
  const Vector& sigma_r_dot() const override { return sigma_r_dot_; }
  const Vector& sigma_r_ddot() const override { return sigma_r_ddot_; }
  const SafetyStatus& status() const override { return status_; }
  double f_min() const override { return params_.f_min; }

  const FormationEnvelope& envelope() const { return motion_.envelope(); }
  const Vector2& offset() const { return dp_; }
  // The formation's pose at path parameter s with plan offset dp (the leader's own model).
  FormationPose PoseAt(double s, const Vector2& dp) const { return motion_.PoseAt(s, dp); }
  // The person's disc from her estimate (the body radius, inflated by sigma_k std and z_d_min).
  PersonDisc DiscOf(const OperatorEstimate& op) const;
  // lambda: the largest envelope speed per unit rate over path parameters [s0, s1].
  double SpeedBound(double s0, double s1) const { return motion_.SpeedBound(s0, s1); }

  // The rule for one person at the reference (s, dp) and path rate s_dot.
  struct PersonRule {
    double distance = 0.0, required = 0.0, margin = 0.0, rate_cap = 0.0, v_h = 0.0, t_r = 0.0;
    EnvelopeProximity proximity;
  };
  PersonRule RuleFor(const OperatorEstimate& op, double t, double s, const Vector2& dp, double s_dot) const;

 private:
  // This tick's rule over every known person (Step's first part).
  struct TickRule {
    double margin = 0.0, rate_cap = 0.0;  // the least margin and rate cap at the current path rate
    double stop_margin = 0.0;             // the least margin at the standstill braking reaches
    int binding = -1;                     // the person (roster index) with the least margin, -1 none
    PersonRule bind_rule;
  };
  TickRule EvaluateRule(const std::vector<OperatorEstimate>& persons, double t, double s_f) const;
  // The mode for this tick from the rule (events at each transition).
  void NextMode(const TickRule& rule, bool lost, double t, double s_n_dot, const std::vector<int>& index_of,
                EventSink* events);
  // On the path, scaling: the path acceleration the rule and the limits allow.
  double ScalingStep(const TickRule& rule, bool lost, double t, double s_n, double s_n_dot, double dt,
                     EventSink* events);
  // Off the path: the path brakes, the offset evades or returns; writes its acceleration and the release check's worst margin.
  double AvoidanceStep(const std::vector<OperatorEstimate>& persons, bool lost, double t, double dt, Vector2* dp_ddot,
                       double* release_worst, EventSink* events);
  void WriteStatus(const TickRule& rule, const std::vector<OperatorEstimate>& persons, const std::vector<int>& index_of,
                   bool lost, double s_n_dot, double s_r_ddot, const Vector2& dp_ddot, double release_worst);
  void Transition(SafetyMode to, double t, const std::string& cause, EventSink* events);
  Vector2 ProjectOnBarriers(const Vector2& v_next, double dt);
  bool ReleaseCheck(const std::vector<OperatorEstimate>& persons, double t, double* worst) const;

  const LoadTransportPath& path_;
  SafetyLayerParams params_;
  ProtectiveParams pp_;
  FormationMotion motion_;
  CellObstacles obstacles_;
  double dt_ = 0.0;  // the current step (the rule's cap holds one step ahead)

  SafetyMode mode_ = SafetyMode::kNominal;
  bool lost_ = false, violated_ = false, released_ = false;
  double release_since_ = -1.0;
  PersonRoster roster_;  // this tick's persons: valid, or the last valid estimate of a lost one
  double s_r_ = 0.0, s_r_dot_ = 0.0;
  Vector2 dp_ = Vector2::Zero(), dp_dot_ = Vector2::Zero();
  Vector3 p_rs_ = Vector3::Zero();
  PathSample sample_;
  Vector sigma_r_, sigma_r_dot_, sigma_r_ddot_;
  SafetyStatus status_;
  mutable std::vector<PlanCapsule> posed_;
};

}  // namespace safecell::control
