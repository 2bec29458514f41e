// The vest's predicted footprint against drawn views (noise-free renders of
// the avatar, the true chest point as the prediction): a whole vest fills
// at least kWholeFill of it; a vest cut by the image's edge or hidden in
// part behind a station's corner is flagged, and on every such view the
// blob's centroid lies within three of the widened sigmas the fusion then
// uses (perception/watcher_observer.h's defaults, CentroidBias) of the
// chest's true pixel, where a whole vest's sigma would not cover it.
#include "perception/view_footprint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "perception/renderer.h"
#include "perception/vest_detector.h"
#include "perception/watcher_observer.h"
#include "twin/human_avatar.h"
#include "twin/human_body.h"
#include "twin/mesh_io.h"
#include "twin/shape_builder.h"
#include "tests/perception/operator_scene.h"

namespace safecell::perception {
namespace {

using testing::OperatorScene;

CameraModel Camera() {
  CameraConfig c = testing::PaperCamera(Eigen::Vector3d(-7.5, 5.5, 3.5), Eigen::Vector3d(0, 0, 0.8));
  c.distortion << -0.08, 0.02, 0.0, 0.0, 0.0;
  return CameraModel(c);
}

struct Case {
  VestDetection blob;
  ViewFootprint fp;
  Eigen::Vector2d error_uv = Eigen::Vector2d::Zero();  // blob centroid to the chest's true pixel, along u and v
};

Case Look(const CameraModel& cam, const OperatorScene& scene, const twin::MeshSet* occluder = nullptr) {
  Renderer r;
  RenderedImage img;
  std::vector<RenderItem> items = scene.Items();
  items.erase(items.begin());  // no floor: the vest against black
  if (occluder) items.push_back({occluder, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.5, 0.5, 0.55), 1});
  r.Render(cam, items, &img);
  Case c;
  c.blob = VestDetector().Detect(img.bgr);
  if (!c.blob.found) return c;
  const WatcherParams p;
  c.fp = PredictFootprint(cam, scene.chest(), twin::ChestSemiAxes(twin::HumanBodyDims::FromStature(1.75)), c.blob,
                          p.bias);
  c.error_uv = c.blob.uv - cam.ProjectWorld(scene.chest());
  return c;
}

// The pixel sigma along u and v the fusion gives the view, as WatcherObserver::Fuse does.
Eigen::Vector2d WidenedSigma(const ViewFootprint& fp) {
  const WatcherParams p;
  return {std::hypot(p.detection_sigma_px, fp.bias_px.x()), std::hypot(p.detection_sigma_px, fp.bias_px.y())};
}
// A whole vest's, for the footprint's radius.
Eigen::Vector2d WholeSigma(const ViewFootprint& fp) {
  const WatcherParams p;
  const Eigen::Vector2d b = p.bias.Std(fp.radius_px, 1.0, 1.0, fp.half_height_px);
  return {std::hypot(p.detection_sigma_px, b.x()), std::hypot(p.detection_sigma_px, b.y())};
}
// The centroid within k sigma on both axes.
bool Within(const Case& c, const Eigen::Vector2d& sigma, double k) {
  return std::abs(c.error_uv.x()) <= k * sigma.x() && std::abs(c.error_uv.y()) <= k * sigma.y();
}

TEST(ViewFootprint, AWholeVestFillsItsFootprintAndIsNotWidened) {
  const CameraModel cam = Camera();
  int n = 0;
  for (double x : {-3.0, 0.0, 3.0}) {
    for (double y : {-2.0, 1.0}) {
      const OperatorScene scene(Eigen::Vector2d(x, y));
      const Case c = Look(cam, scene);
      ASSERT_TRUE(c.blob.found) << x << ", " << y;
      std::printf("  whole at (%.1f, %.1f): area %d of %.0f px^2 (fill %.2f), error (%.2f, %.2f) px, 3 sigma (%.2f, %.2f) px\n",
                  x, y, c.blob.area_px, c.fp.expected_area_px, c.fp.fill, c.error_uv.x(), c.error_uv.y(),
                  3 * WidenedSigma(c.fp).x(), 3 * WidenedSigma(c.fp).y());
      EXPECT_FALSE(c.fp.cut_by_border);
      EXPECT_GE(c.fp.fill, kWholeFill) << x << ", " << y;
      EXPECT_FALSE(c.fp.partial);
      // A whole vest spans its footprint's height (to within its rim and a
      // pixel) and is widened by no more than the model's whole-vest term
      // and the fill's shortfall.
      EXPECT_GE(c.fp.height_fill, kWholeHeight - 1.0 / c.fp.half_height_px) << x << ", " << y;
      const WatcherParams p;
      EXPECT_LE(c.fp.bias_px.x(), p.bias.Std(c.fp.radius_px, kWholeFill, 1.0, c.fp.half_height_px).x() + 1e-12);
      EXPECT_LE(c.fp.bias_px.y(),
                p.bias.Std(c.fp.radius_px, kWholeFill, kWholeHeight - 1.0 / c.fp.half_height_px, c.fp.half_height_px).y() +
                    1e-12);
      EXPECT_TRUE(Within(c, WidenedSigma(c.fp), 3)) << x << ", " << y;
      ++n;
    }
  }
  EXPECT_EQ(n, 6);
}

// She walks out of the image across its left edge: every view the
// detector still finds whose footprint the edge cuts is flagged, and its
// centroid is within the widened 3 sigma.
TEST(ViewFootprint, AVestAtTheImagesEdgeIsFlaggedAndItsBiasCovered) {
  const CameraModel cam = Camera();
  // The image's left edge on the floor, 9 m out along the optical axis.
  const Eigen::Vector3d axis = (cam.config().look_at - cam.config().position).normalized();
  const Eigen::Vector3d left = Eigen::Vector3d(-axis.y(), axis.x(), 0).normalized();  // to the image's left
  int cut = 0, uncovered_without_widening = 0;
  for (double s = 2.0; s <= 9.0; s += 0.02) {
    const Eigen::Vector3d p = cam.config().position + 9.0 * Eigen::Vector3d(axis.x(), axis.y(), 0).normalized() + s * left;
    const OperatorScene scene(p.head<2>());
    const Case c = Look(cam, scene);
    if (!c.blob.found || !c.fp.cut_by_border) continue;
    ++cut;
    uncovered_without_widening += !Within(c, WholeSigma(c.fp), 3);
    EXPECT_TRUE(c.fp.partial);
    EXPECT_GT(c.fp.bias_px.x(), WholeSigma(c.fp).x());  // cut across u: its bias grows there
    EXPECT_TRUE(Within(c, WidenedSigma(c.fp), 3)) << "s = " << s << ": fill " << c.fp.fill;
  }
  std::printf("  %d views cut by the edge; %d of them beyond 3 sigma without the widening\n", cut, uncovered_without_widening);
  EXPECT_GE(cut, 3);
  EXPECT_GE(uncovered_without_widening, 1);
}

// A column between the camera and her: as she steps past it, every partial
// view is flagged and covered.
TEST(ViewFootprint, AVestBehindAStationsCornerIsFlaggedAndItsBiasCovered) {
  const CameraModel cam = Camera();
  twin::MeshSet box;
  int partial = 0;
  // A column 2.2 m high (it hides the vest, not only the legs), 2 m in
  // front of (2, 0) on the camera's line; she steps sideways past it.
  const Eigen::Vector3d target(2.0, 0.0, 1.31);
  const Eigen::Vector3d column = target - 2.0 * (target - cam.config().position).normalized();
  box.parts = {twin::MakeBox("column", Eigen::Vector3d(0.2, 0.2, 1.1),
                             Eigen::Isometry3d(Eigen::Translation3d(column.x(), column.y(), 1.1)))};
  for (double y = -1.2; y <= 1.2; y += 0.02) {
    const OperatorScene scene(Eigen::Vector2d(2.0, y));
    const Case c = Look(cam, scene, &box);
    if (!c.blob.found || c.fp.fill >= kWholeFill) continue;
    ++partial;
    EXPECT_TRUE(c.fp.partial);
    EXPECT_GT(c.fp.bias_px.x(), WholeSigma(c.fp).x());
    EXPECT_TRUE(Within(c, WidenedSigma(c.fp), 3)) << "y = " << y << ": fill " << c.fp.fill;
  }
  std::printf("  %d partial views behind the column\n", partial);
  EXPECT_GE(partial, 3);
}

// A bar (a link, the carried load) passes in front of her from below: it
// takes the vest's lower part, the blob keeps its width and loses height,
// and its centroid moves up her body (image v) by about half the height
// lost. Every such view is covered within 3 sigma by the height term
// (CentroidBias::per_height_loss_v); without it (a whole vest's v bias: the
// area lost says nothing up her body) some are not.
TEST(ViewFootprint, ABarCuttingTheVestFromBelowIsCoveredUpHerBody) {
  const CameraModel cam = Camera();
  const Eigen::Vector2d at(1.0, 0.0);
  const OperatorScene scene(at);
  const Eigen::Vector3d chest = scene.chest();
  const Eigen::Vector3d to_cam = (cam.config().position - chest).cwiseProduct(Eigen::Vector3d(1, 1, 0)).normalized();
  const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(to_cam).normalized();
  WatcherParams no_height;
  no_height.bias.per_height_loss_v = 0.0;
  int cut = 0, uncovered_without = 0;
  // A panel 1 m in front of her towards the camera, 1.2 m wide and 0.8 m
  // high; its top edge rises through the camera's line of sight to the vest.
  for (double top = -0.40; top <= 0.40; top += 0.01) {
    const Eigen::Vector3d centre = chest + 1.0 * to_cam + Eigen::Vector3d(0, 0, top - 0.4);
    Eigen::Matrix3d Rb;
    Rb.col(0) = side;
    Rb.col(2) = Eigen::Vector3d::UnitZ();
    Rb.col(1) = Rb.col(2).cross(Rb.col(0));
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Rb;
    X.translation() = centre;
    twin::MeshSet bar;
    bar.parts = {twin::MakeBox("panel", Eigen::Vector3d(0.6, 0.05, 0.4), X)};
    const Case c = Look(cam, scene, &bar);
    if (!c.blob.found || c.fp.height_fill >= kWholeHeight - 0.05) continue;
    ++cut;
    const ViewFootprint fp0 = PredictFootprint(cam, chest, twin::ChestSemiAxes(twin::HumanBodyDims::FromStature(1.75)),
                                               c.blob, no_height.bias);
    const Eigen::Vector2d sigma0(std::hypot(no_height.detection_sigma_px, fp0.bias_px.x()),
                                 std::hypot(no_height.detection_sigma_px, fp0.bias_px.y()));
    uncovered_without += !Within(c, sigma0, 3);
    EXPECT_GT(c.fp.bias_px.y(), fp0.bias_px.y());
    EXPECT_TRUE(Within(c, WidenedSigma(c.fp), 3))
        << "bar top " << top << ": height fill " << c.fp.height_fill << ", fill " << c.fp.fill << ", error ("
        << c.error_uv.x() << ", " << c.error_uv.y() << ") px, sigma (" << WidenedSigma(c.fp).x() << ", "
        << WidenedSigma(c.fp).y() << ")";
  }
  std::printf("  %d views cut from below; %d beyond 3 sigma without the height term\n", cut, uncovered_without);
  EXPECT_GE(cut, 5);
  EXPECT_GE(uncovered_without, 1);
}

// She stands, arms hanging, turned to every heading in steps of 10 degrees
// before a camera that sees her from 7-9 m: from oblique headings an arm
// hides a side of the vest, the blob keeps 40-90 % of its footprint (no
// border or station flags it) and its centroid is up to 0.4 of the
// footprint's radius off the chest's pixel, for as long as she stands so. The bias that grows with the share lost (CentroidBias) covers
// every heading within 3 sigma; a whole vest's bias alone does not.
TEST(ViewFootprint, AnArmInFrontOfTheVestIsCoveredAtEveryHeading) {
  const CameraModel cam = Camera();
  const WatcherParams wp;
  int views = 0, hidden_in_part = 0, uncovered_by_a_whole_vests = 0;
  for (const Eigen::Vector2d& at : {Eigen::Vector2d(0.0, -1.0), Eigen::Vector2d(1.5, 0.5)}) {
    for (int deg = 0; deg < 360; deg += 10) {
      OperatorScene scene(at);
      const Eigen::Vector3d c = scene.chest();
      const Eigen::Isometry3d X_turn = Eigen::Translation3d(c) * Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
                                       Eigen::Translation3d(-c);
      for (auto& X : scene.pose) X = X_turn * X;
      const Case v = Look(cam, scene);
      if (!v.blob.found || v.fp.fill < wp.min_fill) continue;
      ++views;
      hidden_in_part += v.fp.fill < 0.95;
      uncovered_by_a_whole_vests += !Within(v, WholeSigma(v.fp), 3);
      EXPECT_TRUE(Within(v, WidenedSigma(v.fp), 3)) << "at (" << at.x() << ", " << at.y() << "), heading " << deg
                                                    << ": fill " << v.fp.fill << ", radius " << v.fp.radius_px;
    }
  }
  std::printf("  %d views; %d with under 95 %% of the footprint; %d beyond a whole vest's 3 sigma\n", views, hidden_in_part,
              uncovered_by_a_whole_vests);
  // Where the arm hides the vest's middle, the blob splits or vanishes (2 of 36 headings at each spot).
  EXPECT_GE(views, 64);
  EXPECT_GE(hidden_in_part, 16);
  EXPECT_GE(uncovered_by_a_whole_vests, 1);
}

}  // namespace
}  // namespace safecell::perception
