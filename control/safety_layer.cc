#include "control/safety_layer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "control/format.h"

namespace safecell::control {

void SetComparisonF(const SafetyFunctionParams& p, const Vector& sigma_r, const Vector& sigma_r_dot,
                    const Vector& sigma_r_ddot, const OperatorEstimate& op, SafetyStatus* st) {
  const Vector3 r = sigma_r.head<3>() - op.p_WO;
  const double d = std::max(r.norm(), 1e-9);
  const Vector3 n = r / d;
  const Vector3 rd = sigma_r_dot.head<3>() - op.v_WO;
  st->d = d;
  st->d_dot = n.dot(rd);
  st->d_ddot = n.dot(sigma_r_ddot.head<3>() - op.a_WO) + (rd.squaredNorm() - st->d_dot * st->d_dot) / d;
  st->f = SafetyFunction(p, d, st->d_dot, st->d_ddot);
}

const char* ToString(SafetyMode mode) {
  switch (mode) {
    case SafetyMode::kNominal:
      return "nominal";
    case SafetyMode::kScaling:
      return "scaling";
    case SafetyMode::kImpedance:
      return "impedance";
    case SafetyMode::kAvoidance:
      return "avoidance";
    case SafetyMode::kFailsafe:
      return "failsafe";
    case SafetyMode::kStandstill:
      return "standstill";
  }
  return "?";
}

SafetyLayer::SafetyLayer(const ReferencePath& path, const SafetyLayerParams& params)
    : path_(path), params_(params) {
  const int m = path.dim();
  sigma_r_.setZero(m);
  sigma_r_dot_.setZero(m);
  sigma_r_ddot_.setZero(m);
  path_.SampleAt(0.0, &sample_);
  sigma_r_ = sample_.sigma;
}

void SafetyLayer::Transition(SafetyMode to, double t, const std::string& cause, EventSink* events) {
  if (events) {
    events->Emit(t, EventKind::kTransition, std::string(ToString(mode_)) + "->" + ToString(to) + ": " + cause);
  }
  mode_ = to;
}

PathPoint SafetyLayer::PathPointAt(double s) {
  path_.SampleAt(s, &sample_);
  return PathPoint{sample_.sigma.head<3>(), sample_.dsigma.head<3>(), sample_.ddsigma.head<3>()};
}

void SafetyLayer::EnterImpedance(double t, const std::string& cause, const ScalingCoefficients& c,
                                 EventSink* events) {
  Transition(SafetyMode::kImpedance, t, cause, events);
  // Continuity at t_s: Dp = 0, Dp' = p_r_dot(t_s^-); orientation and
  // formation hold their t_s values; s_r stops where it is.
  imp_.p_rs = sample_.sigma.head<3>();
  imp_.d_s = c.d;
  imp_.dp.setZero();
  imp_.dp_dot = sample_.dsigma.head<3>() * s_r_dot_;
  sigma_frozen_ = sample_.sigma;
  s_r_dot_ = 0.0;
}

void SafetyLayer::StepImpedance(double dt, double s_n, double s_n_dot, const ImpedanceOutput& out) {
  // s_r is frozen where the path was left; Ds keeps falling behind s_n.
  status_.mode = mode_;
  status_.s_r = s_r_;
  status_.ds = s_r_ - s_n;
  status_.ds_dot = -s_n_dot;
  status_.p_rs = imp_.p_rs;
  sigma_r_ = sigma_frozen_;
  sigma_r_.head<3>() = out.p_r;
  sigma_r_dot_.setZero();
  sigma_r_dot_.head<3>() = out.p_r_dot;
  sigma_r_ddot_.setZero();
  sigma_r_ddot_.head<3>() = out.p_r_ddot;
  status_.f = out.f;
  status_.d = out.d;
  status_.d_dot = out.d_dot;
  status_.d_ddot = out.d_ddot;
  status_.p_r = out.p_r;
  status_.f_r = out.f_r;
  status_.beta1 = out.beta1;
  status_.beta2 = out.beta2;
  status_.A1 = status_.A2 = 0.0;
  status_.ds_ddot = 0.0;
  status_.s_r_ddot = 0.0;
  status_.believes_safe = out.f >= params_.f_min;
  AdvanceImpedance(out, dt, &imp_);
}

void SafetyLayer::Step(double t, const std::vector<OperatorEstimate>& persons, double dt, EventSink* events) {
  const OperatorEstimate* chosen = nullptr;
  double best = std::numeric_limits<double>::infinity();
  const Vector3 p_r = sigma_r_.head<3>();
  for (const auto& p : persons) {
    if (!p.valid) continue;
    const double d = (p.p_WO - p_r).norm();
    if (d < best) {
      best = d;
      chosen = &p;
    }
  }
  if (!chosen && !persons.empty()) chosen = &persons.front();
  if (chosen) {
    Step(t, *chosen, dt, events);
  } else {
    OperatorEstimate none;
    none.valid = false;
    Step(t, none, dt, events);
  }
}

void SafetyLayer::Step(double t, const OperatorEstimate& op_in, double dt, EventSink* events) {
  // A lost operator: remember it, use the last position known.
  const bool lost = !op_in.valid;
  if (lost != lost_ && events) {
    events->Emit(t, lost ? EventKind::kOperatorLost : EventKind::kOperatorFound,
                 lost ? "no valid operator estimate: braking to a stop on the path" : "operator estimate valid again");
  }
  lost_ = lost;
  if (!lost) {
    last_valid_ = op_in;
    have_valid_ = true;
  }
  OperatorEstimate op = lost ? last_valid_ : op_in;
  if (lost) op.v_WO = op.a_WO = Eigen::Vector3d::Zero();
  const double s_f = path_.final_s();
  const NominalTiming nominal = BeginTick(t, path_, &sample_, &status_);
  const double s_n = nominal.s;
  const double s_n_dot = nominal.s_dot;
  const double s_n_ddot = 0.0;
  const SafetyFunctionParams& fp = params_.f;
  status_.p_rs = imp_.p_rs;

  // IMPEDANCE: follow the impedance model until the return conditions hold.
  if (mode_ == SafetyMode::kImpedance) {
    const ImpedanceOutput out = CalcImpedance(params_.impedance, fp, imp_, op);
    const bool force_off = out.beta1 == 0.0 && !lost;
    if (force_off && imp_.dp.norm() <= params_.impedance.return_tol_p &&
        imp_.dp_dot.norm() <= params_.impedance.return_tol_v) {
      Transition(SafetyMode::kScaling, t,
                 Fmt("f_r = 0 (d = %.3f m), |Dp| = %.2e m, |Dp'| = %.2e m/s: back at p_r(t_s), s_r = %.3f s", out.d,
                     imp_.dp.norm(), imp_.dp_dot.norm(), s_r_),
                 events);
      s_r_dot_ = 0.0;
    } else {
      StepImpedance(dt, s_n, s_n_dot, out);
      return;
    }
  }

  // SCALING with Ds back at zero: return to NOMINAL if the nominal step is safe.
  if (mode_ == SafetyMode::kScaling && !lost && std::abs(s_r_ - s_n) <= params_.ds_return_tol &&
      std::abs(s_r_dot_ - s_n_dot) <= params_.ds_return_tol) {
    const ScalingCoefficients c = CalcScalingCoefficients(fp, PathPointAt(s_n), s_n_dot, s_n_ddot, op);
    if (c.A2 > params_.f_min) {
      Transition(SafetyMode::kNominal, t,
                 Fmt("Ds = %.2e s, Ds_dot = %.2e back to zero; nominal f = %.3f > f_min", s_r_ - s_n,
                     s_r_dot_ - s_n_dot, c.A2),
                 events);
    }
  }

  if (mode_ == SafetyMode::kNominal) {
    s_r_ = s_n;
    s_r_dot_ = s_n_dot;
  }
  // Never seen: nothing to compute f from; brake on the path, f and its
  // terms unknown (NaN), and no belief that anyone is safe.
  if (lost && !have_valid_) {
    StepNeverSeen(t, dt, s_n_dot, events);
    return;
  }
  const PathPoint pp = PathPointAt(s_r_);
  const ScalingCoefficients c = CalcScalingCoefficients(fp, pp, s_r_dot_, s_n_ddot, op);
  status_.A1 = c.A1;
  status_.A2 = c.A2;
  const DsBounds S = CalcSafetyBounds(c, params_.f_min);
  status_.bound_lo = S.lo;
  status_.bound_hi = S.hi;

  double ds_ddot = 0.0;
  if (mode_ == SafetyMode::kNominal && lost && params_.enabled) {
    Transition(SafetyMode::kScaling, t, "operator lost: stopping on the path", events);
  }
  if (mode_ == SafetyMode::kNominal && c.A2 <= params_.f_min && params_.enabled) {
    Transition(SafetyMode::kScaling, t,
               Fmt("nominal step gives f = %.3f <= f_min = %.3f (d = %.3f m, d_dot = %.3f m/s)", c.A2,
                   params_.f_min, c.d, c.d_dot),
               events);
  }
  if (mode_ == SafetyMode::kScaling) {
    // Recovery dynamics (29), saturated by the safety bounds and by the
    // path constraints (20), (21) and the catch-up limits.
    const PathConstraints pc{s_f, params_.max_rate, params_.max_accel, params_.max_path_accel};
    DsBounds hard = CalcHardConstraintBounds(pc, s_r_, s_r_dot_, dt);
    hard.lo -= s_n_ddot;
    hard.hi -= s_n_ddot;
    const double catch_up = CalcCatchUpBound(pc, s_r_dot_, dt) - s_n_ddot;
    const double ds = s_r_ - s_n, ds_dot = s_r_dot_ - s_n_dot;
    const double recovery = -params_.k_d * ds_dot - params_.k_p * ds;
    // A lost operator: brake as hard as the constraints allow, then hold.
    const ScalingDecision dec = lost ? ScalingDecision{true, hard.lo}
                                     : DecideScaling(c, S, hard, catch_up, recovery, params_.f_min, params_.f_tol);
    ds_ddot = dec.ds_ddot;
    if (!dec.feasible) {
      const std::string which =
          S.hi < hard.lo
              ? Fmt("(20)/max_path_accel: f >= f_min needs Ds_ddot <= %.3f, s_r_dot = %.3f allows >= %.3f", S.hi,
                    s_r_dot_, hard.lo)
              : (S.lo > hard.hi ? Fmt("(21)/max_path_accel: f >= f_min needs Ds_ddot >= %.3f, s_r = %.3f allows <= %.3f",
                                      S.lo, s_r_, hard.hi)
                                : Fmt("no Ds_ddot gives f >= f_min (A1 = %.3g, A2 = %.4f)", c.A1, c.A2));
      EnterImpedance(t, which + Fmt(" (d = %.3f m, d_dot = %.3f m/s)", c.d, c.d_dot), c, events);
      StepImpedance(dt, s_n, s_n_dot, CalcImpedance(params_.impedance, fp, imp_, op));
      return;
    }
  }

  // Reference on the path at s_r with s_r_ddot = s_n_ddot + Ds_ddot.
  const double s_r_ddot = s_n_ddot + ds_ddot;
  ReferenceOnPath(sample_, s_r_dot_, s_r_ddot, &sigma_r_, &sigma_r_dot_, &sigma_r_ddot_);
  status_.SetOnPath(mode_, s_r_, s_r_dot_, s_r_ddot, s_n_dot);
  status_.d = c.d;
  status_.d_dot = c.d_dot;
  // d_ddot of the chosen motion, from the geometry (not from A1, A2).
  const Vector3 rd = pp.dp * s_r_dot_ - op.v_WO;
  status_.d_ddot = c.n.dot(pp.dp) * s_r_ddot + c.n.dot(pp.ddp) * s_r_dot_ * s_r_dot_ - c.n.dot(op.a_WO) +
                   (rd.squaredNorm() - c.d_dot * c.d_dot) / c.d;
  status_.f = c.a2 * status_.d_ddot + c.a1 * c.d_dot + fp.a0 * c.d;
  status_.p_r = pp.p;
  status_.believes_safe = mode_ == SafetyMode::kNominal || status_.f >= params_.f_min;

  // Advance s_r (semi-implicit Euler, as the constraints assume).
  if (mode_ == SafetyMode::kScaling) {
    s_r_dot_ += dt * s_r_ddot;
    s_r_ += dt * s_r_dot_;
  }
}

void SafetyLayer::StepNeverSeen(double t, double dt, double s_n_dot, EventSink* events) {
  if (mode_ == SafetyMode::kNominal && params_.enabled) {
    Transition(SafetyMode::kScaling, t, "operator lost: stopping on the path", events);
  }
  double s_r_ddot = 0.0;  // nominal (safety disabled): s_r = s_n
  if (mode_ == SafetyMode::kScaling) {
    // As hard as the constraints allow, then hold (as for a lost operator).
    const PathConstraints pc{path_.final_s(), params_.max_rate, params_.max_accel, params_.max_path_accel};
    s_r_ddot = CalcHardConstraintBounds(pc, s_r_, s_r_dot_, dt).lo;
  }
  path_.SampleAt(s_r_, &sample_);
  ReferenceOnPath(sample_, s_r_dot_, s_r_ddot, &sigma_r_, &sigma_r_dot_, &sigma_r_ddot_);
  status_.SetOnPath(mode_, s_r_, s_r_dot_, s_r_ddot, s_n_dot);
  status_.p_r = sample_.sigma.head<3>();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  status_.f = status_.d = status_.d_dot = status_.d_ddot = nan;
  status_.A1 = status_.A2 = status_.bound_lo = status_.bound_hi = nan;
  status_.believes_safe = mode_ == SafetyMode::kNominal && !params_.enabled;  // knows nobody's position
  if (mode_ == SafetyMode::kScaling) {
    s_r_dot_ += dt * s_r_ddot;
    s_r_ += dt * s_r_dot_;
  }
}

}  // namespace safecell::control
