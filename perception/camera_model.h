#pragma once
// A watcher's camera: pinhole intrinsics with OpenCV's distortion model
// (k1, k2, p1, p2, k3), a pose in the world, a resolution and a frame rate.
// Camera frame C (OpenCV's): z forward along the optical axis, x right, y down.

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace safecell::perception {

struct CameraConfig {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // p_WC, m
  Eigen::Vector3d look_at = Eigen::Vector3d::Zero();   // a world point on the optical axis
  int width = 640, height = 480;
  double fov_y_rad = 0.9;  // vertical field of view: fy = (height / 2) / tan(fov_y / 2)
  double cx = -1.0, cy = -1.0;  // principal point, px (-1: the image centre)
  Eigen::Matrix<double, 5, 1> distortion = Eigen::Matrix<double, 5, 1>::Zero();  // k1 k2 p1 p2 k3
  double fps = 30.0;
  // The lens's point-spread function: a Gaussian of this std, px (0: a
  // perfect lens). Applied by the image formation (image_noise.h).
  double psf_sigma_px = 0.0;
  // Samples per pixel along each axis, S: a pixel reads the mean of S x S
  // samples over its area (a sensor integrates over its pixels: edges are
  // anti-aliased); 1: one sample at the pixel's centre.
  int pixel_samples = 1;
};

// The camera that takes camera c's samples as its pixels: S times the
// resolution and the focal length, the principal point where each sample's
// centre falls (fine pixel S u + (S - 1) / 2 + j is the j-th sample of
// coarse pixel u), the same pose and distortion; pixel_samples 1.
CameraConfig SampleCameraConfig(const CameraConfig& c);

class CameraModel {
 public:
  explicit CameraModel(const CameraConfig& config);

  const CameraConfig& config() const { return config_; }
  const Eigen::Isometry3d& X_WC() const { return X_WC_; }
  const Eigen::Isometry3d& X_CW() const { return X_CW_; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }

  // Pixels of points given in the camera frame (z > 0), through OpenCV's
  // projectPoints with the distortion model. Far outside the field of view
  // the distortion polynomial is meaningless; points whose undistorted
  // normalized radius exceeds `max_radius` are projected without distortion
  // (they are off the image either way).
  void ProjectCamera(const std::vector<Eigen::Vector3d>& p_C, std::vector<Eigen::Vector2d>* uv) const;
  Eigen::Vector2d ProjectWorld(const Eigen::Vector3d& p_W) const;
  // The unit ray (world frame) through a pixel, distortion removed (undistortPoints).
  Eigen::Vector3d PixelRay_W(const Eigen::Vector2d& uv) const;
  double max_radius() const { return max_radius_; }

 private:
  CameraConfig config_;
  Eigen::Isometry3d X_WC_, X_CW_;
  double fx_, fy_, cx_, cy_, max_radius_;
};

}  // namespace safecell::perception
