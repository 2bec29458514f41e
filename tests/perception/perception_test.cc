// The watchers' pieces: projection, rasterization, occlusion, triangulation,
// tracking, determinism.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "perception/camera_model.h"
#include "perception/chest_tracker.h"
#include "perception/fusion.h"
#include "perception/image_noise.h"
#include "perception/renderer.h"
#include "perception/vest_detector.h"
#include "perception/watcher_observer.h"
#include "twin/human_avatar.h"
#include "twin/mesh_io.h"
#include "twin/shape_builder.h"
#include "tests/perception/operator_scene.h"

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


// Noise-free images of a standing operator at 12 points over 8 x 5 m, where
// both cameras see her: `chest_only` renders the vest alone (the pipeline:
// rasterization, detection, undistortion, triangulation); otherwise the
// whole body, whose arms hide part of the vest from oblique views.
double WorstTriangulationError(bool chest_only) {
  const CameraModel a(PaperCamera(Eigen::Vector3d(-7.5, 5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  const CameraModel b(PaperCamera(Eigen::Vector3d(7.5, -5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  Renderer r;
  VestDetector det;
  RenderedImage ia, ib;
  double worst = 0.0;
  for (double x : {-4.0, -1.5, 1.0, 3.5}) {
    for (double y : {-2.5, 0.0, 2.5}) {
      const OperatorScene scene(Eigen::Vector2d(x, y));
      std::vector<RenderItem> items = scene.Items();
      if (chest_only) items = {items[0], items[1 + static_cast<int>(twin::HumanPart::kChest)]};
      r.Render(a, items, &ia);
      r.Render(b, items, &ib);
      const VestDetection da = det.Detect(ia.bgr), db = det.Detect(ib.bgr);
      EXPECT_TRUE(da.found && db.found) << x << ", " << y;
      Eigen::Vector3d p;
      EXPECT_TRUE(TriangulateMidpoint(a, da.uv, b, db.uv, &p));
      worst = std::max(worst, (p - scene.chest()).norm());
    }
  }
  return worst;
}

// Two persons in one view, an orange and a yellow vest: each colour's
// detector finds its own person (within the few centimetres the arms' self
// occlusion costs, as above) and never the other, at 12 x 2 placements
// over the cell; alone in the picture, neither vest is taken for the other.
TEST(Watchers, EachVestColourFindsItsOwnPersonAndNeverTheOther) {
  const CameraModel a(PaperCamera(Eigen::Vector3d(-7.5, 5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  const CameraModel b(PaperCamera(Eigen::Vector3d(7.5, -5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  Renderer r;
  const VestDetector orange(VestDetectorParams::ForVest(twin::Vest::kOrange));
  const VestDetector yellow(VestDetectorParams::ForVest(twin::Vest::kYellow));
  RenderedImage ia, ib;
  double worst = 0.0;
  for (double x : {-4.0, -1.5, 1.0, 3.5}) {
    for (double y : {-2.5, 0.0, 2.5}) {
      // The second person 1.7 m across the cameras' diagonal (along it, one
      // would hide the other from a camera: no vest to find, by design).
      const double side = y > 0.0 ? -1.0 : 1.0;
      for (const Eigen::Vector2d& offset : {Eigen::Vector2d(1.0, 1.4), Eigen::Vector2d(0.6, 1.6)}) {
        const OperatorScene first(Eigen::Vector2d(x, y), twin::Vest::kOrange);
        const OperatorScene second(Eigen::Vector2d(x, y) + side * offset, twin::Vest::kYellow);
        // Alone: the other colour finds nothing.
        r.Render(a, first.Items(), &ia);
        EXPECT_FALSE(yellow.Detect(ia.bgr).found) << x << ", " << y;
        r.Render(a, second.Items(), &ia);
        EXPECT_FALSE(orange.Detect(ia.bgr).found) << x << ", " << y;
        // Together: each finds its own.
        std::vector<RenderItem> items = first.Items();
        for (RenderItem it : second.Items()) {
          if (it.instance == 1) continue;  // one floor
          it.instance += 100;
          items.push_back(it);
        }
        r.Render(a, items, &ia);
        r.Render(b, items, &ib);
        for (const auto* scene : {&first, &second}) {
          const VestDetector& det = scene->vest == twin::Vest::kOrange ? orange : yellow;
          const VestDetection da = det.Detect(ia.bgr), db = det.Detect(ib.bgr);
          ASSERT_TRUE(da.found && db.found) << x << ", " << y;
          Eigen::Vector3d p;
          ASSERT_TRUE(TriangulateMidpoint(a, da.uv, b, db.uv, &p));
          worst = std::max(worst, (p - scene->chest()).norm());
        }
      }
    }
  }
  std::printf("worst triangulation error, two persons: %.4f m\n", worst);
  EXPECT_LT(worst, 0.04);
}

TEST(Watchers, NoiseFreeTwoViewTriangulationIsWithinOneCentimetreAcrossTheCell) {
  const double worst = WorstTriangulationError(true);
  std::printf("worst triangulation error, vest alone: %.4f m\n", worst);
  EXPECT_LT(worst, 0.01);
}

TEST(Watchers, SelfOcclusionByTheArmsBiasesTheChestByAFewCentimetres) {
  const double worst = WorstTriangulationError(false);
  std::printf("worst triangulation error, whole body: %.4f m\n", worst);
  EXPECT_LT(worst, 0.04);
}

// A robot link (the AGV chassis) between a camera and the operator hides
// the vest from that camera.
TEST(Watchers, ALinkBetweenCameraAndOperatorRemovesTheDetection) {
  CameraConfig c;
  c.position = Eigen::Vector3d(-5, 0, 0.9);
  c.look_at = Eigen::Vector3d(0, 0, 1.1);
  const CameraModel cam(c);
  const OperatorScene scene(Eigen::Vector2d(0, 0));
  const twin::MeshSet chassis = twin::LoadMeshSet(kMeshes + "worker/base_link.obj", "base_link");
  Renderer r;
  VestDetector det;
  RenderedImage img;
  r.Render(cam, scene.Items(), &img);
  EXPECT_TRUE(det.Detect(img.bgr).found);
  auto items = scene.Items();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << -2.5, 0.0, 0.85;  // the chassis (0.9 x 0.7 x 0.38 m) at chest height, in the line of sight
  items.push_back({&chassis, X, Eigen::Vector3d(0.35, 0.37, 0.40), 99});
  r.Render(cam, items, &img);
  EXPECT_FALSE(det.Detect(img.bgr).found);
}

// A partial render (a window and the metering grid, as the watchers draw
// while tracking) gives each of its pixels the whole render's value, colour
// and depth, on every pixel, and leaves every other pixel to the background;
// windows at the image's corners and edges, off the image and inside the operator.
TEST(Renderer, APartialRenderDrawsItsPixelsAsTheWholeRenderDoes) {
  const CameraModel cam(PaperCamera(Eigen::Vector3d(-7.5, 5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  const OperatorScene scene(Eigen::Vector2d(1, 1));
  const twin::MeshSet chassis = twin::LoadMeshSet(kMeshes + "worker/base_link.obj", "base_link");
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

TEST(Watchers, TheSameSeedGivesTheSameImages) {
  const CameraModel cam(PaperCamera(Eigen::Vector3d(-7.5, 5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  const OperatorScene scene(Eigen::Vector2d(1, 1));
  Renderer r;
  RenderedImage a, b;
  r.Render(cam, scene.Items(), &a);
  r.Render(cam, scene.Items(), &b);
  const ImageNoise n1({}, 42), n2({}, 42), n3({}, 43);
  n1.Apply(5, 4.0, &a.bgr);
  n2.Apply(5, 4.0, &b.bgr);
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0);
  r.Render(cam, scene.Items(), &b);
  n3.Apply(5, 4.0, &b.bgr);
  EXPECT_GT(cv::norm(a.bgr, b.bgr, cv::NORM_L1), 1000.0);
}

// The watchers noise the search window first and the rest only if needed:
// the image must be the same as when noised in one pass (a perfect lens).
TEST(Watchers, NoiseInPiecesEqualsNoiseInOnePass) {
  const cv::Mat clean(480, 640, CV_8UC3, cv::Scalar(120, 60, 200));
  cv::Mat a, b;
  const ImageNoise noise({}, 7);
  noise.Form(3, 0.0, 4.0, clean, &a);
  const cv::Rect window(500, -50, 240, 240);  // partly outside the image
  noise.Form(3, 0.0, 4.0, clean, &b, &window);
  noise.FormOutside(3, 0.0, 4.0, clean, &b, window);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

// The lens's PSF against its definition: a point source spreads into a
// Gaussian of the stated std (second moment), its light kept (sum).
TEST(ImageFormation, APointSourceSpreadsAsThePsfSays) {
  // A noiseless sensor whose read-out equals the rendered level: no dark
  // noise, no shot noise (a vanishing gain with a matching flux), no well limit.
  SensorParams quiet;
  quiet.dark_noise_e = 0.0;
  quiet.bit_depth = 8;
  quiet.saturation_e = 255.0 * 1e6;
  quiet.quantum_efficiency = 1.0;
  quiet.photons_white_per_ms = 255.0 * 1e6;  // K = 1e-6 DN / e-: mu_y = v, sigma_y = 1e-3 sqrt(v) DN
  const ImageNoise form(quiet, 1);
  for (const double sigma : {0.6, 1.0, 1.5}) {
    cv::Mat out;
    // 8-bit output: a 3x3 source keeps the quantization small.
    cv::Mat big(61, 61, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::rectangle(big, cv::Rect(29, 29, 3, 3), cv::Scalar(255, 255, 255), cv::FILLED);
    form.Form(0, sigma, 1.0, big, &out);
    double sum = 0, m2 = 0;
    for (int y = 0; y < out.rows; ++y) {
      for (int x = 0; x < out.cols; ++x) {
        const double v = out.at<cv::Vec3b>(y, x)[1];
        sum += v;
        m2 += v * ((x - 30) * (x - 30) + (y - 30) * (y - 30));
      }
    }
    // A 3x3 box (second moment 2 x 2/3 px^2) convolved with the PSF:
    // 2 (2/3 + sigma^2). Within 4 %: the kernel is cut at 3 sigma and the
    // output is 8-bit, so the faintest tail rounds to 0 (both lower it).
    EXPECT_NEAR(sum, 9 * 255.0, 9 * 255.0 * 0.03) << sigma;
    const double expect = 2.0 * (2.0 / 3.0 + sigma * sigma);
    EXPECT_NEAR(m2 / sum, expect, 0.04 * expect) << sigma;
    EXPECT_LT(m2 / sum, expect) << sigma;
  }
}

// The watchers form the search window first and the rest only if needed:
// with the PSF reading its neighbours, the image equals the one-pass image.
TEST(ImageFormation, FormingInPiecesEqualsOnePassWithThePsf) {
  cv::Mat clean(480, 640, CV_8UC3);
  cv::randu(clean, 0, 255);
  const ImageNoise form({}, 7);
  cv::Mat a, b;
  form.Form(3, 0.8, 4.0, clean, &a);
  const cv::Rect window(500, -50, 240, 240);  // partly outside the image
  form.Form(3, 0.8, 4.0, clean, &b, &window);
  form.FormOutside(3, 0.8, 4.0, clean, &b, window);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

// With the PSF, the sensor noise decides a vest's border pixels: another
// seed moves the detected chest pixel (without it, no pixel flips).
TEST(ImageFormation, WithThePsfAnotherSeedMovesTheDetection) {
  const CameraModel cam(PaperCamera(Eigen::Vector3d(-7.5, 5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  const OperatorScene scene(Eigen::Vector2d(1, 1));
  Renderer r;
  RenderedImage img;
  r.Render(cam, scene.Items(), &img);
  const VestDetector detector;
  for (const double sigma : {0.0, 0.6}) {
    std::set<std::pair<double, double>> centres;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      cv::Mat out;
      ImageNoise({}, seed).Form(0, sigma, 4.0, img.bgr, &out);
      const VestDetection d = detector.Detect(out);
      ASSERT_TRUE(d.found) << sigma;
      centres.insert({d.uv.x(), d.uv.y()});
    }
    if (sigma == 0.0) {
      EXPECT_EQ(centres.size(), 1u) << "hard edges: the noise flips no pixel";
    } else {
      // Only border pixels within the noise of a colour threshold flip: a
      // few seeds share a mask. At least two distinct results.
      EXPECT_GE(centres.size(), 2u) << "six seeds, " << centres.size() << " distinct detections";
    }
  }
}

// The filter on a known trajectory (walking at 1.3 m/s with a 1.5 cm bob at
// 1.7 Hz) with 1 cm measurement noise per axis at 30 Hz.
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
