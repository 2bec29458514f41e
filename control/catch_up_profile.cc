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
  // The dwells, as intervals of s: a sample within one table step of one
  // is held to the nominal rate (a dwell shorter than a step included).
  std::vector<std::pair<double, double>> dwells;
  for (int w = 0; w < static_cast<int>(path.waypoints().size()); ++w) {
    const double d = path.waypoints()[static_cast<size_t>(w)].dwell;
    if (d > 0.0) dwells.emplace_back(path.ArrivalS(w), path.ArrivalS(w) + d);
  }
  for (int k = 0; k < n; ++k) {
    const double s = k * step_;
    // No joint table: no catch-up faster than nominal (the rule needs the joints).
    double c = 1.0;
    if (!joints.use.empty()) {
      // The joints' share over [s - step, s + step], the samples that cover
      // it (the cap is interpolated between its samples: this covers every
      // s it applies to; the joints' rates are smooth along the quintic
      // timing, so their largest sample bounds them up to O(step^2)).
      const int j0 = std::clamp(static_cast<int>(std::floor((s - step_) / joints.step + 1e-9)), 0, last_u);
      const int j1 = std::clamp(static_cast<int>(std::ceil((s + step_) / joints.step - 1e-9)), 0, last_u);
      double u = 0.0;
      for (int j = j0; j <= j1; ++j) u = std::max(u, joints.use[static_cast<size_t>(j)]);
      c = u > 0.0 ? std::min(params.top_rate, params.joint_fraction / u) : params.top_rate;
    }
    for (const auto& [a, b] : dwells) {
      if (s + step_ > a && s - step_ < b) c = 1.0;
    }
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
