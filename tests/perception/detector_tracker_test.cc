// The vest detector's search in a window (the same detection as the whole
// image, or word that the window may have cut the vest), and the chest
// tracker on a known walking trajectory.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <random>

#include "perception/chest_tracker.h"
#include "perception/vest_detector.h"
#include "perception/watcher_observer.h"

namespace safecell::perception {
namespace {

// The detector's search in a window: the clean-up and the labelling run
// only round the pixels that pass, so a window that holds a blob with room
// to spare finds it exactly as the whole image does; a window whose inner
// edge cuts a vest, even to a sliver too small to be a blob, says so
// (WindowCuts on the passing pixels' box), and the watchers search the whole
// image then. Speckle elsewhere in the image, and a second vest, do not
// change the window's answer.
TEST(VestDetector, AWindowFindsWhatTheWholeImageFindsOrSaysItMayHaveCutIt) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(120, 120, 120));
  const cv::Vec3b orange(0, 115, 255);  // BGR: G / R = 0.45, no blue
  // A shaded vest (two levels, so the rim weighting matters) at x 300-329, y 200-239.
  img(cv::Rect(300, 200, 30, 40)).setTo(cv::Scalar(orange[0], orange[1], orange[2]));
  img(cv::Rect(300, 200, 30, 10)).setTo(cv::Scalar(0, 90, 200));
  img.at<cv::Vec3b>(50, 50) = orange;  // a lone speck far away (opened away)
  const VestDetector detector;
  const int reach = detector.reach_px();
  const cv::Size size = img.size();
  cv::Rect passing_whole;
  const VestDetection whole = detector.Detect(img, nullptr, &passing_whole);
  ASSERT_TRUE(whole.found);
  EXPECT_EQ(whole.box, cv::Rect(300, 200, 30, 40));
  EXPECT_EQ(passing_whole, cv::Rect(50, 50, 280, 190));  // the speck included

  // A window round the vest with 24 px to spare: the same detection, to the bit.
  VestDetection last = whole;
  const cv::Rect around = WatcherObserver::SearchWindow(last);
  EXPECT_EQ(around, cv::Rect(276, 176, 78, 88));
  cv::Rect passing;
  const VestDetection in_window = detector.Detect(img, &around, &passing);
  ASSERT_TRUE(in_window.found);
  EXPECT_EQ(in_window.uv.x(), whole.uv.x());
  EXPECT_EQ(in_window.uv.y(), whole.uv.y());
  EXPECT_EQ(in_window.area_px, whole.area_px);
  EXPECT_FALSE(WatcherObserver::WindowCuts(around, passing, size, reach));

  // Windows whose inner edge cuts the vest: to a part that is still a blob,
  // and to a 1 px sliver that the opening removes (no blob at all).
  for (const int inside : {12, 1}) {
    SCOPED_TRACE(inside);
    const cv::Rect cutting(200, 150, 100 + inside, 150);  // its right edge at x = 300 + inside
    const VestDetection part = detector.Detect(img, &cutting, &passing);
    EXPECT_EQ(part.found, inside == 12);
    EXPECT_TRUE(WatcherObserver::WindowCuts(cutting, passing, size, reach));
  }
  // A window edge on the image's border cuts nothing.
  const cv::Rect at_border(300 - reach - 1, 200 - reach - 1, 640, 480);
  EXPECT_FALSE(WatcherObserver::WindowCuts(at_border, cv::Rect(300, 200, 30, 40), size, reach));
  // Nothing passes: nothing cut.
  EXPECT_FALSE(WatcherObserver::WindowCuts(cv::Rect(0, 300, 100, 100), cv::Rect(), size, reach));
}

// The filter on a known trajectory (walking at 1.3 m/s with a 1.5 cm bob at
// 1.7 Hz) with 1 cm measurement noise per axis at 30 Hz.
TEST(ChestTracker, TracksAWalkingTrajectory) {
  ChestTracker tracker;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 0.01);
  auto truth = [](double t, Eigen::Vector3d* p, Eigen::Vector3d* v) {
    *p = Eigen::Vector3d(1.2 * t + 0.3 * std::sin(t), 0.5 * t, 1.31 + 0.015 * std::cos(2 * M_PI * 1.7 * t));
    *v = Eigen::Vector3d(1.2 + 0.3 * std::cos(t), 0.5, -0.015 * 2 * M_PI * 1.7 * std::sin(2 * M_PI * 1.7 * t));
  };
  double sq_p = 0.0, sq_v = 0.0;
  int count = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = k / 30.0;
    Eigen::Vector3d p, v;
    truth(t, &p, &v);
    tracker.Update(t, p + Eigen::Vector3d(n(rng), n(rng), n(rng)), 0.0001 * Eigen::Matrix3d::Identity());
    if (t > 2.0) {
      sq_p += (tracker.x().head<3>() - p).squaredNorm();
      sq_v += (tracker.x().segment<3>(3) - v).squaredNorm();
      ++count;
    }
  }
  std::printf("tracker RMSE: position %.4f m, velocity %.4f m/s\n", std::sqrt(sq_p / count), std::sqrt(sq_v / count));
  // Stated accuracy: below the raw measurement error (1 cm x sqrt(3) = 1.7 cm
  // per point), and a velocity good to 0.25 m/s despite the bob.
  EXPECT_LT(std::sqrt(sq_p / count), 0.015);
  EXPECT_LT(std::sqrt(sq_v / count), 0.25);
}

}  // namespace
}  // namespace safecell::perception
