#include "twin/operator_script.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace safecell::twin {

OperatorScript::OperatorScript(const OperatorScriptConfig& config) : config_(config) {
  if (!(config.ramp_time > 0.0)) throw std::invalid_argument("OperatorScript: ramp_time must be > 0");
  double t = 0.0;
  Eigen::Vector2d at = config.start;
  for (size_t k = 0; k < config.actions.size(); ++k) {
    const OperatorAction& a = config.actions[k];
    Leg leg;
    leg.from = at;
    leg.t0 = t;
    leg.action = static_cast<int>(k);
    if (a.kind == OperatorAction::Kind::kWalk) {
      if (!(a.speed > 0.0)) {
        throw std::invalid_argument("OperatorScript: action " + std::to_string(k) + " needs speed > 0");
      }
      leg.to = a.target;
      leg.length = (a.target - at).norm();
      leg.ramp = config.ramp_time;
      // Too short to reach cruise speed: slow down so the two ramps meet.
      leg.speed = std::min(a.speed, leg.length / leg.ramp);
      leg.t1 = leg.length > 0.0 ? t + leg.length / leg.speed + leg.ramp : t;
      at = a.target;
    } else {
      if (!(a.duration >= 0.0)) {
        throw std::invalid_argument("OperatorScript: action " + std::to_string(k) + " needs duration >= 0");
      }
      leg.to = at;
      leg.t1 = t + a.duration;
    }
    t = leg.t1;
    legs_.push_back(leg);
  }
  for (const Leg& leg : legs_) {
    if (leg.length > 0.0) {
      initial_heading_ = (leg.to - leg.from) / leg.length;
      break;
    }
  }
}

OperatorState OperatorScript::At(double t) const {
  OperatorState s;
  s.heading = initial_heading_;
  Eigen::Vector2d p = config_.start, v = Eigen::Vector2d::Zero(), acc = Eigen::Vector2d::Zero(),
                  jerk = Eigen::Vector2d::Zero();
  double yaw_before = std::atan2(initial_heading_.y(), initial_heading_.x());  // facing before the current walk
  s.facing_yaw = yaw_before;
  for (const Leg& leg : legs_) {
    if (leg.length > 0.0 && t >= leg.t0) {
      s.heading = (leg.to - leg.from) / leg.length;
      const double yaw_leg = std::atan2(s.heading.y(), s.heading.x());
      // Turn the short way round while setting off (smoothstep over the ramp).
      const double turn = std::remainder(yaw_leg - yaw_before, 2.0 * M_PI);
      const double u = std::clamp((t - leg.t0) / leg.ramp, 0.0, 1.0);
      s.facing_yaw = yaw_before + turn * u * u * (3.0 - 2.0 * u);
      yaw_before = yaw_leg;
    }
    if (t >= leg.t1) {
      p = leg.to;
      continue;
    }
    if (t < leg.t0) break;
    s.action = leg.action;
    if (leg.length > 0.0) {
      const Eigen::Vector2d e = (leg.to - leg.from) / leg.length;
      const double tau = t - leg.t0, T = leg.t1 - leg.t0, ta = leg.ramp, vc = leg.speed;
      double xi, xid, xidd, xiddd;
      if (tau < ta) {
        const double u = tau / ta;
        xi = vc * ta * (u * u * u - 0.5 * u * u * u * u);
        xid = vc * (3.0 * u * u - 2.0 * u * u * u);
        xidd = vc * (6.0 * u - 6.0 * u * u) / ta;
        xiddd = vc * (6.0 - 12.0 * u) / (ta * ta);
      } else if (tau > T - ta) {
        const double u = (T - tau) / ta;
        xi = leg.length - vc * ta * (u * u * u - 0.5 * u * u * u * u);
        xid = vc * (3.0 * u * u - 2.0 * u * u * u);
        xidd = -vc * (6.0 * u - 6.0 * u * u) / ta;
        xiddd = vc * (6.0 - 12.0 * u) / (ta * ta);
      } else {
        xi = 0.5 * vc * ta + vc * (tau - ta);
        xid = vc;
        xidd = 0.0;
        xiddd = 0.0;
      }
      p = leg.from + xi * e;
      v = xid * e;
      acc = xidd * e;
      jerk = xiddd * e;
    } else {
      p = leg.from;
    }
    break;
  }
  s.p_WC << p, config_.chest_height;
  s.v_WC << v, 0.0;
  s.a_WC << acc, 0.0;
  s.j_WC << jerk, 0.0;
  return s;
}

}  // namespace safecell::twin
