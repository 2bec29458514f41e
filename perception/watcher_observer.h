#pragma once
// The watchers: cameras that render the world, find the vest in their
// images, and together estimate the operator's chest. Per frame (each
// camera at its own rate): render -> sensor noise -> detection (pixels
// only) -> fusion (two-view triangulation after undistortion, or one ray
// against the chest-height prior) -> constant-acceleration Kalman filter.
// Every estimate carries its capture time and reaches the leader `latency`
// later, extrapolated to the leader's time by the filter's model. With no
// detection for `lost_after` the estimate is declared lost (valid = false).
// Cameras due at the same tick render and detect in parallel (one thread
// each beyond the first); each has its own buffers, so results do not
// depend on the scheduling.

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "perception/camera_model.h"
#include "perception/chest_tracker.h"
#include "perception/image_noise.h"
#include "perception/operator_observer.h"
#include "perception/renderer.h"
#include "perception/vest_detector.h"
#include "twin/cell_world.h"

namespace safecell::perception {

struct WatcherParams {
  std::vector<CameraConfig> cameras;
  NoiseParams noise;
  VestDetectorParams detector;
  TrackerParams tracker;
  double latency = 0.05;            // s, processing + network
  double lost_after = 0.5;          // s without a detection
  double chest_height_prior = 1.31; // m, for a single view
  double two_view_std = 0.02;       // m, measurement std with two views
  double one_view_std = 0.08;       // m, with one view (the height prior)
  std::uint64_t seed = 1;
};

struct WatcherStats {
  std::vector<long> frames, detections;  // per camera
  long fused_two = 0, fused_one = 0;
};

class WatcherObserver final : public OperatorObserver {
 public:
  // `world` is read for rendering only (its bodies and their current poses).
  WatcherObserver(const twin::CellWorld& world, const WatcherParams& params);

  control::OperatorEstimate Observe(double t, const twin::OperatorState& truth) override;
  const char* name() const override { return "watchers"; }

  int num_cameras() const { return static_cast<int>(cameras_.size()); }
  const CameraModel& camera(int i) const { return cameras_[static_cast<size_t>(i)]; }
  // Whether camera i saw the vest in its latest frame.
  bool detected(int i) const { return last_detection_[static_cast<size_t>(i)].found; }
  const VestDetection& last_detection(int i) const { return last_detection_[static_cast<size_t>(i)]; }
  const WatcherStats& stats() const { return stats_; }
  double last_capture_time() const { return delivered_.t_capture; }

  // Renders camera i at the world's current poses; `noisy` applies the
  // sensor model of frame `frame`.
  void RenderView(int i, bool noisy, long frame, RenderedImage* out);
  // Fuses one set of detections (one per camera, same capture time):
  // returns false when no camera saw the vest.
  bool Fuse(const std::vector<VestDetection>& detections, Eigen::Vector3d* p_W, Eigen::Matrix3d* R) const;

 private:
  struct Pending {
    double arrival = 0.0;
    control::OperatorEstimate estimate;
  };
  const twin::CellWorld& world_;
  WatcherParams params_;
  std::vector<CameraModel> cameras_;
  std::vector<Renderer> renderers_;  // one per camera: cameras render in parallel
  std::vector<RenderedImage> images_;
  // The floor and the stations never move: rendered once per camera, then
  // every frame draws the moving bodies over them.
  std::vector<RenderItem> static_items_;
  std::vector<RenderedImage> backgrounds_;
  std::vector<bool> have_background_;
  ImageNoise noise_;
  VestDetector detector_;
  ChestTracker tracker_;
  std::vector<RenderItem> items_;
  std::vector<double> next_frame_;
  std::vector<long> frame_index_;
  std::vector<VestDetection> last_detection_;
  double last_detection_time_ = -1e9;
  std::deque<Pending> queue_;
  control::OperatorEstimate delivered_;
  bool have_delivered_ = false;
  WatcherStats stats_;
  void BuildItems();
  void RenderInto(int i, bool noisy, long frame, RenderedImage* out);
  // The static part of camera i's view, rendered on first use. The cameras'
  // backgrounds are made before the threads start (see Observe).
  const RenderedImage* BackgroundOf(int i);
};

}  // namespace safecell::perception
