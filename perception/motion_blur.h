#pragma once
// Motion blur over the exposure. A global-shutter pixel integrates its light
// over the exposure [t - e, t]; a body that moves meanwhile smears along its
// image motion. The frame at t is drawn as usual; then, when some body's
// image moves by more than `step_px` over the exposure (its bounding box's
// corners, through the pinhole), the colour of every pixel in the box of
// what such bodies cover at t or during the exposure (the footprint: whole
// pixels of the image when it has several samples each) is the mean of K
// sub-frames drawn at the midpoints of K equal slices of the exposure,
// K = ceil(largest motion / step_px) (at most kMaxSubframes): the bodies
// that move so at their poses then, every other body at its pose at t.
// A sub-frame draws only the footprint and only the bodies that can touch it
// (their footprints, Renderer::Render's item_bounds, are conservative: no
// pixel of an item lies outside its projected vertices' box): the still ones
// once, then the moving ones at each sub-frame's poses over them. So a
// pixel comes out as a whole-image sub-frame that draws the still bodies
// first gives it (the order matters only where a moving and a still surface
// meet at the same depth, to the last bit), and a region's pixels as the
// whole image's. Depth and mask stay those of the frame at t (the truth then).
// Not modelled: the rolling shutter (the cameras are global-shutter) and the
// blur of bodies moving by `step_px` or less (half a pixel by default: see
// SensorParams::motion_blur_step_px).

#include <Eigen/Geometry>
#include <deque>
#include <functional>
#include <unordered_map>
#include <vector>

#include "perception/renderer.h"

namespace safecell::perception {

// The poses of a list of bodies over the last moments (one sample per tick).
class PoseHistory {
 public:
  // The bodies' poses at t (later than every earlier sample's t; a sample
  // at the same t replaces the last). What lies more than keep_s before t
  // is forgotten, but for one sample at or before t - keep_s.
  void Record(double t, const std::vector<Eigen::Isometry3d>& X_WB, double keep_s);
  bool empty() const { return samples_.empty(); }
  double newest() const { return samples_.back().t; }
  const std::vector<Eigen::Isometry3d>& newest_poses() const { return samples_.back().X_WB; }
  // Body b's pose at time s, between the samples round it (the translation
  // linearly, the rotation by slerp); before the oldest sample, the oldest
  // (the bodies stood still before the record began); after the newest, the newest.
  Eigen::Isometry3d At(size_t b, double s) const;

 private:
  struct Sample {
    double t = 0.0;
    std::vector<Eigen::Isometry3d> X_WB;
  };
  std::deque<Sample> samples_;
};

struct MotionBlurStats {
  int subframes = 0;    // 0: nothing moved by more than step_px, the frame at t kept
  int bodies = 0;       // the items drawn at their sub-frame poses
  double motion_px = 0.0;  // the largest image motion over the exposure, pixels of the image
  cv::Rect footprint;   // the pixels replaced (those of `region` within it), pixels of the image
};

class MotionBlur {
 public:
  static constexpr int kMaxSubframes = 16;
  explicit MotionBlur(double step_px = 0.5) : step_px_(step_px) {}

  // `camera` draws `samples` x `samples` samples per pixel of the image
  // `bgr` (a sample camera when samples > 1, SampleCameraConfig); `items`
  // are the moving bodies at their poses at t and `bounds` their footprints
  // in that frame (Render's item_bounds, the camera's pixels);
  // `pose(n, s)` is item n's pose at time s; `background` the static scene
  // in the camera's pixels. Replaces the blurred pixels of `bgr` (all, or
  // `region`'s: a region of the image, as RenderRegion says).
  MotionBlurStats Apply(const CameraModel& camera, int samples, const std::vector<RenderItem>& items,
                        const std::vector<cv::Rect>& bounds,
                        const std::function<Eigen::Isometry3d(size_t, double)>& pose, double t, double exposure_s,
                        const RenderedImage& background, const RenderRegion* region, cv::Mat* bgr);

  // The image motion of a body over the exposure: the largest displacement
  // (pixels of `camera`) of its mesh's bounding-box corners between the
  // poses X_a and X_b, through the pinhole (corners at or behind the near
  // plane in either pose are left out).
  double Motion(const CameraModel& camera, const twin::MeshSet& mesh, const Eigen::Isometry3d& X_a,
                const Eigen::Isometry3d& X_b);

 private:
  double step_px_;
  Renderer renderer_;
  RenderedImage still_, sub_;  // the still bodies over the static scene; a sub-frame
  cv::Mat acc_;  // CV_32SC3 over the footprint: the sub-frames' sum
  std::vector<RenderItem> posed_, sub_items_;  // the moving bodies at every sub-frame's poses; one draw's items
  enum Role : char { kCulled, kMoving, kStill };  // per item: left out of the sub-frames, posed at each, or at t
  std::vector<char> role_;
  std::vector<cv::Rect> sub_bounds_;
  std::unordered_map<const twin::MeshSet*, Eigen::AlignedBox3d> boxes_;
};

}  // namespace safecell::perception
