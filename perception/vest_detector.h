#pragma once
// Finds a person in an image from its pixels only: the high-visibility
// vest's colour (a hue test on the BGR channels in one pass: an orange
// pixel has a bright red, a green at 25-70 % of it and almost no blue; a
// yellow one a bright green, a red at 55-95 % of it and almost no blue),
// cleaned up morphologically, connected components, the largest plausible
// blob; its centroid, over the blob and its rim with each pixel weighted by
// how well it passes the colour test (sub-pixel), is the chest pixel. An occluded vest gives a smaller
// blob or none. One detector per vest colour: the colour is the person's
// identity in the image.

#include <opencv2/core.hpp>
#include <vector>

#include <Eigen/Core>

#include "twin/human_body.h"

namespace safecell::perception {

struct VestDetectorParams {
  // Channels as OpenCV orders them (0 B, 1 G, 2 R). The orange vest is RGB
  // (1.0, 0.45, 0.0), shaded: G / R ~ 0.45, B / R ~ 0; the yellow one
  // (0.8, 1.0, 0.0): R / G ~ 0.8, B / G ~ 0 (ForVest).
  int key = 2, second = 1, third = 0;   // the brightest channel, and the two others
  int r_min = 30;                       // the key channel's minimum (DN): darker pixels carry no reliable hue
  double g_lo = 0.25, g_hi = 0.70;      // second / key
  double b_hi = 0.30;                   // third / key
  int min_area_px = 25;  // smaller blobs are noise or a sliver of vest
  int open_px = 3;       // morphological opening (removes speckle), then closing
  static VestDetectorParams ForVest(twin::Vest vest);
};

struct VestDetection {
  bool found = false;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // chest pixel (blob centroid)
  int area_px = 0;
  cv::Rect box;   // the blob's bounding box, image pixels
  int blobs = 0;  // plausible blobs seen
};

class VestDetector {
 public:
  explicit VestDetector(const VestDetectorParams& params = {}) : params_(params) {}
  // Searches the whole image, or only `window` (clipped to the image) when
  // given: a watcher looks first where it saw the vest last.
  // `passing`, when given, receives the box of the pixels that pass the
  // colour test (image pixels; empty when none does), blob or not.
  VestDetection Detect(const cv::Mat& bgr, const cv::Rect* window = nullptr, cv::Rect* passing = nullptr) const;
  // Every plausible blob (persons in look-alike vests: the watchers
  // associate them with their tracks), in no particular order.
  std::vector<VestDetection> DetectAll(const cv::Mat& bgr, const cv::Rect* window = nullptr,
                                       cv::Rect* passing = nullptr) const;
  // How far beyond a blob's box the clean-up and the rim reach (px): a
  // window edge closer than this may have cut the blob.
  int reach_px() const { return 2 * params_.open_px + 2; }

 private:
  VestDetectorParams params_;
};

}  // namespace safecell::perception
