#pragma once
// How far any point of a rigid body can have moved between two poses: the
// validation's motion bound (sim/validation_stage.h), tested on its own.
//
// A point p_B at distance r <= rho from the body origin moves from X0 p_B to
// X1 p_B, by (o1 - o0) + R0 (R p_B - p_B) with R = R0^T R1. A rotation by
// theta moves a point at distance r_perp from its axis along a chord of
// 2 r_perp sin(theta / 2) <= 2 rho sin(theta / 2), and
// 4 sin^2(theta / 2) = 2 (1 - cos theta) = 3 - trace(R). So
//   |d p| <= |o1 - o0| + rho sqrt(3 - trace(R0^T R1)),
// exact for the farthest point when the translation and the chord align,
// and never looser than the arc (theta rho) that an angle-axis bound gives.
// trace(R0^T R1) is the sum of the elementwise products of R0 and R1 (no
// product, no angle): a few multiplications instead of an atan2.
//
// Rounding: trace is summed from 9 products of entries in [-1, 1], so its
// error is at most ~9 eps (2e-15); kTraceSlack (1e-14) inside the root covers
// it, so a tiny rotation is never bounded by zero: the bound's own slack is
// at most rho sqrt(1e-14) = 1e-7 rho per pose pair.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace safecell::sim {

inline constexpr double kTraceSlack = 1e-14;

// A bound on the displacement of every point within `rho` of the body
// origin between the poses X0 and X1 (m); +inf when a pose is not finite.
inline double RigidDisplacementBound(const Eigen::Isometry3d& X0, const Eigen::Isometry3d& X1, double rho) {
  const double gap = 3.0 - X0.linear().cwiseProduct(X1.linear()).sum();
  if (!std::isfinite(gap)) return std::numeric_limits<double>::infinity();  // max(0, NaN) would be 0
  const double chord = std::sqrt(std::max(0.0, gap) + kTraceSlack);
  const double delta = (X1.translation() - X0.translation()).norm() + rho * chord;
  return std::isfinite(delta) ? delta : std::numeric_limits<double>::infinity();
}

}  // namespace safecell::sim
