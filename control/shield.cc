#include "control/shield.h"
#include "control/format.h"

#include <Eigen/Eigenvalues>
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

Vector2 ClampNorm(const Vector2& v, double limit) {
  const double n = v.norm();
  return n > limit ? Vector2(v * (limit / n)) : v;
}

// Below this offset speed (m/s) an evasion is not under way: braking the
// path to a crawl then ends in the failsafe, as without evasion.
constexpr double kEvasionCrawl = 0.05;

// m: how much nearer an obstacle than the evasion's own rule the way back to
// the path and the step from rest may go (a state verified on the move is
// never stuck off the path by the path's own motion since: under 1 cm).
constexpr double kBackTolerance = 0.01;

}  // namespace

Shield::Shield(const LoadTransportPath& path, const SafetyLayerParams& params, FormationEnvelope envelope,
               const CellObstacles& obstacles)
    : params_(params), sp_(params.shield), motion_(path, std::move(envelope)), obstacles_(obstacles) {
  if (!(sp_.stop_decel > 0.0) || !(sp_.stop_time_min > 0.0) || !(sp_.brake_accel > 0.0) || !(sp_.interval > 0.0)) {
    throw std::invalid_argument("Shield: stop_decel, stop_time_min, brake_accel and interval must be > 0");
  }
  if (sp_.evade) {
    if (!(sp_.evade_decel > 0.0) || !(sp_.evade_zone > 0.0) || !(sp_.response_time > 0.0)) {
      throw std::invalid_argument("Shield: evade_decel, evade_zone and response_time must be > 0");
    }
    room_ = EvasionRoom(path, sp_.max_offset, sp_.room_slope);
  }
  const int m = path.dim();
  sigma_r_dot_.setZero(m);
  sigma_r_ddot_.setZero(m);
  path.SampleAt(0.0, &sample_);
  sigma_r_ = sample_.sigma;
}

double Shield::StopTime(double s_dot, double u, double decel) const {
  const double t_path = s_dot / decel;
  const double t_offset = u > 0.0 ? u / (sp_.evade_decel * decel / sp_.stop_decel) : 0.0;
  return std::max({t_path, t_offset, sp_.stop_time_min});
}

Shield::Reach Shield::ReachOf(const OperatorEstimate& op, double t) const {
  Reach h;
  h.p = op.p_WO.head<2>();
  const Eigen::Matrix2d cov = op.position_cov.topLeftCorner<2, 2>();
  const double var = cov.allFinite() ? std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(
                                                         cov, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff())
                                     : kInf;
  h.radius = sp_.reach_radius + std::max(sp_.z_d_min, sp_.sigma_k * std::sqrt(var)) + sp_.intrusion;
  h.age = std::max(0.0, t - op.t_capture) + sp_.t_reaction;
  h.speed = op.v_WO.head<2>().norm();
  if (!op.v_WO.allFinite()) h.speed = kInf;
  return h;
}

double Shield::Closing(const Reach& h, double tau) const { return ApproachDistance(sp_.reach, tau, h.speed); }

bool Shield::OffObstacles(double s, const Vector2& e_a, const Vector2& e_b, double w_change, double path_half,
                          double tolerance) const {
  // Each part of the offset formation against each obstacle (a column from
  // its base up, so that what rests on a station counts too), while the
  // offset runs from e_a to e_b: no nearer than min(obstacle_clearance, the
  // same part's distance on the path at s, and its motion over the
  // interval, path_half), less `tolerance`. The distance of a convex part to
  // a convex box is convex in the part's translation, so over the segment it
  // is at least its value at e_a plus its slope (the normal) times the
  // segment, when that is negative; w_change bounds what the change of w
  // along the interval adds. A state at the limit may so move away from the
  // obstacle, never nearer.
  motion_.envelope().Pose(motion_.PoseAt(s, Vector2::Zero()), &posed_path_);
  motion_.envelope().Pose(motion_.PoseAt(s, e_a), &posed_offset_);
  const Vector2 de = e_b - e_a;
  const double reach_e = std::max(e_a.norm(), e_b.norm()) + w_change;
  for (size_t j = 0; j < posed_path_.size(); ++j) {
    for (const PlanBox& box : obstacles_.boxes) {
      if (posed_path_[j].z_hi < box.z_lo) continue;
      const double on_path = CapsuleToBox(posed_path_[j], box).distance;
      const double keep = std::min(sp_.obstacle_clearance, on_path + path_half) - tolerance;
      // Moving a part by |e| changes its distance by at most |e|.
      if (on_path - reach_e >= keep) continue;
      const PlanDistance d = CapsuleToBox(posed_offset_[j], box);
      // The way back and the step from rest (tolerance > 0): never nearer
      // than it is now, whatever the rule says (so they cannot stick).
      const double floor = tolerance > 0.0 ? std::min(keep, d.distance) : keep;
      if (d.distance + std::min(0.0, d.normal.dot(de)) - w_change < floor) {
        return false;
      }
    }
  }
  return true;
}

double Shield::SlackAt(const std::vector<Reach>& reach, double sa, double sb, const Vector2& dpa, const Vector2& dpb,
                       double tau_end, double obstacle_tolerance, int* binding) const {
  // The envelope posed at the interval's middle, grown by half the path any
  // of its points travels over the interval: it covers the swept set. Off
  // the path, the offset w(s) dp moves every point alike: by at most
  // |dpb - dpa| / 2 from the middle offset, and by |dp| |w'| (sb - sa) / 2
  // as w changes along the path (dp runs along the segment [dpa, dpb]).
  const double sm = 0.5 * (sa + sb);
  const bool on_path = dpa.isZero() && dpb.isZero();
  const Vector2 e = on_path ? Vector2::Zero() : Vector2(room_.W(sm) * 0.5 * (dpa + dpb));
  motion_.envelope().Pose(motion_.PoseAt(sm, e), &posed_);
  double grow = motion_.SpeedBound(sa, sb) * (sb - sa) * 0.5;
  if (!on_path) {
    const double w_change = std::max(dpa.norm(), dpb.norm()) * room_.slope() * (sb - sa);
    const double w = room_.W(sm);
    if (!OffObstacles(sm, w * dpa, w * dpb, w_change, grow, obstacle_tolerance)) return -kInf;
    grow += 0.5 * ((dpb - dpa).norm() + w_change);
  }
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
                      const Offset& offset, int* binding) const {
  *binding = -1;
  const Vector2 u1 = offset.u + dt * offset.b;
  // Nobody to verify against: a step on the path is free; one off it still
  // keeps off the obstacles.
  if (reach.empty() && offset.dp.isZero() && u1.isZero()) return kInf;
  const double s_f = motion_.path().final_s();
  const double v1 = std::max(0.0, s_dot + a * dt);
  const double s1 = std::min(s_f, s + v1 * dt);
  const Vector2 dp1 = offset.dp + dt * u1;
  const double T = StopTime(v1, u1.norm(), decel);
  auto s_at = [&](double tau) { return std::min(s_f, s1 + v1 * (tau - tau * tau / (2.0 * T))); };
  // The offset brakes along u1 over the same T: dp runs along one segment.
  auto dp_at = [&](double tau) { return Vector2(dp1 + u1 * (tau - tau * tau / (2.0 * T))); };
  if (!offset.dp.isZero() || !u1.isZero()) {
    // The room's premise, |dp| <= max_offset, over the whole horizon (|dp|
    // is convex along the segment: its ends bound it).
    const double r = room_.max_offset() + 1e-12;
    if (dp1.norm() > r || dp_at(T).norm() > r) return -kInf;
  }
  // The whole horizon as one interval first: a lower bound on every
  // interval's slack; when it is large enough, it is the answer.
  const double tol = offset.obstacle_tolerance;
  const double whole = SlackAt(reach, s, s_at(T), offset.dp, dp_at(T), dt + T, tol, binding);
  if (whole >= sp_.resume_margin) return whole;
  double slack = SlackAt(reach, s, s1, offset.dp, dp1, dt, tol, binding);
  const int K = std::max(1, static_cast<int>(std::ceil(T / sp_.interval - 1e-9)));
  double sa = s1;
  Vector2 dpa = dp1;
  for (int k = 1; k <= K; ++k) {
    const double tau = T * k / K;
    const double sb = s_at(tau);
    const Vector2 dpb = dp_at(tau);
    int b = -1;
    const double sk = SlackAt(reach, sa, sb, dpa, dpb, dt + tau, tol, &b);
    if (sk < slack) {
      slack = sk;
      *binding = b;
    }
    sa = sb;
    dpa = dpb;
  }
  return slack;
}

Shield::Choice Shield::ChooseStep(double wanted, double lo, double dt, const Vector2& b_offset,
                                  double obstacle_tolerance) const {
  // A step is taken when it verifies with the failsafe; preferred when its
  // gentle braking verifies too (slack: the failsafe's).
  const Offset offset{dp_, u_, b_offset, obstacle_tolerance};
  auto verifies = [&](double acc, bool gentle, double* out_slack, int* out_binding) {
    *out_slack = Verify(reach_, s_r_, s_r_dot_, acc, dt, sp_.stop_decel, offset, out_binding);
    if (*out_slack < 0.0 || !gentle) return *out_slack >= 0.0;
    int b = -1;
    return Verify(reach_, s_r_, s_r_dot_, acc, dt, sp_.brake_accel, offset, &b) >= sp_.reserve_margin;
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

Vector2 Shield::ReturnAccel() const {
  const Vector2 u_want = ClampNorm(-sp_.return_gain * dp_, sp_.return_speed);
  return ClampNorm((u_want - u_) / sp_.response_time, sp_.evade_accel);
}

Vector2 Shield::WantedOffsetAccel() const {
  if (!sp_.evade) return Vector2::Zero();
  // How hard it evades: by the last step's slack, in [0, 1]; and only
  // where the path leaves it room (near a station, the offset would not
  // move the formation and the return can start at once).
  const double w_here = room_.W(s_r_);
  double g = reach_.empty() || w_here < 1e-3
                 ? 0.0
                 : std::clamp((sp_.evade_zone - last_slack_) / sp_.evade_zone, 0.0, 1.0);
  Vector2 away = Vector2::Zero();
  if (g > 0.0) {
    // Away from the person whose disc is nearest to the formation: along
    // the normal from her towards its nearest part.
    motion_.envelope().Pose(motion_.PoseAt(s_r_, w_here * dp_), &posed_);
    double least = kInf;
    for (const Reach& h : reach_) {
      for (const PlanCapsule& c : posed_) {
        const PlanDistance d = CapsuleToDisc(c, h.p, 0.0);
        const double gap = d.distance - h.radius - Closing(h, h.age);
        if (gap < least) {
          least = gap;
          away = d.normal;
        }
      }
    }
    if (!away.allFinite() || away.isZero()) g = 0.0;
  }
  Vector2 u_want = g * sp_.evade_speed * away + (1.0 - g) * ClampNorm(-sp_.return_gain * dp_, sp_.return_speed);
  // No further out near the largest offset (the last quarter of it).
  const double r = dp_.norm();
  if (r > 0.0) {
    const Vector2 radial = dp_ / r;
    const double out = u_want.dot(radial);
    const double room = std::clamp((sp_.max_offset - r) / (0.25 * sp_.max_offset), 0.0, 1.0);
    if (out > 0.0) u_want -= (1.0 - room) * out * radial;
  }
  return ClampNorm((u_want - u_) / sp_.response_time, sp_.evade_accel);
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
    u_.setZero();
    Transition(SafetyMode::kStandstill, t, Fmt("the failsafe's %.3f s ramp is over: holding at s_r = %.3f s",
                                               stop_.duration, s_r_), events);
    resume_since_ = -1.0;
  }

  const PathConstraints pc{s_f, params_.max_rate, params_.max_accel, params_.max_path_accel};
  const DsBounds hard = CalcHardConstraintBounds(pc, s_r_, s_r_dot_, dt);
  const double catch_up = CalcCatchUpBound(pc, s_r_dot_, dt);
  const double ds = s_r_ - s_n, ds_dot = s_r_dot_ - s_n_dot;
  // The step the shield wants: back towards the nominal timing.
  const double wanted =
      std::clamp(-params_.k_d * ds_dot - params_.k_p * ds, hard.lo, std::min(hard.hi, std::max(catch_up, hard.lo)));
  double a = 0.0;
  Vector2 b = Vector2::Zero();  // the offset rate's acceleration
  double slack = kInf;
  int binding = -1;
  const bool moving = mode_ == SafetyMode::kNominal || mode_ == SafetyMode::kScaling || mode_ == SafetyMode::kAvoidance;
  if (moving) {
    const double lo = std::max(hard.lo, -sp_.brake_accel);
    b = WantedOffsetAccel();
    Choice choice = ChooseStep(wanted, lo, dt, b);
    if (choice.a == kInf && sp_.evade) {
      // The evasion it wants does not verify: heading back to the path, or
      // the offset's own braking, may.
      const Vector2 others[2] = {ReturnAccel(), ClampNorm(-u_ / dt, sp_.evade_accel)};
      for (int k = 0; k < 2 && choice.a == kInf; ++k) {
        if (k == 1 && (others[1] - others[0]).norm() <= 1e-12) continue;
        const Choice alt = ChooseStep(wanted, lo, dt, others[k], kBackTolerance);
        if (alt.a != kInf) {
          choice = alt;
          b = others[k];
        }
      }
    }
    a = choice.a;
    slack = choice.slack;
    binding = choice.binding;
    const double slack_lo = choice.slack_lo;
    // Nothing verifies, or the shield brakes to a crawl on the path: the
    // failsafe verified on the previous tick, to a standstill the robots
    // hold (no creeping up on her at a vanishing rate). Off the path it
    // stops only when nothing verifies: the offset may have to come back
    // before the path can go on.
    const bool crawl = a < wanted && a < 0.0 && s_r_dot_ + a * dt < sp_.crawl_rate && dp_.isZero() &&
                       (u_ + dt * b).norm() < kEvasionCrawl;
    if (a == kInf || crawl) {
      stop_.active = true;
      ++stop_.id;
      stop_.t0 = t;
      stop_.duration = StopTime(s_r_dot_, u_.norm());
      stop_decel_now_ = s_r_dot_ / stop_.duration;
      offset_decel_now_ = u_ / stop_.duration;
      slack = SafetyStatus::kUnknown;
      binding = -1;
      Transition(SafetyMode::kFailsafe, t,
                 crawl ? Fmt("braking to a crawl (s_r_dot = %.3f < crawl_rate %.3f): failsafe, every robot stops in "
                             "%.3f s",
                             s_r_dot_, sp_.crawl_rate, stop_.duration)
                       : Fmt("no step verifies (slack %.3f m braking at %.3f 1/s^2): failsafe, every robot stops in "
                             "%.3f s (s_r_dot = %.3f%s)",
                             slack_lo, lo, stop_.duration, s_r_dot_,
                             dp_.isZero() && u_.isZero() ? "" : Fmt(", offset speed %.3f m/s", u_.norm()).c_str()),
                 events);
      a = 0.0;
      b.setZero();
    }
    if (mode_ == SafetyMode::kNominal && a != wanted) {
      Transition(SafetyMode::kScaling, t,
                 Fmt("the nominal step does not verify with its braking in reserve: %.3f 1/s^2 does", a), events);
    }
    if (mode_ == SafetyMode::kScaling && a == wanted && std::abs(ds) <= params_.ds_return_tol &&
        std::abs(ds_dot) <= params_.ds_return_tol) {
      Transition(SafetyMode::kNominal, t, Fmt("Ds = %.2e s, Ds_dot = %.2e back to zero", ds, ds_dot), events);
    }
    // Off the path and back.
    if ((mode_ == SafetyMode::kNominal || mode_ == SafetyMode::kScaling) && !b.isZero()) {
      Transition(SafetyMode::kAvoidance, t,
                 Fmt("the evasion step verifies with its failsafe (slack %.3f m): the formation leaves its path", slack),
                 events);
    } else if (mode_ == SafetyMode::kAvoidance && last_slack_ >= sp_.evade_zone && dp_.norm() <= sp_.return_tol &&
               (u_ + dt * b).norm() <= sp_.return_tol) {
      dp_.setZero();
      u_.setZero();
      b.setZero();
      Transition(SafetyMode::kScaling, t, Fmt("the offset is back on the path at s_r = %.3f s", s_r_), events);
    }
  }
  if (mode_ == SafetyMode::kFailsafe) {
    a = s_r_dot_ > 0.0 ? std::max(-stop_decel_now_, -s_r_dot_ / dt) : 0.0;
    if (!u_.isZero()) {
      b = -offset_decel_now_;
      if ((u_ + dt * b).dot(u_) <= 0.0) b = -u_ / dt;  // the ramp ends at rest, not beyond
    }
  } else if (mode_ == SafetyMode::kStandstill) {
    a = 0.0;
    s_r_dot_ = 0.0;
    b.setZero();
    u_.setZero();
    Vector2 b_resume = Vector2::Zero();
    // Held in a dwell, the path's timing runs on through it (at the nominal
    // rate, to the dwell's end): the reference does not move there, so no
    // robot does, and she finds the task that much further on when she goes.
    s_r_ = std::min(path.DwellEnd(s_r_), s_r_ + dt);
    // Resume once the step from rest verifies with resume_margin for resume_hold.
    const double resume = std::clamp(-params_.k_p * ds, 0.0, std::min(hard.hi, std::max(catch_up, 0.0)));
    slack = Verify(reach_, s_r_, 0.0, resume, dt, sp_.stop_decel, Offset{dp_, u_, b, kBackTolerance}, &binding);
    double a_resume = resume;
    if (slack < sp_.resume_margin && !dp_.isZero()) {
      // Off the path, the way back may verify where holding the offset does
      // not: with the path resuming, or held until the offset is back.
      const Vector2 back = ReturnAccel();
      for (const double a_back : {resume, 0.0}) {
        int back_binding = -1;
        const double back_slack =
            Verify(reach_, s_r_, 0.0, a_back, dt, sp_.stop_decel, Offset{dp_, u_, back, kBackTolerance}, &back_binding);
        if (back_slack > slack) {
          slack = back_slack;
          binding = back_binding;
          b_resume = back;
          a_resume = a_back;
        }
        if (slack >= sp_.resume_margin) break;
      }
    }
    status_.release_margin = slack - sp_.resume_margin;
    if (!lost && slack >= sp_.resume_margin && s_r_ < s_f) {
      if (resume_since_ < 0.0) resume_since_ = t;
      if (t - resume_since_ >= sp_.resume_hold) {
        stop_.active = false;
        a = a_resume;
        b = b_resume;
        Transition(dp_.isZero() ? SafetyMode::kScaling : SafetyMode::kAvoidance, t,
                   Fmt("the step from rest verifies with %.3f m >= resume_margin for %.2f s: resuming", slack,
                       sp_.resume_hold),
                   events);
      }
    } else {
      resume_since_ = -1.0;
    }
  }
  last_slack_ = slack;

  // The reference: the path at s_r, plus the offset w(s_r) dp.
  path.SampleAt(s_r_, &sample_);
  ReferenceOnPath(sample_, s_r_dot_, a, &sigma_r_, &sigma_r_dot_, &sigma_r_ddot_);
  const bool off_path = !dp_.isZero() || !u_.isZero() || !b.isZero();
  const double w = off_path ? room_.W(s_r_) : 0.0;
  if (off_path) {
    const double wp = room_.dW(s_r_);
    sigma_r_.head<2>() += w * dp_;
    sigma_r_dot_.head<2>() += w * u_ + wp * s_r_dot_ * dp_;
    sigma_r_ddot_.head<2>() += w * b + 2.0 * wp * s_r_dot_ * u_ + wp * a * dp_;
  }
  status_.SetOnPath(mode_, s_r_, s_r_dot_, a, s_n_dot);
  status_.p_r = sigma_r_.head<3>();
  status_.f_r.setZero();
  status_.f_r.head<2>() = b;  // the offset's acceleration (no force in this method)
  if (binding >= 0) {
    const Reach& h = reach_[static_cast<size_t>(binding)];
    motion_.envelope().Pose(motion_.PoseAt(s_r_, w * dp_), &posed_);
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
  u_ += dt * b;
  dp_ += dt * u_;
}

}  // namespace safecell::control
