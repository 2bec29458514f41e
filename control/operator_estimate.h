#pragma once
// What the leader knows of the operator: the chest's position, velocity and
// acceleration as estimated by the watchers (or the truth, in ideal mode),
// with the time the estimate refers to and its uncertainty.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace safecell::control {

struct OperatorEstimate {
  bool valid = true;                      // false: the operator is lost (no recent detection)
  double t_capture = 0.0;                 // s, time the estimate refers to
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero();    // chest position, world
  Eigen::Vector3d v_WO = Eigen::Vector3d::Zero();    // m/s
  Eigen::Vector3d a_WO = Eigen::Vector3d::Zero();    // m/s^2
  Eigen::Matrix3d position_cov = Eigen::Matrix3d::Zero();  // m^2
};

// The sensing uncertainty Z_d of an estimate, as the shield verifies and the
// verdict judges it: k times the root of its position covariance's trace
// (its RMS error in 3-D), at least `floor`; +inf when the covariance is not
// finite.
inline double SensingUncertainty(const OperatorEstimate& estimate, double k, double floor) {
  const double trace = estimate.position_cov.trace();
  if (!std::isfinite(trace)) return std::numeric_limits<double>::infinity();
  return std::max(floor, k * std::sqrt(std::max(0.0, trace)));
}

}  // namespace safecell::control
