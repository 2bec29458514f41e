#pragma once
// Turning chest pixels into a world point: two views are triangulated (the
// midpoint of the common perpendicular of the two undistorted rays); one
// view meets the horizontal plane of the chest-height prior.

#include <Eigen/Core>

#include "perception/camera_model.h"

namespace safecell::perception {

// False when the rays are (nearly) parallel. *gap: their distance, m.
bool TriangulateMidpoint(const CameraModel& a, const Eigen::Vector2d& uv_a, const CameraModel& b,
                         const Eigen::Vector2d& uv_b, Eigen::Vector3d* p_W, double* gap = nullptr);
// False when the ray does not reach the plane z = height in front of the camera.
bool IntersectHeight(const CameraModel& c, const Eigen::Vector2d& uv, double height, Eigen::Vector3d* p_W);

}  // namespace safecell::perception
