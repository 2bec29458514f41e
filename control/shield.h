#pragma once
// The shield (`safety.method: shield`): verify, then act (SaRA's scheme,
// for the whole formation). Every control tick the leader checks the step
// it intends to take, followed by its failsafe, against each person's
// reachable occupancy over the failsafe's horizon, in time intervals:
//   the step      one tick with path acceleration a from (s_r, s_r_dot);
//   the failsafe  from the state after the step, the path rate ramps
//                 linearly to zero over T = max(s_r_dot / stop_decel,
//                 stop_time_min), and every robot's joint velocities ramp
//                 to zero over the same T (control/safe_stop.h);
//   the formation the declared envelope (control/formation_envelope.h)
//                 posed along the path over each interval, grown by how far
//                 any of its points can move within the interval;
//   each person   her plan disc: reach_radius, her estimate's uncertainty
//                 (sigma_k std, at least z_d_min) and C, grown by how far
//                 she can close (control/human_reach.h) from the time her
//                 estimate refers to, plus t_reaction, to the interval's end.
// A step verifies when every interval keeps the envelope outside every
// person's disc. The shield takes the path acceleration it wants (the
// recovery towards the nominal timing) when that verifies with its gentle
// braking (the same ramp at brake_accel) verifying too, by reserve_margin;
// else the largest such one down to -brake_accel; once that reserve is
// spent, -brake_accel while the step still verifies: it slows along the
// path before it needs the failsafe (no stop-and-go as it creeps up on a
// person who stays). When no step verifies, or it has braked below
// crawl_rate, it executes the failsafe verified on the previous tick
// (FAILSAFE), which runs to a standstill the robots hold (STANDSTILL) until
// the step from rest verifies with resume_margin for resume_hold seconds;
// then it resumes (SCALING, catching up the delay). A lost person: her last
// estimate stands in, its age growing, so her disc grows until no step
// verifies. Guarantee and assumptions: docs/SHIELD.md.

#include <limits>
#include <vector>

#include "control/catch_up_profile.h"
#include "control/formation_motion.h"
#include "control/person_roster.h"
#include "control/safe_stop.h"
#include "control/safety_governor.h"
#include "control/safety_layer.h"
#include "control/shield_params.h"

namespace safecell::control {

class Shield final : public SafetyGovernor {
 public:
  // `joints`: what the robots' joints allow the catch-up (empty: no joint rule).
  Shield(const LoadTransportPath& path, const SafetyLayerParams& params, FormationEnvelope envelope,
         const JointRateUse& joints = {});

  void Step(double t, const std::vector<OperatorEstimate>& persons, double dt, EventSink* events) override;
  const Vector& sigma_r() const override { return sigma_r_; }
  const Vector& sigma_r_dot() const override { return sigma_r_dot_; }
  const Vector& sigma_r_ddot() const override { return sigma_r_ddot_; }
  const SafetyStatus& status() const override { return status_; }
  double f_min() const override { return params_.f_min; }
  const StopCommand& stop() const override { return stop_; }

  const FormationMotion& motion() const { return motion_; }
  const CatchUpProfile& catch_up() const { return catch_up_; }
  const ShieldParams& params() const { return sp_; }
  // T: the failsafe's duration from path rate s_dot (its ramp at
  // `decel`, 1/s^2: stop_decel for the failsafe itself).
  double StopTime(double s_dot) const { return StopTime(s_dot, sp_.stop_decel); }
  double StopTime(double s_dot, double decel) const;

  // One person as the shield sees her this tick: her disc's centre and
  // radius at the estimate's time, how long ago that was plus t_reaction,
  // and her measured plan speed.
  struct Reach {
    Vector2 p = Vector2::Zero();
    double radius = 0.0;  // m: reach_radius + uncertainty + C
    double age = 0.0;     // s: t - t_capture + t_reaction
    double speed = 0.0;   // m/s
  };
  Reach ReachOf(const OperatorEstimate& op, double t) const;
  // How far she can close in `tau` seconds from her estimate.
  double Closing(const Reach& h, double tau) const;

  // The verification of one step: the smallest slack (m) over the step and
  // its failsafe's intervals and every person (+inf with nobody); >= 0
  // verifies. `binding` receives the index into `reach` of the person with
  // the smallest slack.
  // `decel` is the failsafe's ramp (stop_decel; brake_accel for the gentle
  // braking the shield prefers to keep in reserve).
  double Verify(const std::vector<Reach>& reach, double s, double s_dot, double a, double dt, int* binding) const {
    return Verify(reach, s, s_dot, a, dt, sp_.stop_decel, binding);
  }
  double Verify(const std::vector<Reach>& reach, double s, double s_dot, double a, double dt, double decel,
                int* binding) const;

 private:
  double SlackAt(const std::vector<Reach>& reach, double sa, double sb, double tau_end, int* binding) const;
  // The path acceleration the shield takes on the path this tick: the one
  // it wants (towards the nominal timing) when it verifies with its gentle
  // braking in reserve; else the largest down to `lo` that does; else `lo`
  // while it verifies at all; a = +inf when nothing verifies.
  struct Choice {
    double a = 0.0;
    double slack = std::numeric_limits<double>::infinity();  // m, the taken step's (its failsafe's)
    int binding = -1;
    double slack_lo = -std::numeric_limits<double>::infinity();  // m, braking at lo (for the event)
  };
  Choice ChooseStep(double wanted, double lo, double dt) const;
  void Transition(SafetyMode to, double t, const std::string& cause, EventSink* events);

  SafetyLayerParams params_;
  ShieldParams sp_;
  FormationMotion motion_;
  CatchUpProfile catch_up_;

  SafetyMode mode_ = SafetyMode::kNominal;
  bool lost_ = false;
  double s_r_ = 0.0, s_r_dot_ = 0.0;
  double stop_decel_now_ = 0.0;  // 1/s^2 of the failsafe in progress
  double resume_since_ = -1.0;
  StopCommand stop_;
  PersonRoster roster_;
  std::vector<Reach> reach_;  // reach_[k] is roster_.known()[k]
  PathSample sample_;
  Vector sigma_r_, sigma_r_dot_, sigma_r_ddot_;
  SafetyStatus status_;
  mutable std::vector<PlanCapsule> posed_;
};

}  // namespace safecell::control
