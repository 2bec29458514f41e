#include "perception/camera_model.h"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <stdexcept>

namespace safecell::perception {

CameraModel::CameraModel(const CameraConfig& c) : config_(c) {
  const Eigen::Vector3d z = (c.look_at - c.position).normalized();
  if (!(z.allFinite())) throw std::invalid_argument("camera '" + c.name + "': look_at equals position");
  // x right = z x up(world) for a camera looking down into the cell; y down.
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  X_WC_.setIdentity();
  X_WC_.linear() << x, y, z;
  X_WC_.translation() = c.position;
  X_CW_ = X_WC_.inverse();
  fy_ = 0.5 * c.height / std::tan(0.5 * c.fov_y_rad);
  if (c.pixel_samples < 1) throw std::invalid_argument("camera '" + c.name + "': pixel_samples must be >= 1");
  fx_ = fy_;
  cx_ = c.cx >= 0.0 ? c.cx : 0.5 * c.width;
  cy_ = c.cy >= 0.0 ? c.cy : 0.5 * c.height;
  // Normalized radius of the image corners, with a margin.
  max_radius_ = 1.5 * std::hypot(std::max(cx_, c.width - cx_) / fx_, std::max(cy_, c.height - cy_) / fy_);
}

void CameraModel::ProjectCamera(const std::vector<Eigen::Vector3d>& p_C, std::vector<Eigen::Vector2d>* uv) const {
  std::vector<cv::Point3d> obj;
  obj.reserve(p_C.size());
  for (const auto& p : p_C) obj.emplace_back(p.x(), p.y(), p.z());
  const cv::Matx33d K(fx_, 0, cx_, 0, fy_, cy_, 0, 0, 1);
  const auto& d = config_.distortion;
  const cv::Matx<double, 1, 5> dist(d(0), d(1), d(2), d(3), d(4));
  std::vector<cv::Point2d> img;
  if (!obj.empty()) cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, img);
  uv->resize(p_C.size());
  const double r2_max = max_radius_ * max_radius_;
  for (size_t i = 0; i < p_C.size(); ++i) {
    const double xn = p_C[i].x() / p_C[i].z(), yn = p_C[i].y() / p_C[i].z();
    if (xn * xn + yn * yn > r2_max) {  // (hypot's care for overflow is not needed at these radii, and cost 2 % of a run)
      (*uv)[i] = Eigen::Vector2d(fx_ * xn + cx_, fy_ * yn + cy_);
    } else {
      (*uv)[i] = Eigen::Vector2d(img[i].x, img[i].y);
    }
  }
}

Eigen::Vector2d CameraModel::ProjectWorld(const Eigen::Vector3d& p_W) const {
  std::vector<Eigen::Vector2d> uv;
  ProjectCamera({X_CW_ * p_W}, &uv);
  return uv[0];
}

Eigen::Vector3d CameraModel::PixelRay_W(const Eigen::Vector2d& uv) const {
  const cv::Matx33d K(fx_, 0, cx_, 0, fy_, cy_, 0, 0, 1);
  const auto& d = config_.distortion;
  const cv::Matx<double, 1, 5> dist(d(0), d(1), d(2), d(3), d(4));
  std::vector<cv::Point2d> in{cv::Point2d(uv.x(), uv.y())}, out;
  cv::undistortPoints(in, out, K, dist, cv::noArray(), cv::noArray(),
                          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-12));
  return (X_WC_.linear() * Eigen::Vector3d(out[0].x, out[0].y, 1.0)).normalized();
}

CameraConfig SampleCameraConfig(const CameraConfig& c) {
  const CameraModel coarse(c);
  const int S = c.pixel_samples;
  CameraConfig f = c;
  f.width = S * c.width;
  f.height = S * c.height;  // the same vertical field of view: fy times S
  f.cx = S * coarse.cx() + 0.5 * (S - 1);
  f.cy = S * coarse.cy() + 0.5 * (S - 1);
  f.pixel_samples = 1;
  return f;
}

}  // namespace safecell::perception
