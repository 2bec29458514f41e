#pragma once
// Turning chest pixels into a world point: two views are triangulated (the
// midpoint of the common perpendicular of the two undistorted rays); one
// view meets the horizontal plane of the chest-height prior.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "perception/camera_model.h"

namespace safecell::perception {

// False when the rays are (nearly) parallel. *gap: their distance, m.
bool TriangulateMidpoint(const CameraModel& a, const Eigen::Vector2d& uv_a, const CameraModel& b,
                         const Eigen::Vector2d& uv_b, Eigen::Vector3d* p_W, double* gap = nullptr);
// False when the ray does not reach the plane z = height in front of the camera.
bool IntersectHeight(const CameraModel& c, const Eigen::Vector2d& uv, double height, Eigen::Vector3d* p_W);

// What one view's pixel says about a point p_W, as information (the inverse
// of a covariance, 1/m^2): a detection noise of sigma_px constrains the two
// directions across the ray by distance x sigma_px / f each, nothing along it.
Eigen::Matrix3d ViewInformation(const CameraModel& c, const Eigen::Vector3d& p_W, double sigma_px);
// The same for the ray through pixel uv (its direction, not p_W's): the
// information of "p lies on this ray" at p_W's range; J (p - o) = 0 on the
// ray, so sum_i J_i p = sum_i J_i o_i gives the point closest to all rays.
Eigen::Matrix3d RayInformation(const CameraModel& c, const Eigen::Vector2d& uv, const Eigen::Vector3d& p_W,
                               double sigma_px);
// The same with a std per image axis (sigma_px = (along u, along v)): the
// camera's x and y axes, each made square to the ray, constrained by
// distance x sigma / fx and distance x sigma / fy.
Eigen::Matrix3d RayInformation(const CameraModel& c, const Eigen::Vector2d& uv, const Eigen::Vector3d& p_W,
                               const Eigen::Vector2d& sigma_px);
// The covariance of the fused point from its views' summed information;
// one view adds the chest-height prior's 1 / height_std^2 along z (the ray
// meets that plane), so a shallow ray's error stretches along the floor.
Eigen::Matrix3d FusedCovariance(const Eigen::Matrix3d& information, int views, double height_std);

}  // namespace safecell::perception
