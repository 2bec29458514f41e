#include "perception/vest_detector.h"

#include <algorithm>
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

std::vector<VestDetection> VestDetector::DetectAll(const cv::Mat& image, const cv::Rect* window,
                                                   cv::Rect* passing) const {
  std::vector<VestDetection> out;
  if (passing) *passing = cv::Rect();
  const cv::Rect roi = window ? (*window & cv::Rect(0, 0, image.cols, image.rows)) : cv::Rect(0, 0, image.cols, image.rows);
  if (roi.empty()) return out;
  const cv::Mat bgr = image(roi);
  cv::Mat full_mask(bgr.rows, bgr.cols, CV_8UC1);
  // Ratios in 1/256 steps, integer arithmetic.
  const int g_lo = static_cast<int>(params_.g_lo * 256), g_hi = static_cast<int>(params_.g_hi * 256);
  const int b_hi = static_cast<int>(params_.b_hi * 256);
  const int key = params_.key, second = params_.second, third = params_.third, key_min = params_.r_min;
  int lo_x = bgr.cols, hi_x = -1, lo_y = bgr.rows, hi_y = -1;  // the passing pixels' box
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* p = bgr.ptr<cv::Vec3b>(y);
    auto* m = full_mask.ptr<uchar>(y);
    int row_lo = bgr.cols, row_hi = -1;
    for (int x = 0; x < bgr.cols; ++x) {
      const int b = p[x][third], g = p[x][second], r = p[x][key];
      const bool pass = r >= key_min && 256 * g >= g_lo * r && 256 * g <= g_hi * r && 256 * b <= b_hi * r;
      m[x] = pass ? 255 : 0;
      if (pass) {
        row_lo = std::min(row_lo, x);
        row_hi = x;
      }
    }
    if (row_hi >= 0) {
      lo_x = std::min(lo_x, row_lo);
      hi_x = std::max(hi_x, row_hi);
      lo_y = std::min(lo_y, y);
      hi_y = y;
    }
  }
  if (hi_x < 0) return out;  // no pixel passes: no blob (the clean-up and the labelling would find none)
  if (passing) *passing = cv::Rect(lo_x + roi.x, lo_y + roi.y, hi_x - lo_x + 1, hi_y - lo_y + 1);
  // The clean-up and the labelling on the passing pixels' box grown by twice
  // the kernel's size: the opening and the closing reach at most one kernel
  // beyond a passing pixel, so every pixel they can set, and its rim, lies
  // inside, and where the box meets no image border the pixels next to its
  // edge are all clear: the result equals the whole search area's.
  const int grow = reach_px();
  const cv::Rect crop = cv::Rect(lo_x - grow, lo_y - grow, hi_x - lo_x + 1 + 2 * grow,
                                 hi_y - lo_y + 1 + 2 * grow) &
                        cv::Rect(0, 0, bgr.cols, bgr.rows);
  cv::Mat mask = full_mask(crop).clone();
  const cv::Mat pixels = bgr(crop);
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(params_.open_px, params_.open_px));
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, k);
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, k);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  auto soft = [](double margin, double width) { return std::clamp(0.5 + margin / width, 0.0, 1.0); };
  for (int best = 1; best < n; ++best) {
    const int area = stats.at<int>(best, cv::CC_STAT_AREA);
    if (area < params_.min_area_px) continue;
    VestDetection d;
    d.found = true;
    d.area_px = area;
    // The blob's centre: the centroid of the blob and its one-pixel rim,
    // each pixel weighted by how well it passes the colour test (0..1: a
    // border pixel that the lens mixed with its surroundings counts in
    // part), so the centre is sub-pixel and the sensor's noise on the
    // border moves it.
    const cv::Rect box =
        cv::Rect(stats.at<int>(best, cv::CC_STAT_LEFT) - 1, stats.at<int>(best, cv::CC_STAT_TOP) - 1,
                 stats.at<int>(best, cv::CC_STAT_WIDTH) + 2, stats.at<int>(best, cv::CC_STAT_HEIGHT) + 2) &
        cv::Rect(0, 0, pixels.cols, pixels.rows);
    d.box = cv::Rect(stats.at<int>(best, cv::CC_STAT_LEFT) + crop.x + roi.x, stats.at<int>(best, cv::CC_STAT_TOP) + crop.y + roi.y,
                     stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
    double sw = 0.0, sx = 0.0, sy = 0.0;
    for (int y = box.y; y < box.y + box.height; ++y) {
      const auto* p = pixels.ptr<cv::Vec3b>(y);
      for (int x = box.x; x < box.x + box.width; ++x) {
        bool near = false;  // a pixel of the blob, or next to one
        for (int yy = std::max(y - 1, 0); yy <= std::min(y + 1, pixels.rows - 1) && !near; ++yy) {
          const int* l = labels.ptr<int>(yy);
          for (int xx = std::max(x - 1, 0); xx <= std::min(x + 1, pixels.cols - 1); ++xx) near = near || l[xx] == best;
        }
        if (!near) continue;
        const double r = p[x][key], g = p[x][second], b = p[x][third];
        const double rr = std::max(r, 1.0);
        const double w = std::min({soft(r - key_min, 20.0), soft(g / rr - params_.g_lo, 0.1),
                                   soft(params_.g_hi - g / rr, 0.1), soft(params_.b_hi - b / rr, 0.1)});
        sw += w;
        sx += w * (x + crop.x + roi.x);  // in the image's pixels: the same sums in any window
        sy += w * (y + crop.y + roi.y);
      }
    }
    d.uv = sw > 0.0 ? Eigen::Vector2d(sx / sw, sy / sw)
                    : Eigen::Vector2d(centroids.at<double>(best, 0) + crop.x + roi.x,
                                      centroids.at<double>(best, 1) + crop.y + roi.y);
    out.push_back(d);
  }
  for (auto& d : out) d.blobs = static_cast<int>(out.size());
  return out;
}

VestDetection VestDetector::Detect(const cv::Mat& image, const cv::Rect* window, cv::Rect* passing) const {
  const std::vector<VestDetection> all = DetectAll(image, window, passing);
  VestDetection best;
  for (const VestDetection& d : all) {
    if (d.area_px > best.area_px) best = d;
  }
  best.blobs = static_cast<int>(all.size());
  return best;
}

}  // namespace safecell::perception
