#include "control/shield.h"
#include "control/format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace safecell::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();


// The plan distance from the posed envelope's surface to the point p.
double DistanceTo(const std::vector<PlanCapsule>& posed, const Vector2& p) {
  double d = kInf;
  for (const PlanCapsule& c : posed) d = std::min(d, CapsuleToDisc(c, p, 0.0).distance);
  return d;
}

}  // namespace

Shield::Shield(const LoadTransportPath& path, const SafetyLayerParams& params, FormationEnvelope envelope,
               const JointRateUse& joints)
    : params_(params),
      sp_(params.shield),
      motion_(path, std::move(envelope)),
      catch_up_(path, params.shield.catch_up, joints) {
  if (!(sp_.stop_decel > 0.0) || !(sp_.stop_time_min > 0.0) || !(sp_.brake_accel > 0.0) || !(sp_.interval > 0.0)) {
    throw std::invalid_argument("Shield: stop_decel, stop_time_min, brake_accel and interval must be > 0");
  }
  const int m = path.dim();
  sigma_r_dot_.setZero(m);
  sigma_r_ddot_.setZero(m);
  path.SampleAt(0.0, &sample_);
  sigma_r_ = sample_.sigma;
}

double Shield::StopTime(double s_dot, double decel) const { return std::max(s_dot / decel, sp_.stop_time_min); }

Shield::Reach Shield::ReachOf(const OperatorEstimate& op, double t) const {
  Reach h;
  h.p = op.p_WO.head<2>();
  // Z_d as the verdict takes it (control/operator_estimate.h).
  h.radius = sp_.reach_radius + SensingUncertainty(op, sp_.sigma_k, sp_.z_d_min) + sp_.intrusion;
  h.age = std::max(0.0, t - op.t_capture) + sp_.t_reaction;
  h.speed = op.v_WO.head<2>().norm();
  if (!op.v_WO.allFinite()) h.speed = kInf;
  return h;
}

double Shield::Closing(const Reach& h, double tau) const { return ApproachDistance(sp_.reach, tau, h.speed); }

double Shield::SlackAt(const std::vector<Reach>& reach, double sa, double sb, double tau_end, int* binding) const {
  // The envelope posed at the interval's middle, grown by half the path any
  // of its points travels over the interval: it covers the swept set.
  motion_.envelope().Pose(motion_.PoseAt(0.5 * (sa + sb), Vector2::Zero()), &posed_);
  const double grow = motion_.SpeedBound(sa, sb) * (sb - sa) * 0.5;
  double slack = kInf;
  for (size_t k = 0; k < reach.size(); ++k) {
    const Reach& h = reach[k];
    const double s_k = DistanceTo(posed_, h.p) - grow - h.radius - Closing(h, h.age + tau_end);
    if (s_k < slack) {
      slack = s_k;
      *binding = static_cast<int>(k);
    }
  }
  return slack;
}

double Shield::Verify(const std::vector<Reach>& reach, double s, double s_dot, double a, double dt, double decel,
                      int* binding) const {
  *binding = -1;
  if (reach.empty()) return kInf;
  const double s_f = motion_.path().final_s();
  const double v1 = std::max(0.0, s_dot + a * dt);
  const double s1 = std::min(s_f, s + v1 * dt);
  const double T = StopTime(v1, decel);
  auto s_at = [&](double tau) { return std::min(s_f, s1 + v1 * (tau - tau * tau / (2.0 * T))); };
  // The whole horizon as one interval first: a lower bound on every
  // interval's slack; when it is large enough, it is the answer.
  const double whole = SlackAt(reach, s, s_at(T), dt + T, binding);
  if (whole >= sp_.resume_margin) return whole;
  double slack = SlackAt(reach, s, s1, dt, binding);
  const int K = std::max(1, static_cast<int>(std::ceil(T / sp_.interval - 1e-9)));
  double sa = s1;
  for (int k = 1; k <= K; ++k) {
    const double tau = T * k / K;
    const double sb = s_at(tau);
    int b = -1;
    const double sk = SlackAt(reach, sa, sb, dt + tau, &b);
    if (sk < slack) {
      slack = sk;
      *binding = b;
    }
    sa = sb;
  }
  return slack;
}

Shield::Choice Shield::ChooseStep(double wanted, double lo, double dt) const {
  // A step is taken when it verifies with the failsafe; preferred when its
  // gentle braking verifies too (slack: the failsafe's).
  auto verifies = [&](double acc, bool gentle, double* out_slack, int* out_binding) {
    *out_slack = Verify(reach_, s_r_, s_r_dot_, acc, dt, out_binding);
    if (*out_slack < 0.0 || !gentle) return *out_slack >= 0.0;
    int b = -1;
    return Verify(reach_, s_r_, s_r_dot_, acc, dt, sp_.brake_accel, &b) >= sp_.reserve_margin;
  };
  // The largest acceleration in [lo, hi] that verifies (lo does), by bisection.
  auto largest = [&](double lo_a, double hi_a, bool gentle, Choice* out) {
    for (int it = 0; it < 8; ++it) {
      const double mid = 0.5 * (lo_a + hi_a);
      double sm = 0.0;
      int b = -1;
      if (verifies(mid, gentle, &sm, &b)) {
        lo_a = mid;
        out->slack = sm;
        out->binding = b;
      } else {
        hi_a = mid;
      }
    }
    out->a = lo_a;
  };
  Choice c;
  if (verifies(wanted, true, &c.slack, &c.binding)) {
    c.a = wanted;
  } else if (lo < wanted && verifies(lo, true, &c.slack_lo, &c.binding)) {
    c.slack = c.slack_lo;
    largest(lo, wanted, true, &c);
  } else if (lo < wanted && verifies(lo, false, &c.slack_lo, &c.binding)) {
    // The reserve is spent: brake as hard as scaling may, while that verifies.
    c.slack = c.slack_lo;
    c.a = lo;
  } else if (lo >= wanted && verifies(wanted, false, &c.slack, &c.binding)) {
    c.a = wanted;
  } else {
    c.a = kInf;  // nothing verifies
  }
  return c;
}

void Shield::Transition(SafetyMode to, double t, const std::string& cause, EventSink* events) {
  if (events) events->Emit(t, EventKind::kTransition, std::string(ToString(mode_)) + "->" + ToString(to) + ": " + cause);
  mode_ = to;
}

void Shield::Step(double t, const std::vector<OperatorEstimate>& persons_in, double dt, EventSink* events) {
  const bool lost = roster_.Update(persons_in);
  if (lost != lost_ && events) {
    events->Emit(t, lost ? EventKind::kOperatorLost : EventKind::kOperatorFound,
                 lost ? "a person has no valid estimate: her last one stands in, ageing"
                      : "every person's estimate valid again");
  }
  lost_ = lost;
  reach_.clear();
  for (const OperatorEstimate& op : roster_.known()) reach_.push_back(ReachOf(op, t));

  const LoadTransportPath& path = motion_.path();
  const double s_f = path.final_s();
  const NominalTiming nominal = BeginTick(t, path, &sample_, &status_);
  const double s_n = nominal.s;
  const double s_n_dot = nominal.s_dot;
  FollowNominal(mode_, nominal, &s_r_, &s_r_dot_);
  // A committed failsafe ends at its standstill.
  if (mode_ == SafetyMode::kFailsafe && t - stop_.t0 >= stop_.duration - 1e-9) {
    s_r_dot_ = 0.0;
    Transition(SafetyMode::kStandstill, t, Fmt("the failsafe's %.3f s ramp is over: holding at s_r = %.3f s",
                                               stop_.duration, s_r_), events);
    resume_since_ = -1.0;
  }

  // The catch-up's rate bound where this step ends (control/catch_up_profile.h).
  const PathConstraints pc{s_f, catch_up_.RateCap(s_r_ + dt * s_r_dot_), sp_.catch_up.accel, params_.max_path_accel};
  const DsBounds hard = CalcHardConstraintBounds(pc, s_r_, s_r_dot_, dt);
  const double catch_up = CalcCatchUpBound(pc, s_r_dot_, dt);
  const double ds = s_r_ - s_n, ds_dot = s_r_dot_ - s_n_dot;
  // The step the shield wants: back towards the nominal timing.
  const double wanted =
      std::clamp(-params_.k_d * ds_dot - params_.k_p * ds, hard.lo, std::min(hard.hi, std::max(catch_up, hard.lo)));
  double a = 0.0;
  double slack = kInf;
  int binding = -1;
  if (mode_ == SafetyMode::kNominal || mode_ == SafetyMode::kScaling) {
    const double lo = std::max(hard.lo, -sp_.brake_accel);
    const Choice choice = ChooseStep(wanted, lo, dt);
    a = choice.a;
    slack = choice.slack;
    binding = choice.binding;
    const double slack_lo = choice.slack_lo;
    // Nothing verifies, or the shield brakes to a crawl: the failsafe
    // verified on the previous tick, to a standstill the robots hold (no
    // creeping up on her at a vanishing rate).
    const bool crawl = a < wanted && a < 0.0 && s_r_dot_ + a * dt < sp_.crawl_rate;
    if (a == kInf || crawl) {
      stop_.active = true;
      ++stop_.id;
      stop_.t0 = t;
      stop_.duration = StopTime(s_r_dot_);
      stop_decel_now_ = s_r_dot_ / stop_.duration;
      slack = SafetyStatus::kUnknown;
      binding = -1;
      Transition(SafetyMode::kFailsafe, t,
                 crawl ? Fmt("braking to a crawl (s_r_dot = %.3f < crawl_rate %.3f): failsafe, every robot stops in "
                             "%.3f s",
                             s_r_dot_, sp_.crawl_rate, stop_.duration)
                       : Fmt("no step verifies (slack %.3f m braking at %.3f 1/s^2): failsafe, every robot stops in "
                             "%.3f s (s_r_dot = %.3f)",
                             slack_lo, lo, stop_.duration, s_r_dot_),
                 events);
      a = 0.0;
    }
    if (mode_ == SafetyMode::kNominal && a != wanted) {
      Transition(SafetyMode::kScaling, t,
                 Fmt("the nominal step does not verify with its braking in reserve: %.3f 1/s^2 does", a), events);
    }
    if (mode_ == SafetyMode::kScaling && a == wanted && std::abs(ds) <= params_.ds_return_tol &&
        std::abs(ds_dot) <= params_.ds_return_tol) {
      Transition(SafetyMode::kNominal, t, Fmt("Ds = %.2e s, Ds_dot = %.2e back to zero", ds, ds_dot), events);
    }
  }
  if (mode_ == SafetyMode::kFailsafe) {
    a = s_r_dot_ > 0.0 ? std::max(-stop_decel_now_, -s_r_dot_ / dt) : 0.0;
  } else if (mode_ == SafetyMode::kStandstill) {
    a = 0.0;
    s_r_dot_ = 0.0;
    // Held in a dwell, the path's timing runs on through it (at the nominal
    // rate, to the dwell's end): the reference does not move there, so no
    // robot does, and she finds the task that much further on when she goes.
    s_r_ = std::min(path.DwellEnd(s_r_), s_r_ + dt);
    // Resume once the step from rest verifies with resume_margin for resume_hold.
    const double resume = std::clamp(-params_.k_p * ds, 0.0, std::min(hard.hi, std::max(catch_up, 0.0)));
    slack = Verify(reach_, s_r_, 0.0, resume, dt, &binding);
    status_.release_margin = slack - sp_.resume_margin;
    if (!lost && slack >= sp_.resume_margin && s_r_ < s_f) {
      if (resume_since_ < 0.0) resume_since_ = t;
      if (t - resume_since_ >= sp_.resume_hold) {
        stop_.active = false;
        a = resume;
        Transition(SafetyMode::kScaling, t,
                   Fmt("the step from rest verifies with %.3f m >= resume_margin for %.2f s: resuming", slack,
                       sp_.resume_hold),
                   events);
      }
    } else {
      resume_since_ = -1.0;
    }
  }

  // The reference: the path at s_r.
  path.SampleAt(s_r_, &sample_);
  ReferenceOnPath(sample_, s_r_dot_, a, &sigma_r_, &sigma_r_dot_, &sigma_r_ddot_);
  status_.SetOnPath(mode_, s_r_, s_r_dot_, a, s_n_dot);
  status_.p_r = sigma_r_.head<3>();
  status_.f_r.setZero();
  if (binding >= 0) {
    const Reach& h = reach_[static_cast<size_t>(binding)];
    motion_.envelope().Pose(motion_.PoseAt(s_r_, Vector2::Zero()), &posed_);
    status_.sep_distance = DistanceTo(posed_, h.p) - (h.radius - sp_.intrusion);  // envelope to her inflated disc
    status_.sep_margin = slack;
    status_.sep_required = status_.sep_distance - slack;
    status_.sep_uncertainty = h.radius - sp_.intrusion - sp_.reach_radius;
    status_.binding_person = roster_.index()[static_cast<size_t>(binding)];
    SetComparisonF(params_.f, sigma_r_, sigma_r_dot_, sigma_r_ddot_, roster_.known()[static_cast<size_t>(binding)],
                   &status_);
  } else {
    status_.f = status_.d = status_.d_dot = status_.d_ddot = SafetyStatus::kUnknown;
  }
  status_.A1 = status_.A2 = status_.bound_lo = status_.bound_hi = SafetyStatus::kUnknown;
  // It acts only on verified steps and on the failsafe verified before.
  status_.believes_safe = true;

  // Advance (semi-implicit Euler, as the constraints assume).
  s_r_dot_ = std::max(0.0, s_r_dot_ + dt * a);
  s_r_ = std::min(s_f, s_r_ + dt * s_r_dot_);
}

}  // namespace safecell::control
