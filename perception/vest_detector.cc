#include "perception/vest_detector.h"

#include <opencv2/imgproc.hpp>

namespace safecell::perception {

VestDetectorParams VestDetectorParams::ForVest(twin::Vest vest) {
  VestDetectorParams p;
  if (vest == twin::Vest::kYellow) {
    p.key = 1;
    p.second = 2;
    p.third = 0;
    p.g_lo = 0.55;
    p.g_hi = 0.95;  // the floor's grey (R / G = 1) stays out
  }
  return p;
}

VestDetection VestDetector::Detect(const cv::Mat& image, const cv::Rect* window) const {
  const cv::Rect roi = window ? (*window & cv::Rect(0, 0, image.cols, image.rows)) : cv::Rect(0, 0, image.cols, image.rows);
  if (roi.empty()) return VestDetection{};
  const cv::Mat bgr = image(roi);
  cv::Mat mask(bgr.rows, bgr.cols, CV_8UC1);
  // Ratios in 1/256 steps, integer arithmetic.
  const int g_lo = static_cast<int>(params_.g_lo * 256), g_hi = static_cast<int>(params_.g_hi * 256);
  const int b_hi = static_cast<int>(params_.b_hi * 256);
  const int key = params_.key, second = params_.second, third = params_.third, key_min = params_.r_min;
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* p = bgr.ptr<cv::Vec3b>(y);
    auto* m = mask.ptr<uchar>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const int b = p[x][third], g = p[x][second], r = p[x][key];
      m[x] = (r >= key_min && 256 * g >= g_lo * r && 256 * g <= g_hi * r && 256 * b <= b_hi * r) ? 255 : 0;
    }
  }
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
      d.uv = Eigen::Vector2d(centroids.at<double>(i, 0) + roi.x, centroids.at<double>(i, 1) + roi.y);
    }
  }
  return d;
}

}  // namespace safecell::perception
