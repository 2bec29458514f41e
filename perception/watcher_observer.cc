#include "perception/watcher_observer.h"

#include "perception/fusion.h"

#include <cmath>
#include <thread>

namespace safecell::perception {

namespace {
// The noise of camera i's frame number `frame` (each camera its own stream).
long NoiseFrame(long frame, int i) { return frame * 16 + i; }
}  // namespace

WatcherObserver::WatcherObserver(const twin::CellWorld& world, const WatcherParams& params)
    : world_(world), params_(params), noise_(params.noise, params.seed), detector_(params.detector),
      tracker_(params.tracker) {
  for (const auto& c : params.cameras) cameras_.emplace_back(c);
  renderers_.resize(cameras_.size());
  images_.resize(cameras_.size());
  backgrounds_.resize(cameras_.size());
  have_background_.assign(cameras_.size(), false);
  next_frame_.assign(cameras_.size(), 0.0);
  frame_index_.assign(cameras_.size(), 0);
  last_detection_.resize(cameras_.size());
  stats_.frames.assign(cameras_.size(), 0);
  stats_.detections.assign(cameras_.size(), 0);
  delivered_.valid = false;
}

void WatcherObserver::BuildItems() {
  items_.clear();
  static_items_.clear();
  const auto& bodies = world_.bodies();
  for (size_t b = 0; b < bodies.size(); ++b) {
    const bool fixed = bodies[b].kind == twin::BodyKind::kFloor || bodies[b].kind == twin::BodyKind::kStation;
    (fixed ? static_items_ : items_).push_back({&bodies[b].mesh, bodies[b].X_WB, bodies[b].rgb, static_cast<int>(b) + 1});
  }
}

const RenderedImage* WatcherObserver::BackgroundOf(int i) {
  const size_t k = static_cast<size_t>(i);
  if (!have_background_[k]) {
    renderers_[k].Render(cameras_[k], static_items_, &backgrounds_[k]);
    have_background_[k] = true;
  }
  return &backgrounds_[k];
}

void WatcherObserver::RenderInto(int i, bool noisy, long frame, RenderedImage* out) {
  renderers_[static_cast<size_t>(i)].Render(cameras_[static_cast<size_t>(i)], items_, out, BackgroundOf(i));
  if (noisy) noise_.Apply(NoiseFrame(frame, i), &out->bgr);
}

void WatcherObserver::RenderView(int i, bool noisy, long frame, RenderedImage* out) {
  BuildItems();
  RenderInto(i, noisy, frame, out);
}

bool WatcherObserver::Fuse(const std::vector<VestDetection>& det, Eigen::Vector3d* p_W, Eigen::Matrix3d* R) const {
  std::vector<int> seen;
  for (size_t i = 0; i < det.size(); ++i)
    if (det[i].found) seen.push_back(static_cast<int>(i));
  if (seen.empty()) return false;
  if (seen.size() >= 2 &&
      TriangulateMidpoint(cameras_[static_cast<size_t>(seen[0])], det[static_cast<size_t>(seen[0])].uv,
                          cameras_[static_cast<size_t>(seen[1])], det[static_cast<size_t>(seen[1])].uv, p_W)) {
    *R = params_.two_view_std * params_.two_view_std * Eigen::Matrix3d::Identity();
    return true;
  }
  if (!IntersectHeight(cameras_[static_cast<size_t>(seen[0])], det[static_cast<size_t>(seen[0])].uv,
                       params_.chest_height_prior, p_W)) {
    return false;
  }
  *R = params_.one_view_std * params_.one_view_std * Eigen::Matrix3d::Identity();
  return true;
}

control::OperatorEstimate WatcherObserver::Observe(double t, const twin::OperatorState& /*truth*/) {
  // Frames due now: render, noise, detect (the cameras in parallel).
  std::vector<int> due;
  for (size_t i = 0; i < cameras_.size(); ++i) {
    if (t + 1e-9 >= next_frame_[i]) due.push_back(static_cast<int>(i));
  }
  const bool any_frame = !due.empty();
  std::vector<VestDetection> det(cameras_.size());
  if (any_frame) {
    BuildItems();
    for (int i : due) BackgroundOf(i);  // on this thread: the workers only read them
    auto work = [&](int i) {
      const size_t k = static_cast<size_t>(i);
      // Render; noise and search first the window around the last detection,
      // then (if the vest is not there) the rest of the image. Blur needs
      // the whole image at once.
      const long frame = NoiseFrame(frame_index_[k], i);
      renderers_[k].Render(cameras_[k], items_, &images_[k], BackgroundOf(i), /*with_mask=*/false);
      const bool windowed = last_detection_[k].found && params_.noise.motion_blur_px <= 1;
      cv::Rect window;
      if (windowed) {
        window = cv::Rect(static_cast<int>(last_detection_[k].uv.x()) - 120,
                          static_cast<int>(last_detection_[k].uv.y()) - 120, 240, 240);
        noise_.Apply(frame, &images_[k].bgr, &window);
        det[k] = detector_.Detect(images_[k].bgr, &window);
      }
      if (!det[k].found) {
        if (windowed) {
          noise_.ApplyOutside(frame, &images_[k].bgr, window);
        } else {
          noise_.Apply(frame, &images_[k].bgr);
        }
        det[k] = detector_.Detect(images_[k].bgr);
      }
    };
    std::vector<std::thread> threads;
    for (size_t n = 1; n < due.size(); ++n) threads.emplace_back(work, due[n]);
    work(due[0]);
    for (auto& th : threads) th.join();
    for (int i : due) {
      const size_t k = static_cast<size_t>(i);
      last_detection_[k] = det[k];
      ++stats_.frames[k];
      stats_.detections[k] += det[k].found;
      ++frame_index_[k];
      next_frame_[k] += 1.0 / cameras_[k].config().fps;
    }

    // Fuse this tick's views, update the filter, queue the estimate.
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    if (Fuse(det, &p, &R)) {
      tracker_.Update(t, p, R);
      last_detection_time_ = t;
      int n = 0;
      for (const auto& d : det) n += d.found;
      (n >= 2 ? stats_.fused_two : stats_.fused_one) += 1;
    }
    if (tracker_.initialized()) {
      Pending pend;
      pend.arrival = t + params_.latency;
      pend.estimate.t_capture = t;
      Eigen::Matrix<double, 9, 1> x;
      Eigen::Matrix<double, 9, 9> P;
      tracker_.PredictTo(t, &x, &P);
      pend.estimate.p_WO = x.head<3>();
      pend.estimate.v_WO = x.segment<3>(3);
      pend.estimate.a_WO = x.tail<3>();
      pend.estimate.position_cov = P.block<3, 3>(0, 0);
      pend.estimate.valid = t - last_detection_time_ <= params_.lost_after;
      queue_.push_back(pend);
    }
  }
  // Deliver what has arrived; the leader gets the newest, extrapolated to t.
  while (!queue_.empty() && queue_.front().arrival <= t + 1e-12) {
    delivered_ = queue_.front().estimate;
    have_delivered_ = true;
    queue_.pop_front();
  }
  control::OperatorEstimate out = delivered_;
  if (!have_delivered_) {
    out.valid = false;
    return out;
  }
  const double dt = t - delivered_.t_capture;
  out.p_WO = delivered_.p_WO + delivered_.v_WO * dt + 0.5 * delivered_.a_WO * dt * dt;
  out.v_WO = delivered_.v_WO + delivered_.a_WO * dt;
  out.valid = delivered_.valid && (t - last_detection_time_ <= params_.lost_after + params_.latency);
  return out;
}

}  // namespace safecell::perception
