#include "perception/motion_blur.h"

#include <algorithm>
#include <cmath>

namespace safecell::perception {

void PoseHistory::Record(double t, const std::vector<Eigen::Isometry3d>& X_WB, double keep_s) {
  if (!samples_.empty() && samples_.back().t >= t) {
    samples_.back().X_WB = X_WB;  // the same tick again
    return;
  }
  // Reuse a forgotten sample's storage.
  Sample s;
  while (samples_.size() >= 2 && samples_[1].t <= t - keep_s) {
    s = std::move(samples_.front());
    samples_.pop_front();
  }
  s.t = t;
  s.X_WB = X_WB;
  samples_.push_back(std::move(s));
}

Eigen::Isometry3d PoseHistory::At(size_t b, double s) const {
  if (s <= samples_.front().t) return samples_.front().X_WB[b];
  if (s >= samples_.back().t) return samples_.back().X_WB[b];
  // The first sample after s (few samples: a linear search from the end).
  size_t hi = samples_.size() - 1;
  while (samples_[hi - 1].t > s) --hi;
  const Sample &a = samples_[hi - 1], &c = samples_[hi];
  const double w = (s - a.t) / (c.t - a.t);
  const Eigen::Isometry3d &X_a = a.X_WB[b], &X_c = c.X_WB[b];
  if (X_a.matrix() == X_c.matrix()) return X_a;  // still: the pose itself, to the bit
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(X_a.linear()).slerp(w, Eigen::Quaterniond(X_c.linear())).toRotationMatrix();
  X.translation() = (1.0 - w) * X_a.translation() + w * X_c.translation();
  return X;
}

double MotionBlur::Motion(const CameraModel& camera, const twin::MeshSet& mesh, const Eigen::Isometry3d& X_a,
                          const Eigen::Isometry3d& X_b) {
  auto found = boxes_.find(&mesh);
  if (found == boxes_.end()) found = boxes_.emplace(&mesh, mesh.BoundingBox()).first;
  const Eigen::AlignedBox3d& box = found->second;
  if (box.isEmpty()) return 0.0;
  const Eigen::Isometry3d X_Ca = camera.X_CW() * X_a, X_Cb = camera.X_CW() * X_b;
  constexpr double kNear = 0.05;  // m, the renderer's near plane
  double worst = 0.0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    const Eigen::Vector3d p = X_Ca * corner, q = X_Cb * corner;
    if (p.z() <= kNear || q.z() <= kNear) continue;
    const double du = camera.fx() * (p.x() / p.z() - q.x() / q.z());
    const double dv = camera.fy() * (p.y() / p.z() - q.y() / q.z());
    worst = std::max(worst, std::hypot(du, dv));
  }
  return worst;
}

MotionBlurStats MotionBlur::Apply(const CameraModel& camera, int S, const std::vector<RenderItem>& items,
                                  const std::vector<cv::Rect>& bounds,
                                  const std::function<Eigen::Isometry3d(size_t, double)>& pose, double t,
                                  double exposure_s, const RenderedImage& background, const RenderRegion* region,
                                  cv::Mat* bgr) {
  MotionBlurStats stats;
  if (!(exposure_s > 0.0) || items.empty()) return stats;
  // Which bodies move by more than a step over the exposure, and how far the farthest does.
  std::vector<size_t> moving;
  const double t0 = t - exposure_s;
  for (size_t n = 0; n < items.size(); ++n) {
    const Eigen::Isometry3d X_0 = pose(n, t0);
    if (X_0.matrix() == items[n].X_WB.matrix()) continue;  // still
    const double m = Motion(camera, *items[n].mesh, items[n].X_WB, X_0) / S;
    if (m <= step_px_) continue;
    moving.push_back(n);
    stats.motion_px = std::max(stats.motion_px, m);
  }
  if (moving.empty()) return stats;
  const int K = static_cast<int>(std::min<double>(kMaxSubframes, std::ceil(stats.motion_px / step_px_)));
  std::vector<double> when(static_cast<size_t>(K));
  for (int j = 0; j < K; ++j) when[static_cast<size_t>(j)] = t - exposure_s * (j + 0.5) / K;

  // The footprint: every pixel a moving body covers at t or in a sub-frame,
  // grown to whole pixels of the image (S x S samples each).
  const cv::Rect image(0, 0, camera.config().width, camera.config().height);
  cv::Rect F;
  for (size_t n : moving) F |= bounds[n];
  // The moving bodies at each sub-frame's poses (sub-frame j: posed_[j * |moving|, ...)).
  posed_.clear();
  for (double s : when) {
    for (size_t n : moving) {
      posed_.push_back(items[n]);
      posed_.back().X_WB = pose(n, s);
    }
  }
  renderer_.Footprints(camera, posed_, &sub_bounds_);
  for (const cv::Rect& b : sub_bounds_) F |= b;
  F &= image;
  if (F.empty()) return stats;
  const int x0 = F.x / S * S, y0 = F.y / S * S;
  F = cv::Rect(x0, y0, (F.x + F.width - x0 + S - 1) / S * S, (F.y + F.height - y0 + S - 1) / S * S) & image;
  // The other bodies that can touch it (at their poses at t).
  role_.assign(items.size(), kCulled);
  for (size_t n : moving) role_[n] = kMoving;
  for (size_t n = 0; n < items.size(); ++n) {
    if (role_[n] == kCulled && (bounds[n] & F).area() > 0) role_[n] = kStill;
  }

  RenderRegion sub_region;
  if (region) {
    sub_region = region->Sampled(S);
    sub_region.rect &= F;
  } else {
    sub_region.rect = F;
    sub_region.run = 0;  // no grid
  }
  acc_.create(F.height, F.width, CV_32SC3);
  acc_.setTo(cv::Scalar::all(0));
  // The still bodies once, over the static scene (in the items' order);
  // each sub-frame draws the moving ones over them.
  sub_items_.clear();
  for (size_t n = 0; n < items.size(); ++n)
    if (role_[n] == kStill) sub_items_.push_back(items[n]);
  renderer_.Render(camera, sub_items_, &still_, &background, /*with_mask=*/false, &sub_region);
  for (size_t j = 0; j < when.size(); ++j) {
    const auto first = posed_.begin() + static_cast<std::ptrdiff_t>(j * moving.size());
    sub_items_.assign(first, first + static_cast<std::ptrdiff_t>(moving.size()));
    renderer_.Render(camera, sub_items_, &sub_, &still_, /*with_mask=*/false, &sub_region);
    for (int y = 0; y < F.height; ++y) {
      const auto* from = sub_.bgr.ptr<cv::Vec3b>(F.y + y) + F.x;
      auto* sum = acc_.ptr<cv::Vec3i>(y);
      for (int x = 0; x < F.width; ++x)
        for (int c = 0; c < 3; ++c) sum[x][c] += from[x][c];
    }
  }

  // Each pixel of the image in the footprint (and the region): the mean of its K x S x S samples.
  const cv::Rect Fc(F.x / S, F.y / S, F.width / S, F.height / S);
  const int n_samples = K * S * S;
  for (int y = Fc.y; y < Fc.y + Fc.height; ++y) {
    const bool row_on_grid = region && region->has_grid() && region->OnGrid(y);
    auto* out = bgr->ptr<cv::Vec3b>(y);
    for (int x = Fc.x; x < Fc.x + Fc.width; ++x) {
      if (region && !region->rect.contains(cv::Point(x, y)) && !(row_on_grid && region->OnGrid(x))) continue;
      int sum[3] = {0, 0, 0};
      for (int j = 0; j < S; ++j) {
        const auto* row = acc_.ptr<cv::Vec3i>(S * y - F.y + j) + (S * x - F.x);
        for (int i = 0; i < S; ++i)
          for (int c = 0; c < 3; ++c) sum[c] += row[i][c];
      }
      for (int c = 0; c < 3; ++c) out[x][c] = static_cast<uchar>((sum[c] + n_samples / 2) / n_samples);
    }
  }
  stats.subframes = K;
  stats.bodies = static_cast<int>(moving.size());
  stats.footprint = Fc;
  return stats;
}

}  // namespace safecell::perception
