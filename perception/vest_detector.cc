#include "perception/vest_detector.h"

#include <opencv2/imgproc.hpp>

namespace safecell::perception {

VestDetection VestDetector::Detect(const cv::Mat& bgr) const {
  cv::Mat hsv, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(params_.h_lo, params_.s_lo, params_.v_lo), cv::Scalar(params_.h_hi, 255, 255), mask);
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(params_.open_px, params_.open_px));
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, k);
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, k);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  VestDetection d;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < params_.min_area_px) continue;
    ++d.blobs;
    if (area > d.area_px) {
      d.found = true;
      d.area_px = area;
      d.uv = Eigen::Vector2d(centroids.at<double>(i, 0), centroids.at<double>(i, 1));
    }
  }
  return d;
}

}  // namespace safecell::perception
