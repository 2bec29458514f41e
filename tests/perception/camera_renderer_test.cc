// The watchers' camera and renderer: our projection (pose convention and
// distortion) against OpenCV's, a cube's rasterized area against its
// silhouette, anti-aliasing by samples per pixel, and a partial render
// (a window and the metering grid) drawing its pixels as the whole does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "perception/camera_model.h"
#include "perception/renderer.h"
#include "tests/perception/operator_scene.h"
#include "twin/mesh_io.h"
#include "twin/shape_builder.h"

namespace safecell::perception {
namespace {

using testing::kMeshes;
using testing::OperatorScene;
using testing::PaperCamera;

// Our projection (pose convention + distortion) against OpenCV's with rvec/tvec.
TEST(CameraModel, ProjectionIsOpenCvsWithDistortion) {
  const CameraModel cam(PaperCamera(Eigen::Vector3d(-7.5, 5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  const Eigen::Matrix3d R = cam.X_CW().linear();
  cv::Mat rvec;
  cv::Rodrigues(cv::Matx33d(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)), rvec);
  const Eigen::Vector3d t = cam.X_CW().translation();
  const cv::Matx33d K(cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1);
  const auto& d = cam.config().distortion;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), 1.0 + 0.3 * u(rng));
    std::vector<cv::Point2d> img;
    cv::projectPoints(std::vector<cv::Point3d>{cv::Point3d(p.x(), p.y(), p.z())}, rvec, cv::Vec3d(t.x(), t.y(), t.z()),
                      K, cv::Matx<double, 1, 5>(d(0), d(1), d(2), d(3), d(4)), img);
    const Eigen::Vector2d uv = cam.ProjectWorld(p);
    EXPECT_NEAR(uv.x(), img[0].x, 1e-9);
    EXPECT_NEAR(uv.y(), img[0].y, 1e-9);
    // And back: the undistorted ray through the pixel passes through p.
    const Eigen::Vector3d ray = cam.PixelRay_W(uv), o = cam.X_WC().translation();
    EXPECT_LT(((p - o) - (p - o).dot(ray) * ray).norm(), 1e-6) << i;
  }
  // The camera looks at its target: it projects to the principal point.
  EXPECT_LT((cam.ProjectWorld(Eigen::Vector3d(0, 0, 0.8)) - Eigen::Vector2d(320, 240)).norm(), 1e-9);
}

// A unit cube 5 m in front of an undistorted camera covers the area of its
// projected silhouette, within a one-pixel band along the silhouette's border.
TEST(Renderer, AUnitCubeCoversItsAnalyticArea) {
  CameraConfig c;
  c.position = Eigen::Vector3d(0, 0, 0);
  c.look_at = Eigen::Vector3d(1, 0, 0);
  const CameraModel cam(c);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << 5.0, 0.3, -0.2;
  X.linear() = (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  twin::MeshSet cube;
  cube.parts.push_back(twin::MakeBox("cube", Eigen::Vector3d::Constant(0.5), Eigen::Isometry3d::Identity()));
  Renderer r;
  RenderedImage img;
  r.Render(cam, {{&cube, X, Eigen::Vector3d(1, 0, 0), 7}}, &img);
  const int covered = cv::countNonZero(img.instance == 7);
  std::vector<cv::Point2f> corners, hull;
  for (const auto& v : cube.parts[0].vertices) {
    const Eigen::Vector2d uv = cam.ProjectWorld(X * v);
    corners.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
  }
  cv::convexHull(corners, hull);
  const double area = cv::contourArea(hull), perimeter = cv::arcLength(hull, true);
  EXPECT_GT(area, 5000.0);
  EXPECT_NEAR(covered, area, perimeter * 1.0) << "area " << area << ", perimeter " << perimeter;
  // Depth: the nearest face is at ~4.4-4.6 m.
  double lo, hi;
  cv::minMaxLoc(img.depth, &lo, &hi, nullptr, nullptr, img.instance == 7);
  EXPECT_GT(lo, 4.0);
  EXPECT_LT(hi, 6.0);
}

// Anti-aliasing: with S x S samples per pixel (SampleCameraConfig, then the
// samples' mean) a pixel reads the fraction of its area a surface covers.
// A square plate facing an undistorted camera, turned 20 degrees about the
// optical axis: each pixel's coverage (its level between the background's
// and the plate's) against the exact area of the pixel inside the projected
// square (OpenCV's convex intersection). One sample at the centre makes an
// edge pixel all or nothing (up to half a pixel's area off); S x S samples,
// each the centre of its sub-pixel, err by up to about half a sub-pixel
// row, 0.5 / S (measured: 0.497, 0.159, 0.053 for S = 1, 2, 4); the total
// area's error falls likewise.
TEST(Renderer, SamplesPerPixelGiveEachPixelTheAreaItsSurfaceCovers) {
  CameraConfig c;
  c.position = Eigen::Vector3d(0, 0, 0);
  c.look_at = Eigen::Vector3d(1, 0, 0);
  twin::MeshSet plate;
  twin::TriangleMesh quad;
  quad.name = "plate";
  for (const auto& yz : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(0.5, -0.5), Eigen::Vector2d(0.5, 0.5),
                         Eigen::Vector2d(-0.5, 0.5)}) {
    quad.vertices.emplace_back(0.0, yz.x(), yz.y());
  }
  quad.triangles = {Eigen::Vector3i(0, 2, 1), Eigen::Vector3i(0, 3, 2)};  // facing -x, the camera
  plate.parts.push_back(quad);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << 5.0, 0.13, -0.07;
  X.linear() = Eigen::AngleAxisd(20.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const CameraModel cam(c);
  std::vector<cv::Point2f> square;
  for (const auto& v : plate.parts[0].vertices) {
    const Eigen::Vector2d uv = cam.ProjectWorld(X * v);
    square.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
  }
  const double area = cv::contourArea(square), perimeter = cv::arcLength(square, true);
  ASSERT_GT(area, 5000.0);
  Renderer r;
  double worst_at_one = 0.0;
  for (int S : {1, 2, 4}) {
    SCOPED_TRACE(S);
    c.pixel_samples = S;
    RenderedImage fine;
    r.Render(CameraModel(SampleCameraConfig(c)), {{&plate, X, Eigen::Vector3d(1, 0, 0), 7}}, &fine);
    cv::Mat img;
    AverageSamples(fine.bgr, S, &img);
    ASSERT_EQ(img.size(), cv::Size(c.width, c.height));
    // The plate's level and the background's (a pixel well inside, one well outside).
    const cv::Point centre(static_cast<int>(std::lround(0.5 * static_cast<double>(square[0].x + square[2].x))),
                           static_cast<int>(std::lround(0.5 * static_cast<double>(square[0].y + square[2].y))));
    const double fg = img.at<cv::Vec3b>(centre)[2], bg = img.at<cv::Vec3b>(0, 0)[2];
    ASSERT_GT(std::abs(fg - bg), 100.0);
    double worst = 0.0, sum = 0.0;
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        const double coverage = (img.at<cv::Vec3b>(y, x)[2] - bg) / (fg - bg);
        const float fx = static_cast<float>(x), fy = static_cast<float>(y);
        std::vector<cv::Point2f> pixel = {{fx - 0.5f, fy - 0.5f}, {fx + 0.5f, fy - 0.5f}, {fx + 0.5f, fy + 0.5f},
                                          {fx - 0.5f, fy + 0.5f}}, inside;
        const double exact = static_cast<double>(cv::intersectConvexConvex(pixel, square, inside));
        worst = std::max(worst, std::abs(coverage - exact));
        sum += coverage;
      }
    }
    if (S == 1) worst_at_one = worst;
    std::printf("samples %d x %d: worst pixel coverage error %.3f, area %.1f px^2 (exact %.1f)\n", S, S, worst, sum, area);
    if (S > 1) {
      EXPECT_LE(worst, 0.5 / S + 0.02);  // + the levels' rounding
      EXPECT_NEAR(sum, area, 0.5 * perimeter / S);
    }
  }
  EXPECT_GT(worst_at_one, 0.4);  // one sample per pixel: an edge pixel is all or nothing (up to 0.5 off)
}

// A partial render (a window and the metering grid, as the watchers draw
// while tracking) gives each of its pixels the whole render's value, colour
// and depth, on every pixel, and leaves every other pixel to the background;
// windows at the image's corners and edges, off the image and inside the operator.
TEST(Renderer, APartialRenderDrawsItsPixelsAsTheWholeRenderDoes) {
  const CameraModel cam(PaperCamera(Eigen::Vector3d(-7.5, 5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  const OperatorScene scene(Eigen::Vector2d(1, 1));
  const twin::MeshSet chassis = twin::LoadMeshSet(kMeshes + "worker/base_link.glb", "base_link");
  auto items = scene.Items();
  for (int k = 0; k < 6; ++k) {  // robots' chassis over the floor, some near the window, some far
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() << -4.0 + 1.6 * k, -2.0 + 0.7 * k, 0.0;
    items.push_back({&chassis, X, Eigen::Vector3d(0.35, 0.37, 0.40), 10 + k});
  }
  Renderer r;
  RenderedImage background, whole, part;
  background.bgr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 91, 92));
  background.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(30.0));
  background.instance = cv::Mat(480, 640, CV_16UC1, cv::Scalar(1));
  r.Render(cam, items, &whole, &background);
  const cv::Point2d vest = [&] {
    const Eigen::Vector2d uv = cam.ProjectWorld(Eigen::Vector3d(1, 1, 1.3));
    return cv::Point2d(uv.x(), uv.y());
  }();
  for (const cv::Rect& rect : {cv::Rect(static_cast<int>(vest.x) - 120, static_cast<int>(vest.y) - 120, 240, 240),
                               cv::Rect(-50, -40, 200, 150), cv::Rect(560, 400, 200, 200), cv::Rect(700, 10, 50, 50),
                               cv::Rect(static_cast<int>(vest.x) - 3, static_cast<int>(vest.y) - 3, 7, 7)}) {
    SCOPED_TRACE(::testing::Message() << rect);
    RenderRegion region;
    region.rect = rect;
    // Into an image held already (a sentinel: left as it was outside the
    // region), and into an empty one (the background outside).
    for (const bool held : {true, false}) {
      RenderedImage before;
      before.bgr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(7, 8, 9));
      before.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(99.0));
      before.instance = cv::Mat(480, 640, CV_16UC1, cv::Scalar(3));
      part = RenderedImage{};
      if (held) part = RenderedImage{before.bgr.clone(), before.depth.clone(), before.instance.clone()};
      r.Render(cam, items, &part, &background, true, &region);
      long drawn = 0, differ = 0;
      for (int y = 0; y < 480; ++y) {
        for (int x = 0; x < 640; ++x) {
          const bool in = rect.contains(cv::Point(x, y)) || (x % 8 == 4 && y % 8 == 4);
          const RenderedImage& expected = in ? whole : held ? before : background;
          const bool same = part.bgr.at<cv::Vec3b>(y, x) == expected.bgr.at<cv::Vec3b>(y, x) &&
                            part.depth.at<float>(y, x) == expected.depth.at<float>(y, x) &&
                            part.instance.at<uint16_t>(y, x) == expected.instance.at<uint16_t>(y, x);
          differ += !same;
          drawn += in && whole.instance.at<uint16_t>(y, x) != 1;
        }
      }
      EXPECT_EQ(differ, 0) << (held ? "into a held image" : "into an empty one");
      EXPECT_GT(drawn, 0);  // the grid at least meets the scene
    }
  }
}

}  // namespace
}  // namespace safecell::perception
