#pragma once
// Geometry the tests check the twin against, written independently of it.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>

namespace safecell::testing {

// Whether the segment a-b passes through the box (slabs).
inline bool SegmentHitsBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::AlignedBox3d& box) {
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 3; ++k) {
    const double d = b[k] - a[k];
    if (std::abs(d) < 1e-12) {
      if (a[k] < box.min()[k] || a[k] > box.max()[k]) return false;
      continue;
    }
    double lo = (box.min()[k] - a[k]) / d, hi = (box.max()[k] - a[k]) / d;
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
  }
  return t0 <= t1;
}

}  // namespace safecell::testing
