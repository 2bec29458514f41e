#pragma once
// Finds the operator in an image from its pixels only: the high-visibility
// vest's colour in HSV, cleaned up morphologically, connected components,
// the largest plausible blob; its centroid is the chest pixel. An occluded
// vest gives a smaller blob (reported as partial) or none.

#include <opencv2/core.hpp>

#include <Eigen/Core>

namespace safecell::perception {

struct VestDetectorParams {
  // OpenCV HSV: H in [0, 180). The vest is RGB (1.0, 0.45, 0.0): H ~ 13.
  int h_lo = 5, h_hi = 22, s_lo = 150, v_lo = 60;
  int min_area_px = 25;  // smaller blobs are noise or a sliver of vest
  int open_px = 3;       // morphological opening (removes speckle), then closing
};

struct VestDetection {
  bool found = false;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // chest pixel (blob centroid)
  int area_px = 0;
  int blobs = 0;  // plausible blobs seen
};

class VestDetector {
 public:
  explicit VestDetector(const VestDetectorParams& params = {}) : params_(params) {}
  VestDetection Detect(const cv::Mat& bgr) const;

 private:
  VestDetectorParams params_;
};

}  // namespace safecell::perception
