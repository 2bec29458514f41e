#include "control/catch_up_profile.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace safecell::control {

CatchUpProfile::CatchUpProfile(const LoadTransportPath& path, const CatchUpParams& params, const JointRateUse& joints,
                               double table_step)
    : params_(params), step_(table_step) {
  if (!(params.top_rate >= 1.0) || !std::isfinite(params.top_rate)) {
    throw std::invalid_argument("CatchUpProfile: top_rate must be a finite rate >= 1 (the nominal rate)");
  }
  if (!(params.joint_fraction > 0.0 && params.joint_fraction <= 1.0)) {
    throw std::invalid_argument("CatchUpProfile: joint_fraction must be in (0, 1]");
  }
  if (!(params.accel > 0.0) || !(table_step > 0.0) || !(joints.step > 0.0)) {
    throw std::invalid_argument("CatchUpProfile: accel and the table steps must be > 0");
  }
  const int n = static_cast<int>(std::ceil(path.final_s() / step_)) + 1;
  const int last_u = static_cast<int>(joints.use.size()) - 1;
  cap_.assign(static_cast<size_t>(n), params.top_rate);
  for (int k = 0; k < n; ++k) {
    const double s = k * step_;
    double c = params.top_rate;
    if (!joints.use.empty()) {
      // The joints' share at s: the largest over the samples around s (the
      // joints' rates are smooth along the quintic timing).
      const int j0 = std::clamp(static_cast<int>(std::floor(s / joints.step)) - 1, 0, last_u);
      const int j1 = std::clamp(static_cast<int>(std::ceil(s / joints.step)) + 1, 0, last_u);
      double u = 0.0;
      for (int j = j0; j <= j1; ++j) u = std::max(u, joints.use[static_cast<size_t>(j)]);
      if (u > 0.0) c = std::min(c, params.joint_fraction / u);
    }
    // In a dwell, or one sample from one: the nominal rate.
    const bool dwell = path.DwellEnd(s) > s || (k > 0 && path.DwellEnd(s - step_) > s - step_) ||
                       (k + 1 < n && path.DwellEnd(s + step_) > s + step_);
    if (dwell) c = 1.0;
    cap_[static_cast<size_t>(k)] = std::max(1.0, c);
  }
  // Braked in advance: a formation at the cap follows it down at accel.
  for (int k = n - 2; k >= 0; --k) {
    const double next = cap_[static_cast<size_t>(k + 1)];
    cap_[static_cast<size_t>(k)] =
        std::min(cap_[static_cast<size_t>(k)], std::sqrt(next * next + 2.0 * params.accel * step_));
  }
}

double CatchUpProfile::RateCap(double s) const {
  // cap^2 linear between the samples: its slope along s is then never
  // steeper than -2 accel, between samples as at them.
  const int last = static_cast<int>(cap_.size()) - 1;
  const double x = std::clamp(s / step_, 0.0, static_cast<double>(last));
  const int k = std::min(static_cast<int>(std::floor(x)), std::max(0, last - 1));
  const double a = cap_[static_cast<size_t>(k)], b = cap_[static_cast<size_t>(std::min(k + 1, last))];
  const double w = std::clamp(x - k, 0.0, 1.0);
  return std::sqrt(a * a + w * (b * b - a * a));
}

}  // namespace safecell::control
