#include "control/protective_layer.h"
#include "control/format.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace safecell::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();


Vector2 ClampNorm(const Vector2& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Vector2(v * (max_norm / n)) : v;
}

}  // namespace

ProtectiveLayer::ProtectiveLayer(const LoadTransportPath& path, const SafetyLayerParams& params,
                                 FormationEnvelope envelope, CellObstacles obstacles)
    : path_(path),
      params_(params),
      pp_(params.protective),
      motion_(path, std::move(envelope)),
      obstacles_(std::move(obstacles)) {
  if (!(pp_.separation.brake_accel > 0.0) || pp_.separation.brake_accel > params_.max_path_accel) {
    throw std::invalid_argument("ProtectiveLayer: brake_accel must be in (0, max_path_accel]");
  }
  const int m = path.dim();
  sigma_r_.setZero(m);
  sigma_r_dot_.setZero(m);
  sigma_r_ddot_.setZero(m);
  path_.SampleAt(0.0, &sample_);
  sigma_r_ = sample_.sigma;
}

PersonDisc ProtectiveLayer::DiscOf(const OperatorEstimate& op) const {
  PersonDisc disc;
  disc.p = op.p_WO.head<2>();
  disc.v = op.v_WO.head<2>();
  const Eigen::Matrix2d cov = op.position_cov.topLeftCorner<2, 2>();
  const double var = cov.allFinite() ? std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(
                                                         cov, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff())
                                     : kInf;
  disc.radius = pp_.body_radius + std::max(pp_.z_d_min, pp_.sigma_k * std::sqrt(var));
  return disc;
}

ProtectiveLayer::PersonRule ProtectiveLayer::RuleFor(const OperatorEstimate& op, double t, double s,
                                                      const Vector2& dp, double s_dot) const {
  const SeparationParams& sp = pp_.separation;
  PersonRule r;
  r.proximity = motion_.envelope().Proximity(PoseAt(s, dp), DiscOf(op));
  r.distance = r.proximity.distance;
  r.t_r = sp.t_reaction + std::max(0.0, t - op.t_capture);
  r.v_h = std::max(sp.v_human, op.v_WO.head<2>().norm());
  // lambda over the longest braking the rule may count on (from max_rate).
  const double v = std::max(s_dot, params_.max_rate);
  const double lambda = SpeedBound(s, s + v * r.t_r + v * v / (2.0 * sp.brake_accel));
  // While the formation cannot move at all over that window (a dwell), its
  // stopping time adds nothing: only her reaction-time travel counts.
  SeparationParams eff = sp;
  if (lambda <= 0.0) eff.brake_accel = kInf;
  r.required = ProtectiveSeparation(eff, r.v_h, r.t_r, lambda, s_dot);
  r.margin = r.distance - r.required;
  // The cap holds at the next tick too: D may fall by (v_h + lambda s_dot) dt meanwhile.
  r.rate_cap = AllowedRate(eff, r.v_h, r.t_r, lambda, r.distance - dt_ * (r.v_h + lambda * s_dot));
  return r;
}

void ProtectiveLayer::Transition(SafetyMode to, double t, const std::string& cause, EventSink* events) {
  if (events) events->Emit(t, EventKind::kTransition, std::string(ToString(mode_)) + "->" + ToString(to) + ": " + cause);
  mode_ = to;
}

bool ProtectiveLayer::ReleaseCheck(const std::vector<OperatorEstimate>& persons, double t, double* worst) const {
  *worst = kInf;
  const Vector2 zero = Vector2::Zero();
  for (const auto& op : persons) {
    // At the path point, at rest, with her where she is and where her
    // estimated velocity takes her over the hold and her reaction time (the
    // switch back to avoidance predicts her motion too: without it, a person
    // walking up would be released into and re-trigger at once).
    const PersonRule here = RuleFor(op, t, s_r_, zero, 0.0);
    *worst = std::min(*worst, here.margin - pp_.release_margin);
    OperatorEstimate later = op;
    later.p_WO += op.v_WO * (pp_.release_hold + here.t_r);
    *worst = std::min(*worst, RuleFor(later, t, s_r_, zero, 0.0).margin - pp_.release_margin);
    // The path ahead at rest (she stays where she is): every 0.1 s of it.
    const double s_end = std::min(path_.final_s(), s_r_ + pp_.release_horizon);
    for (double s = s_r_; s <= s_end + 1e-9; s += 0.1) {
      const PersonRule ahead = RuleFor(op, t, s, zero, 0.0);
      *worst = std::min(*worst, ahead.margin - pp_.switch_margin);
    }
  }
  return *worst >= 0.0;
}

Vector2 ProtectiveLayer::ProjectOnBarriers(const Vector2& v_next, double /*dt*/) {
  // One half-plane per (part, obstacle) pair whose heights overlap:
  //   n . v >= -rate (h - c_min)  when h >= c_min, n . v >= 0 when closer,
  // h the plan distance, n from the obstacle to the part. v = 0 satisfies
  // every one, so the projection has a fallback that is always admissible.
  motion_.envelope().Pose(PoseAt(s_r_, dp_), &posed_);
  struct HalfPlane {
    Vector2 n;
    double b;
  };
  HalfPlane planes[64];
  int count = 0;
  bool overflow = false;
  for (const auto& part : posed_) {
    for (const auto& box : obstacles_.boxes) {
      if (!HeightsOverlap(part.z_lo, part.z_hi, box.z_lo, box.z_hi)) continue;
      const PlanDistance d = CapsuleToBox(part, box);
      const double h = d.distance - pp_.obstacle_clearance;
      // Pairs far beyond what one evasion step can reach are not constraints.
      if (h > pp_.evade_speed / pp_.obstacle_rate + 0.5) continue;
      if (count == 64) {
        overflow = true;
        continue;
      }
      planes[count++] = {d.normal, h >= 0.0 ? -pp_.obstacle_rate * h : 0.0};
    }
  }
  Vector2 v = v_next;
  for (int iter = 0; iter < 20; ++iter) {
    bool changed = false;
    for (int k = 0; k < count; ++k) {
      const double g = planes[k].n.dot(v) - planes[k].b;
      if (g < 0.0) {
        v -= g * planes[k].n;
        changed = true;
      }
    }
    if (!changed) break;
  }
  for (int k = 0; k < count; ++k) {
    if (planes[k].n.dot(v) < planes[k].b - 1e-9) return Vector2::Zero();
  }
  return overflow ? Vector2::Zero() : v;
}

ProtectiveLayer::TickRule ProtectiveLayer::EvaluateRule(const std::vector<OperatorEstimate>& persons, double t,
                                                        double s_f) const {
  const SeparationParams& sp = pp_.separation;
  TickRule rule;
  // The rule for everyone at the current reference.
  rule.margin = kInf;
  rule.rate_cap = kInf;
  for (size_t k = 0; k < persons.size(); ++k) {
    const PersonRule r = RuleFor(persons[k], t, s_r_, dp_, s_r_dot_);
    rule.rate_cap = std::min(rule.rate_cap, r.rate_cap);
    if (r.margin < rule.margin) {
      rule.margin = r.margin;
      rule.binding = static_cast<int>(k);
      rule.bind_rule = r;
    }
  }
  // The rule at the standstill that braking at a_b reaches, each person
  // moving on at her estimated velocity meanwhile.
  rule.stop_margin = kInf;
  for (const auto& op : persons) {
    const double t_r = sp.t_reaction + std::max(0.0, t - op.t_capture);
    const double t_s = s_r_dot_ / sp.brake_accel;
    const double s_stop = std::min(s_f, s_r_ + s_r_dot_ * t_r + s_r_dot_ * s_r_dot_ / (2.0 * sp.brake_accel));
    OperatorEstimate later = op;
    later.p_WO += op.v_WO * (t_r + t_s);
    rule.stop_margin = std::min(rule.stop_margin, RuleFor(later, t, s_stop, dp_, 0.0).margin);
  }
  return rule;
}

void ProtectiveLayer::NextMode(const TickRule& rule, bool lost, double t, double s_n_dot,
                               const std::vector<int>& index_of, EventSink* events) {
  if (mode_ == SafetyMode::kAvoidance) return;  // it leaves avoidance from AvoidanceStep (the release)
  const int binding = rule.binding;
  const PersonRule& bind_rule = rule.bind_rule;
  if (mode_ == SafetyMode::kNominal && lost) Transition(SafetyMode::kScaling, t, "a person is lost: stopping on the path", events);
  if (mode_ == SafetyMode::kNominal && rule.rate_cap < s_n_dot) {
    Transition(SafetyMode::kScaling, t,
               Fmt("the rule allows a path rate of %.3f < 1 (person %.0f: D = %.3f m, S_p = %.3f m at nominal)",
                   rule.rate_cap, binding >= 0 ? index_of[static_cast<size_t>(binding)] + 1.0 : 0.0, bind_rule.distance,
                   bind_rule.required),
               events);
  }
  if (!lost && rule.stop_margin < pp_.switch_margin) {
    Transition(SafetyMode::kAvoidance, t,
               Fmt("the rule at the predicted standstill has %.3f m < switch_margin %.3f m (s_r_dot = %.3f, D = %.3f m)",
                   rule.stop_margin, pp_.switch_margin, s_r_dot_, bind_rule.distance),
               events);
    path_.SampleAt(s_r_, &sample_);
    p_rs_ = sample_.sigma.head<3>();
    dp_.setZero();
    dp_dot_.setZero();
    released_ = false;
    release_since_ = -1.0;
  }
}

double ProtectiveLayer::ScalingStep(const TickRule& rule, bool lost, double t, double s_n, double s_n_dot, double dt,
                                    EventSink* events) {
  const PathConstraints pc{path_.final_s(), params_.max_rate, params_.max_accel, params_.max_path_accel};
  const double rate_cap = rule.rate_cap;
  double s_r_ddot = 0.0;
  const DsBounds hard = CalcHardConstraintBounds(pc, s_r_, s_r_dot_, dt);
  const double catch_up = CalcCatchUpBound(pc, s_r_dot_, dt);
  const double ds = s_r_ - s_n, ds_dot = s_r_dot_ - s_n_dot;
  const double recovery = -params_.k_d * ds_dot - params_.k_p * ds;
  bool violated = false;
  if (lost) {
    s_r_ddot = hard.lo;
  } else {
    const double rule_hi = (std::max(rate_cap, 0.0) - s_r_dot_) / dt;
    const double lo = hard.lo;
    const double hi = std::min(hard.hi, std::max(catch_up, lo));
    if (rule_hi < lo) {
      violated = true;
      s_r_ddot = lo;  // as hard as (20) and max_path_accel allow
    } else {
      s_r_ddot = std::clamp(recovery, lo, std::min(hi, rule_hi));
    }
  }
  if (violated != violated_ && events) {
    events->Emit(t, violated ? EventKind::kSeparationViolated : EventKind::kSeparationRestored,
                 violated ? Fmt("braking cannot keep the rule: rate cap %.3f, s_r_dot %.3f (D = %.3f m)", rate_cap,
                                s_r_dot_, rule.bind_rule.distance)
                          : std::string("the rule holds again"));
  }
  violated_ = violated;
  if (!lost && std::abs(ds) <= params_.ds_return_tol && std::abs(ds_dot) <= params_.ds_return_tol &&
      rate_cap >= s_n_dot) {
    Transition(SafetyMode::kNominal, t,
               Fmt("Ds = %.2e s, Ds_dot = %.2e back to zero; the rule allows %.3f >= 1", ds, ds_dot, rate_cap), events);
  }
  return s_r_ddot;
}

double ProtectiveLayer::AvoidanceStep(const std::vector<OperatorEstimate>& persons, bool lost, double t, double dt,
                                      Vector2* dp_ddot_out, double* release_worst, EventSink* events) {
  const SeparationParams& sp = pp_.separation;
  Vector2& dp_ddot = *dp_ddot_out;
  // The path brakes at a_b to a standstill; the offset evades.
  const double s_r_ddot = s_r_dot_ > 0.0 ? std::max(-sp.brake_accel, -s_r_dot_ / dt) : 0.0;
  double worst = SafetyStatus::kUnknown;
  const bool ok = !lost && ReleaseCheck(persons, t, &worst);
  *release_worst = worst;
  if (ok) {
    if (release_since_ < 0.0) release_since_ = t;
    if (!released_ && t - release_since_ >= pp_.release_hold) {
      released_ = true;
      if (events) events->Emit(t, EventKind::kPathRelease, Fmt("resuming is safe by the rule (worst margin %+.3f m): returning to the path", worst));
    }
  } else {
    if (released_ && events) events->Emit(t, EventKind::kPathReleaseWithdrawn, Fmt("the rule no longer allows resuming (%+.3f m)", worst));
    released_ = false;
    release_since_ = -1.0;
  }
  Vector2 v_des = Vector2::Zero();
  if (!lost) {
    for (const auto& op : persons) {
      const PersonRule r = RuleFor(op, t, s_r_, dp_, 0.0);
      const double shortfall = (r.required + pp_.release_margin) - r.distance;
      if (shortfall > 0.0) v_des += pp_.evade_gain * shortfall * r.proximity.normal;
    }
    v_des = ClampNorm(v_des, pp_.evade_speed);
    if (released_) v_des += ClampNorm(-pp_.return_gain * dp_, pp_.return_speed);
  }
  dp_ddot = ClampNorm((v_des - dp_dot_) / pp_.response_time, pp_.evade_accel);
  // The barriers bound the evasion; the return retraces the offset to the
  // path, which the cell's author laid out clear of the stations (and a
  // base disc, widened for its lag behind the load, may overlap a station
  // the formation is working at: its half-plane would freeze the return).
  if (!released_) {
    const Vector2 v_next = ProjectOnBarriers(dp_dot_ + dt * dp_ddot, dt);
    dp_ddot = (v_next - dp_dot_) / dt;
  }
  if (released_ && dp_.norm() <= pp_.return_tol && dp_dot_.norm() <= pp_.return_tol) {
    Transition(SafetyMode::kScaling, t,
               Fmt("released; |Dp| = %.2e m, |Dp'| = %.2e m/s: back on the path at s_r = %.3f s", dp_.norm(),
                   dp_dot_.norm(), s_r_),
               events);
    dp_.setZero();
    dp_dot_.setZero();
    dp_ddot.setZero();
  }
  return s_r_ddot;
}

void ProtectiveLayer::WriteStatus(const TickRule& rule, const std::vector<OperatorEstimate>& persons,
                                  const std::vector<int>& index_of, bool lost, double s_n_dot, double s_r_ddot,
                                  const Vector2& dp_ddot, double release_worst) {
  status_.SetOnPath(mode_, s_r_, s_r_dot_, s_r_ddot, s_n_dot);
  status_.p_r = sigma_r_.head<3>();
  status_.p_rs = p_rs_;
  status_.f_r.head<2>() = dp_ddot;  // the offset's acceleration (no force in this method)
  const int binding = rule.binding;
  const PersonRule& bind_rule = rule.bind_rule;
  if (binding >= 0) {
    status_.sep_distance = bind_rule.distance;
    status_.sep_required = bind_rule.required;
    status_.sep_margin = bind_rule.margin;
    status_.sep_uncertainty = DiscOf(persons[static_cast<size_t>(binding)]).radius - pp_.body_radius;
    status_.stop_margin = rule.stop_margin;
    status_.rate_cap = rule.rate_cap;
    status_.release_margin = release_worst;
    status_.binding_person = index_of[static_cast<size_t>(binding)];  // the caller's index
    // The paper's f on the centroid distance to the binding person, for comparison.
    SetComparisonF(params_.f, sigma_r_, sigma_r_dot_, sigma_r_ddot_, persons[static_cast<size_t>(binding)], &status_);
  } else {
    status_.f = status_.d = status_.d_dot = status_.d_ddot = SafetyStatus::kUnknown;
  }
  status_.A1 = status_.A2 = status_.bound_lo = status_.bound_hi = SafetyStatus::kUnknown;
  status_.believes_safe = !lost && rule.margin >= 0.0;
}

void ProtectiveLayer::Step(double t, const std::vector<OperatorEstimate>& persons_in, double dt, EventSink* events) {
  // Persons: the last valid estimate of each lost one stands in for her.
  const bool lost = roster_.Update(persons_in);
  const std::vector<OperatorEstimate>& persons = roster_.known();
  const std::vector<int>& index_of = roster_.index();  // persons[k] is persons_in[index_of[k]]
  if (lost != lost_ && events) {
    events->Emit(t, lost ? EventKind::kOperatorLost : EventKind::kOperatorFound,
                 lost ? "a person has no valid estimate: braking to a stop" : "every person's estimate valid again");
  }
  lost_ = lost;

  dt_ = dt;
  const double s_f = path_.final_s();
  const NominalTiming nominal = BeginTick(t, path_, &sample_, &status_);
  const double s_n = nominal.s;
  const double s_n_dot = nominal.s_dot;
  FollowNominal(mode_, nominal, &s_r_, &s_r_dot_);

  const TickRule rule = EvaluateRule(persons, t, s_f);
  NextMode(rule, lost, t, s_n_dot, index_of, events);
  double s_r_ddot = 0.0;
  double release_worst = SafetyStatus::kUnknown;
  Vector2 dp_ddot = Vector2::Zero();
  if (mode_ == SafetyMode::kScaling) {
    s_r_ddot = ScalingStep(rule, lost, t, s_n, s_n_dot, dt, events);
  } else if (mode_ == SafetyMode::kAvoidance) {
    s_r_ddot = AvoidanceStep(persons, lost, t, dt, &dp_ddot, &release_worst, events);
  }

  // The reference: the path at s_r, shifted by the plan offset.
  path_.SampleAt(s_r_, &sample_);
  ReferenceOnPath(sample_, s_r_dot_, s_r_ddot, &sigma_r_, &sigma_r_dot_, &sigma_r_ddot_);
  sigma_r_.head<2>() += dp_;
  sigma_r_dot_.head<2>() += dp_dot_;
  sigma_r_ddot_.head<2>() += dp_ddot;
  WriteStatus(rule, persons, index_of, lost, s_n_dot, s_r_ddot, dp_ddot, release_worst);

  // Advance (semi-implicit Euler, as the constraints assume).
  s_r_dot_ += dt * s_r_ddot;
  s_r_ += dt * s_r_dot_;
  if (mode_ == SafetyMode::kAvoidance) {
    dp_dot_ += dt * dp_ddot;
    dp_ += dt * dp_dot_;
  }
}

}  // namespace safecell::control
