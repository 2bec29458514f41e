// Motion blur over the exposure (perception/motion_blur.h): against its
// definition (the mean of K whole sub-frames at the midpoints of the
// exposure's slices, bit for bit, whatever is culled), against the analytic
// ramp a moving edge smears into, and the pose history's interpolation.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "perception/motion_blur.h"
#include "twin/shape_builder.h"

namespace safecell::perception {
namespace {

// A camera at the origin looking along +x (image u grows towards -y), a
// plate of 1 x 1 m facing it 5 m away that moves along -y (rightwards in
// the image) at `speed`, a still box 3 m away in front of part of the
// plate's path (drawn in the sub-frames), and a still box well away from it
// (left out of them), over an empty background. The still box in front is
// the first item: the sub-frames keep the items' order.
struct MovingPlate {
  explicit MovingPlate(double speed_in, int samples = 1) : speed(speed_in) {
    config.look_at = Eigen::Vector3d(1, 0, 0);
    config.pixel_samples = samples;
    plate.parts.push_back(twin::MakeBox("plate", Eigen::Vector3d(0.01, 0.5, 0.5), Eigen::Isometry3d::Identity()));
    box.parts.push_back(twin::MakeBox("box", Eigen::Vector3d(0.05, 0.08, 0.3), Eigen::Isometry3d::Identity()));
    X_plate.translation() << 5.0, 0.1, 0.05;
    X_box.translation() << 3.0, -0.24, 0.0;
    X_far.translation() << 4.0, 1.2, -0.6;
  }
  CameraModel Camera() const { return CameraModel(config.pixel_samples > 1 ? SampleCameraConfig(config) : config); }
  Eigen::Isometry3d PlateAt(double s) const {
    Eigen::Isometry3d X = X_plate;
    X.translation().y() -= speed * (s - t);
    return X;
  }
  std::vector<RenderItem> Items(double s) const {
    return {{&box, X_box, Eigen::Vector3d(0.1, 0.3, 0.8), 1},
            {&plate, PlateAt(s), Eigen::Vector3d(0.9, 0.2, 0.1), 2},
            {&box, X_far, Eigen::Vector3d(0.2, 0.7, 0.2), 3}};
  }
  Eigen::Isometry3d Pose(size_t n, double s) const { return n == 0 ? X_box : n == 1 ? PlateAt(s) : X_far; }
  // The frame at t (colour of the image), its items' footprints, the static background.
  void FrameAtT(cv::Mat* bgr, std::vector<cv::Rect>* bounds) {
    Renderer r;
    r.Render(Camera(), {}, &background, nullptr, false);
    RenderedImage fine;
    r.Render(Camera(), Items(t), &fine, &background, false, nullptr, bounds);
    if (config.pixel_samples > 1) {
      AverageSamples(fine.bgr, config.pixel_samples, bgr);
    } else {
      *bgr = fine.bgr.clone();
    }
  }
  // The definition: the mean of K whole frames at the midpoints of the exposure's K slices.
  cv::Mat MeanOfWholeSubframes(int K) const {
    const int S = config.pixel_samples;
    Renderer r;
    cv::Mat sum = cv::Mat::zeros(config.height * S, config.width * S, CV_32SC3);
    for (int j = 0; j < K; ++j) {
      RenderedImage sub;
      r.Render(Camera(), Items(t - exposure * (j + 0.5) / K), &sub, &background, false);
      for (int y = 0; y < sum.rows; ++y)
        for (int x = 0; x < sum.cols; ++x)
          for (int c = 0; c < 3; ++c) sum.at<cv::Vec3i>(y, x)[c] += sub.bgr.at<cv::Vec3b>(y, x)[c];
    }
    cv::Mat mean(config.height, config.width, CV_8UC3);
    const int n = K * S * S;
    for (int y = 0; y < mean.rows; ++y) {
      for (int x = 0; x < mean.cols; ++x) {
        for (int c = 0; c < 3; ++c) {
          int s = 0;
          for (int j = 0; j < S; ++j)
            for (int i = 0; i < S; ++i) s += sum.at<cv::Vec3i>(S * y + j, S * x + i)[c];
          mean.at<cv::Vec3b>(y, x)[c] = static_cast<uchar>((s + n / 2) / n);
        }
      }
    }
    return mean;
  }
  MotionBlurStats Blur(cv::Mat* bgr, const std::vector<cv::Rect>& bounds, const RenderRegion* region = nullptr) {
    MotionBlur blur(0.25);  // a quarter pixel: K = 16 for the 3.98 px below
    return blur.Apply(Camera(), config.pixel_samples, Items(t), bounds,
                      [this](size_t n, double s) { return Pose(n, s); }, t, exposure, background, region, bgr);
  }
  CameraConfig config;
  twin::MeshSet plate, box;
  Eigen::Isometry3d X_plate = Eigen::Isometry3d::Identity(), X_box = Eigen::Isometry3d::Identity(),
                    X_far = Eigen::Isometry3d::Identity();
  double speed, t = 2.0, exposure = 0.02;
  RenderedImage background;
};

long Differences(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  return cv::countNonZero(d.reshape(1));
}

// The blurred frame is, at every pixel, the mean of K whole sub-frames:
// with one sample per pixel and with 2 x 2, the whole image and a region
// of it (a window and the metering grid), with a still box in front of part
// of the path (culled bodies must not change a pixel). 2 m/s at 5 m over
// 20 ms is 3.98 px of motion, so K = 16 sub-frames a quarter pixel apart.
TEST(MotionBlur, IsTheMeanOfWholeSubframesAtTheExposuresMidpoints) {
  for (int S : {1, 2}) {
    SCOPED_TRACE(S);
    MovingPlate scene(2.0, S);
    cv::Mat blurred;
    std::vector<cv::Rect> bounds;
    scene.FrameAtT(&blurred, &bounds);
    const cv::Mat at_t = blurred.clone();
    const MotionBlurStats st = scene.Blur(&blurred, bounds);
    const double f = CameraModel(scene.config).fx();
    EXPECT_NEAR(st.motion_px, f * 2.0 * scene.exposure / 5.0, 0.1);  // the plate's corners, 5 +- 0.01 m away
    ASSERT_EQ(st.subframes, 16);
    EXPECT_EQ(st.bodies, 1);
    // The box in front overlaps the footprint (drawn in the sub-frames), the far one does not (left out).
    const cv::Rect fine_fp(st.footprint.x * S, st.footprint.y * S, st.footprint.width * S, st.footprint.height * S);
    EXPECT_GT((bounds[0] & fine_fp).area(), 0);
    EXPECT_GT(bounds[2].area(), 0);
    EXPECT_EQ((bounds[2] & fine_fp).area(), 0);
    EXPECT_GT(Differences(blurred, at_t), 100);  // the blur changed the plate's edges
    EXPECT_EQ(Differences(blurred, scene.MeanOfWholeSubframes(st.subframes)), 0);

    // A region: a window over part of the footprint and the metering grid.
    RenderRegion region;
    region.rect = cv::Rect(st.footprint.x + 3, st.footprint.y + 20, 40, 60);
    region.step = 8, region.offset = 4;
    cv::Mat partial;
    scene.FrameAtT(&partial, &bounds);
    scene.Blur(&partial, bounds, &region);
    long checked = 0;
    for (int y = 0; y < partial.rows; ++y) {
      for (int x = 0; x < partial.cols; ++x) {
        if (!region.rect.contains(cv::Point(x, y)) && !(region.OnGrid(x) && region.OnGrid(y))) continue;
        ASSERT_EQ(partial.at<cv::Vec3b>(y, x), blurred.at<cv::Vec3b>(y, x)) << x << ", " << y;
        ++checked;
      }
    }
    EXPECT_GT(checked, 2400);
  }
}

// A moving body that reaches behind the camera's near plane (a rod from
// beside the lens to 2 m away, sweeping sideways): its triangles are
// clipped, its footprint is the whole image, and the frame is still the
// mean of the whole sub-frames.
TEST(MotionBlur, ABodyCrossingTheNearPlaneIsBlurredOverTheWholeImage) {
  for (int S : {1, 2}) {
    SCOPED_TRACE(S);
    MovingPlate scene(2.0, S);
    scene.plate.parts[0] = twin::MakeBox("rod", Eigen::Vector3d(1.0, 0.05, 0.05), Eigen::Isometry3d::Identity());
    scene.X_plate.translation() << 0.98, 0.1, -0.1;  // from x = -0.02 (behind the near plane) to 1.98 m
    cv::Mat blurred;
    std::vector<cv::Rect> bounds;
    scene.FrameAtT(&blurred, &bounds);
    EXPECT_EQ(bounds[1], cv::Rect(0, 0, scene.config.width * S, scene.config.height * S));
    const cv::Mat at_t = blurred.clone();
    const MotionBlurStats st = scene.Blur(&blurred, bounds);
    ASSERT_EQ(st.subframes, 16);
    EXPECT_EQ(st.footprint, cv::Rect(0, 0, scene.config.width, scene.config.height));
    EXPECT_GT(Differences(blurred, at_t), 100);
    EXPECT_EQ(Differences(blurred, scene.MeanOfWholeSubframes(st.subframes)), 0);
  }
}

// A straight edge moving L px over the exposure smears into a linear ramp
// L px long, centred where the edge was at mid-exposure: a pixel centre at
// u reads the fraction of the exposure the plate covered it, clamp((u_t - u)
// / L, 0, 1) for the plate's right edge at u_t at the exposure's end (it
// moves right). K sub-frames approximate the fraction to within 1/(2K);
// the colour levels' rounding adds 2/255.
TEST(MotionBlur, AMovingEdgeSmearsIntoTheRampTheExposureSweeps) {
  MovingPlate scene(2.0);
  scene.X_box.translation() << 3.0, 3.0, 0.0;  // out of sight
  scene.X_far = scene.X_box;
  cv::Mat bgr;
  std::vector<cv::Rect> bounds;
  scene.FrameAtT(&bgr, &bounds);
  const MotionBlurStats st = scene.Blur(&bgr, bounds);
  ASSERT_EQ(st.subframes, 16);
  const CameraModel cam(scene.config);
  // The plate's front face's right edge (world y = 0.1 - 0.5 - motion) on the row through its centre.
  const Eigen::Vector3d edge_t = scene.PlateAt(scene.t) * Eigen::Vector3d(-0.01, -0.5, 0.0);
  const Eigen::Vector3d edge_0 = scene.PlateAt(scene.t - scene.exposure) * Eigen::Vector3d(-0.01, -0.5, 0.0);
  const double u_t = cam.ProjectWorld(edge_t).x(), u_0 = cam.ProjectWorld(edge_0).x();
  const double L = u_t - u_0;
  ASSERT_NEAR(L, st.motion_px, 0.05);
  const int row = static_cast<int>(std::lround(cam.ProjectWorld(edge_t).y()));
  const double bg = bgr.at<cv::Vec3b>(row, static_cast<int>(u_t) + 20)[2];
  const double fg = bgr.at<cv::Vec3b>(row, static_cast<int>(u_0) - 20)[2];
  ASSERT_GT(std::abs(fg - bg), 50.0);
  double worst = 0.0, swept = 0.0;
  for (int u = static_cast<int>(u_0) - 3; u <= static_cast<int>(u_t) + 3; ++u) {
    const double c = (bgr.at<cv::Vec3b>(row, u)[2] - bg) / (fg - bg);
    const double expected = std::clamp((u_t - u) / L, 0.0, 1.0);
    worst = std::max(worst, std::abs(c - expected));
    swept += c;
  }
  std::printf("edge moving %.2f px: worst coverage error %.4f (bound %.4f)\n", L, worst, 1.0 / 32 + 2.0 / 255);
  EXPECT_LE(worst, 1.0 / (2 * st.subframes) + 2.0 / 255);
  // The smeared edge's mass sits at mid-exposure: sum of coverage = distance from u_0 - 3 to the mid edge.
  const double u_mid = 0.5 * (u_0 + u_t);
  EXPECT_NEAR(swept, u_mid - (static_cast<int>(u_0) - 3) + 0.5, 0.6);
}

// Nothing moving by more than a step leaves the frame at t untouched, bit for bit.
TEST(MotionBlur, BodiesMovingUnderAStepLeaveTheFrameAsItWas) {
  for (double speed : {0.0, 0.1}) {  // 0.1 m/s: 0.2 px over the exposure
    SCOPED_TRACE(speed);
    MovingPlate scene(speed);
    cv::Mat bgr;
    std::vector<cv::Rect> bounds;
    scene.FrameAtT(&bgr, &bounds);
    const cv::Mat at_t = bgr.clone();
    const MotionBlurStats st = scene.Blur(&bgr, bounds);
    EXPECT_EQ(st.subframes, 0);
    EXPECT_EQ(Differences(bgr, at_t), 0);
  }
}

// The footprints Render reports hold every pixel the item draws, with a
// strong lens distortion too (a triangle is filled between its projected corners).
TEST(MotionBlur, AnItemsFootprintHoldsEveryPixelItDraws) {
  for (double k1 : {0.0, -0.35, 0.3}) {
    SCOPED_TRACE(k1);
    MovingPlate scene(0.0);
    scene.config.distortion(0) = k1;
    scene.X_plate.translation() << 2.0, 0.9, 0.5;  // towards a corner, where the lens bends most
    Renderer r;
    RenderedImage img;
    std::vector<cv::Rect> bounds;
    r.Render(scene.Camera(), scene.Items(scene.t), &img, nullptr, true, nullptr, &bounds);
    ASSERT_EQ(bounds.size(), 3u);
    for (int n = 0; n < 2; ++n) {
      cv::Mat mine = img.instance == (n + 1);
      const cv::Rect drawn = cv::boundingRect(mine);
      ASSERT_GT(drawn.area(), 0);
      EXPECT_EQ(drawn & bounds[static_cast<size_t>(n)], drawn);
      // Not the whole image: a bound that says something.
      EXPECT_LT(bounds[static_cast<size_t>(n)].area(), drawn.area() * 2 + 400);
    }
  }
}

TEST(PoseHistory, InterpolatesBetweenTicksAndHoldsTheEnds) {
  PoseHistory h;
  auto pose = [](double angle, double x) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X.translation() << x, 0.0, 0.0;
    return X;
  };
  for (int i = 0; i <= 10; ++i) h.Record(0.001 * i, {pose(0.1 * i, 0.002 * i)}, 0.004);
  // Kept: the last 4 ms and one sample at or before them (t = 0.006).
  EXPECT_TRUE(h.At(0, 0.0).isApprox(pose(0.6, 0.012), 1e-12));
  const Eigen::Isometry3d mid = h.At(0, 0.0085);
  EXPECT_NEAR(mid.translation().x(), 0.017, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(mid.linear()).angle(), 0.85, 1e-9);
  EXPECT_TRUE(h.At(0, 0.02).isApprox(pose(1.0, 0.02), 1e-12));
  h.Record(0.010, {pose(2.0, 0.5)}, 0.004);  // the same tick again replaces it
  EXPECT_TRUE(h.At(0, 0.010).isApprox(pose(2.0, 0.5), 1e-12));
}

}  // namespace
}  // namespace safecell::perception
