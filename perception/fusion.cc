#include "perception/fusion.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace safecell::perception {

bool TriangulateMidpoint(const CameraModel& a, const Eigen::Vector2d& uv_a, const CameraModel& b,
                         const Eigen::Vector2d& uv_b, Eigen::Vector3d* p_W, double* gap) {
  const Eigen::Vector3d oa = a.X_WC().translation(), ob = b.X_WC().translation();
  const Eigen::Vector3d da = a.PixelRay_W(uv_a), db = b.PixelRay_W(uv_b);
  const Eigen::Vector3d w = oa - ob;
  const double A = da.dot(da), B = da.dot(db), C = db.dot(db), D = da.dot(w), E = db.dot(w);
  const double den = A * C - B * B;
  if (std::abs(den) < 1e-9) return false;
  const double sa = (B * E - C * D) / den, sb = (A * E - B * D) / den;
  const Eigen::Vector3d pa = oa + sa * da, pb = ob + sb * db;
  *p_W = 0.5 * (pa + pb);
  if (gap) *gap = (pa - pb).norm();
  return sa > 0.0 && sb > 0.0;
}

bool IntersectHeight(const CameraModel& c, const Eigen::Vector2d& uv, double height, Eigen::Vector3d* p_W) {
  const Eigen::Vector3d o = c.X_WC().translation(), d = c.PixelRay_W(uv);
  if (std::abs(d.z()) < 1e-6) return false;
  const double s = (height - o.z()) / d.z();
  if (s <= 0.0) return false;
  *p_W = o + s * d;
  return true;
}

namespace {

// Information across the unit direction r at `range` (m) for a pixel noise
// sigma_px: distance x sigma_px / f in each of the two directions across it.
Eigen::Matrix3d AcrossRay(const CameraModel& c, const Eigen::Vector3d& r, double range, double sigma_px) {
  const double s = range * sigma_px / std::sqrt(c.fx() * c.fy());  // m across the ray
  return (Eigen::Matrix3d::Identity() - r * r.transpose()) / (s * s);
}

}  // namespace

Eigen::Matrix3d ViewInformation(const CameraModel& c, const Eigen::Vector3d& p_W, double sigma_px) {
  const Eigen::Vector3d ray = p_W - c.X_WC().translation();
  const double d = ray.norm();
  return AcrossRay(c, ray / d, d, sigma_px);
}

Eigen::Matrix3d RayInformation(const CameraModel& c, const Eigen::Vector2d& uv, const Eigen::Vector3d& p_W,
                               double sigma_px) {
  return AcrossRay(c, c.PixelRay_W(uv), (p_W - c.X_WC().translation()).norm(), sigma_px);
}

Eigen::Matrix3d RayInformation(const CameraModel& c, const Eigen::Vector2d& uv, const Eigen::Vector3d& p_W,
                               const Eigen::Vector2d& sigma_px) {
  const Eigen::Vector3d r = c.PixelRay_W(uv).normalized();
  const double range = (p_W - c.X_WC().translation()).norm();
  // The image's u axis square to the ray, and the direction square to both.
  const Eigen::Vector3d x_W = c.X_WC().linear().col(0);
  const Eigen::Vector3d e_u = (x_W - x_W.dot(r) * r).normalized();
  const Eigen::Vector3d e_v = r.cross(e_u);
  const double s_u = range * sigma_px.x() / c.fx(), s_v = range * sigma_px.y() / c.fy();  // m across the ray
  return e_u * e_u.transpose() / (s_u * s_u) + e_v * e_v.transpose() / (s_v * s_v);
}

Eigen::Matrix3d FusedCovariance(const Eigen::Matrix3d& information, int views, double height_std) {
  Eigen::Matrix3d J = information;
  if (views == 1) J(2, 2) += 1.0 / (height_std * height_std);
  Eigen::Matrix3d cov = J.ldlt().solve(Eigen::Matrix3d::Identity());
  return 0.5 * (cov + cov.transpose());
}

}  // namespace safecell::perception
