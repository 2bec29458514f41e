// WatcherObserver's image formation, per camera: the static background
// (rendered once), the moving bodies' pose history (motion blur), the colour
// draw of a region, the fixed solids between a camera and a point, and the
// frame formed by the sensor (PSF, EMVA noise) in a file of its own (the
// watcher's other stages are in watcher_observer.cc).
#include "perception/watcher_observer.h"

#include <algorithm>
#include <cmath>

namespace safecell::perception {

const RenderedImage* WatcherObserver::BackgroundOf(int i) {
  const size_t k = static_cast<size_t>(i);
  if (!have_background_[k]) {
    renderers_[k].Render(cameras_[k], static_items_, &backgrounds_[k]);
    if (sample_cameras_[k]) renderers_[k].Render(*sample_cameras_[k], static_items_, &sample_backgrounds_[k]);
    have_background_[k] = true;
  }
  return &backgrounds_[k];
}

void WatcherObserver::RecordPoses(double t) {
  poses_now_.clear();
  for (const twin::WorldBody& b : world_.bodies()) {
    if (b.kind != twin::BodyKind::kFloor && b.kind != twin::BodyKind::kStation) poses_now_.push_back(b.X_WB);
  }
  history_.Record(t, poses_now_, keep_s_ + 1e-6);
}

void WatcherObserver::DrawColour(int i, const RenderRegion* region, bool with_mask, RenderedImage* out) {
  const size_t k = static_cast<size_t>(i);
  const RenderedImage* background = BackgroundOf(i);
  // Blur only at the poses last recorded (RenderView may come after the world moved on).
  bool blur = params_.sensor.motion_blur && !history_.empty() && history_.newest_poses().size() == items_.size();
  for (size_t n = 0; blur && n < items_.size(); ++n) blur = items_[n].X_WB.matrix() == history_.newest_poses()[n].matrix();
  std::vector<cv::Rect>* bounds = blur ? &item_bounds_[k] : nullptr;
  const auto pose = [this](size_t n, double s) { return history_.At(n, s); };
  const double exposure_s = 1e-3 * exposure_ms_[k];
  blur_now_[k] = MotionBlurStats{};
  if (!sample_cameras_[k]) {
    renderers_[k].Render(cameras_[k], items_, out, background, with_mask, region, bounds);
    if (blur) {
      blur_now_[k] = blur_[k].Apply(cameras_[k], 1, items_, *bounds, pose, history_.newest(), exposure_s, *background,
                                    region, &out->bgr);
    }
    return;
  }
  // S x S samples per pixel: the samples drawn (the region's own samples
  // only, for a partial render), then each pixel their mean; depth and mask
  // (when asked for) from one sample at each pixel's centre, the coarse render.
  const int S = cameras_[k].config().pixel_samples;
  const RenderRegion sampled = region ? region->Sampled(S) : RenderRegion{};
  renderers_[k].Render(*sample_cameras_[k], items_, &samples_[k], &sample_backgrounds_[k], /*with_mask=*/false,
                       region ? &sampled : nullptr, bounds);
  if (with_mask) {
    renderers_[k].Render(cameras_[k], items_, out, background, true, region);
  } else if (!region || out->bgr.size() != background->bgr.size()) {
    background->bgr.copyTo(out->bgr);
    background->depth.copyTo(out->depth);
    out->instance.release();
  }  // else: a partial frame; the pixels outside the region are not read
  AverageSamples(samples_[k].bgr, S, &out->bgr, region);
  if (blur) {
    blur_now_[k] = blur_[k].Apply(*sample_cameras_[k], S, items_, *bounds, pose, history_.newest(), exposure_s,
                                  sample_backgrounds_[k], region, &out->bgr);
  }
}

int WatcherObserver::StaticBlocker(int i, const Eigen::Vector3d& p_W) const {
  const size_t k = static_cast<size_t>(i);
  if (!have_background_[k]) return -1;
  const CameraModel& cam = cameras_[k];
  const double z = (cam.X_CW() * p_W).z();
  if (z <= 0.0) return -1;
  const Eigen::Vector2d uv = cam.ProjectWorld(p_W);
  const int u = static_cast<int>(std::floor(uv.x())), v = static_cast<int>(std::floor(uv.y()));
  const RenderedImage& bg = backgrounds_[k];
  if (u < 0 || v < 0 || u >= bg.depth.cols || v >= bg.depth.rows) return -1;
  // In front by more than 5 cm (the static depth's own rasterization error is far below).
  if (!(static_cast<double>(bg.depth.at<float>(v, u)) < z - 0.05)) return -1;
  const int body = static_cast<int>(bg.instance.at<uint16_t>(v, u)) - 1;
  if (body < 0 || world_.bodies()[static_cast<size_t>(body)].kind != twin::BodyKind::kStation) return -1;
  return body;
}

void WatcherObserver::RenderInto(int i, bool noisy, long frame, RenderedImage* out, const RenderRegion* region) {
  DrawColour(i, region, /*with_mask=*/true, out);
  if (noisy) {
    cv::Mat formed;
    noise_.Form(NoiseFrame(frame, i), params_.cameras[static_cast<size_t>(i)].psf_sigma_px,
                exposure_ms_[static_cast<size_t>(i)], out->bgr, &formed);
    out->bgr = formed;
  }
}

void WatcherObserver::RenderView(int i, bool noisy, long frame, RenderedImage* out, const RenderRegion* region) {
  BuildItems();
  RenderInto(i, noisy, frame, out, region);
}

}  // namespace safecell::perception
