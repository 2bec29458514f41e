#include "control/separation_rule.h"

#include <cmath>
#include <limits>

namespace safecell::control {

double ProtectiveSeparation(const SeparationParams& p, double v_h, double t_r, double lambda, double s_dot) {
  return v_h * (t_r + s_dot / p.brake_accel) + lambda * s_dot * t_r + lambda * s_dot * s_dot / (2.0 * p.brake_accel) +
         p.intrusion;
}

double AllowedRate(const SeparationParams& p, double v_h, double t_r, double lambda, double distance) {
  // A s^2 + B s + C0 <= 0 with A >= 0, B > 0.
  const double A = lambda / (2.0 * p.brake_accel);
  const double B = v_h / p.brake_accel + lambda * t_r;
  const double C0 = v_h * t_r + p.intrusion - distance;
  if (C0 > 0.0) return -C0;
  if (B <= 0.0) return std::numeric_limits<double>::infinity();
  // The positive root, in the form that does not cancel.
  return -2.0 * C0 / (B + std::sqrt(B * B - 4.0 * A * C0));
}

}  // namespace safecell::control
