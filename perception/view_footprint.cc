#include "perception/view_footprint.h"

#include <algorithm>
#include <cmath>

namespace safecell::perception {

ViewFootprint PredictFootprint(const CameraModel& camera, const Eigen::Vector3d& p_chest_W,
                               const Eigen::Vector3d& semi_axes, const VestDetection& blob,
                               const CentroidBias& bias) {
  ViewFootprint out;
  const Eigen::Vector3d p_C = camera.X_CW() * p_chest_W;
  if (!(p_C.z() > 0.0)) return out;
  out.in_front = true;
  out.uv = camera.ProjectWorld(p_chest_W);
  const Eigen::Vector3d ray = p_chest_W - camera.X_WC().translation();
  const double range = ray.norm();
  const double sin_e = std::abs(ray.z()) / range, cos_e = std::sqrt(std::max(0.0, 1.0 - sin_e * sin_e));
  const double h_min = std::min(semi_axes.x(), semi_axes.y()), h_max = std::max(semi_axes.x(), semi_axes.y());
  auto vertical = [&](double h) { return std::sqrt(semi_axes.z() * semi_axes.z() * cos_e * cos_e + h * h * sin_e * sin_e); };
  const double f = std::sqrt(camera.fx() * camera.fy());
  const double px_per_m = f / p_C.z();
  out.half_height_px = vertical(h_min) * px_per_m;
  out.expected_area_px = M_PI * (h_min * px_per_m) * out.half_height_px;
  const double half_w = h_max * px_per_m, half_h = vertical(h_max) * px_per_m;
  out.radius_px = std::max(half_w, half_h);
  const CameraConfig& cfg = camera.config();
  out.cut_by_border = out.uv.x() - half_w < 0.0 || out.uv.x() + half_w > cfg.width || out.uv.y() - half_h < 0.0 ||
                      out.uv.y() + half_h > cfg.height;
  out.fill = out.expected_area_px > 0.0 ? std::clamp(blob.area_px / out.expected_area_px, 0.0, 1.0) : 0.0;
  out.height_fill = out.half_height_px > 0.0 ? blob.box.height / (2.0 * out.half_height_px) : 0.0;
  // A whole vest passes the colour test on kWholeFill of its ellipse or
  // more (its shaded rim falls below the detector's r_min); less is a vest
  // hidden in part. The centroid's offset grows with the share lost
  // (CentroidBias, measured).
  out.partial = out.fill < kWholeFill || out.cut_by_border;
  out.bias_px = bias.Std(out.radius_px, out.fill, out.height_fill, out.half_height_px);
  // Cut by the border, the lost part is known: the footprint's overflow c
  // beyond the edge. The rest's centroid moves by at most 0.6 c along the
  // cut axis (a half disc, c = R: 0.42 R), and never by more than R.
  if (out.cut_by_border) {
    const double over_x = std::max({0.0, half_w - out.uv.x(), out.uv.x() + half_w - cfg.width});
    const double over_y = std::max({0.0, half_h - out.uv.y(), out.uv.y() + half_h - cfg.height});
    out.bias_px.x() = std::max(out.bias_px.x(), std::min(out.radius_px, 0.6 * over_x));
    out.bias_px.y() = std::max(out.bias_px.y(), std::min(out.radius_px, 0.6 * over_y));
  }
  return out;
}

}  // namespace safecell::perception
