#pragma once
// Data association for persons in look-alike vests: which blob of an image
// belongs to which track. A track's predicted chest point projects into the
// image with a pixel covariance (the projection's Jacobian carrying the
// track's position covariance, plus the detection noise); a blob within the
// chi-square gate of that covariance is a candidate, and the assignment of
// blobs to tracks minimizes the sum of squared Mahalanobis distances, a
// track without a blob paying the gate (optimal: every assignment is tried
// for up to 7 tracks; beyond, nearest first).

#include <Eigen/Core>
#include <vector>

#include "perception/camera_model.h"

namespace safecell::perception {

// chi^2 with 2 degrees of freedom at 99.9 %.
inline constexpr double kPixelGate2 = 13.82;

// The squared Mahalanobis distance of pixel `uv` from the projection of
// p_W with position covariance P_W (m^2), detection noise sigma_px; +inf
// when p_W is behind the camera.
double PixelMahalanobis2(const CameraModel& camera, const Eigen::Vector3d& p_W, const Eigen::Matrix3d& P_W,
                         const Eigen::Vector2d& uv, double sigma_px);

// cost[r][c] (inf: not allowed) -> for each row its column, or -1, each
// column used at most once, minimizing the total with `unassigned` per
// unassigned row.
std::vector<int> AssignMinCost(const std::vector<std::vector<double>>& cost, double unassigned);

}  // namespace safecell::perception
