// The watchers end to end on rendered images: two-view triangulation of the
// vest across the cell (alone, and with the arms' self-occlusion), each vest
// colour finding its own person, a robot link hiding the vest, the same
// seed giving the same images, and noise in pieces equal to one pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <opencv2/core.hpp>
#include <vector>

#include "perception/camera_model.h"
#include "perception/fusion.h"
#include "perception/image_noise.h"
#include "perception/renderer.h"
#include "perception/vest_detector.h"
#include "tests/perception/operator_scene.h"
#include "twin/human_avatar.h"
#include "twin/mesh_io.h"

namespace safecell::perception {
namespace {

using testing::kMeshes;
using testing::OperatorScene;
using testing::PaperCamera;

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
  const twin::MeshSet chassis = twin::LoadMeshSet(kMeshes + "worker/base_link.glb", "base_link");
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

}  // namespace
}  // namespace safecell::perception

namespace safecell::perception {
namespace {

// One view's information with a std per image axis: equal stds give the
// isotropic information; unequal ones constrain the camera's x and y
// directions across the ray by distance x sigma / f each, nothing along it;
// and a pixel step of one sigma along u (v) moves the ray's point at that
// range by one std: Mahalanobis distance 1 to within 3 %, the pinhole's
// off-axis obliquity that distance x sigma / f leaves out (cos^2 of the
// angle off the optical axis, under 10 degrees here: 3 %) and the lens's
// distortion.
TEST(Watchers, RayInformationPerImageAxisMatchesTheCamerasGeometry) {
  const CameraModel cam(testing::PaperCamera(Eigen::Vector3d(-7.5, 5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  for (const Eigen::Vector3d& p_W : {Eigen::Vector3d(0, 0, 1.3), Eigen::Vector3d(2.5, -1.0, 1.2), Eigen::Vector3d(-3, 2, 1.4)}) {
    const Eigen::Vector2d uv = cam.ProjectWorld(p_W);
    const Eigen::Matrix3d iso = RayInformation(cam, uv, p_W, 0.4);
    const Eigen::Matrix3d same = RayInformation(cam, uv, p_W, Eigen::Vector2d(0.4, 0.4));
    EXPECT_LT((iso - same).norm(), 1e-9 * iso.norm());
    const Eigen::Vector2d sigma(0.9, 0.2);
    const Eigen::Matrix3d J = RayInformation(cam, uv, p_W, sigma);
    const Eigen::Vector3d o = cam.X_WC().translation();
    const Eigen::Vector3d r = cam.PixelRay_W(uv).normalized();
    const double range = (p_W - o).norm();
    EXPECT_LT((J * r).norm(), 1e-9 * J.norm());
    for (int axis = 0; axis < 2; ++axis) {
      Eigen::Vector2d step = Eigen::Vector2d::Zero();
      step(axis) = sigma(axis);
      const Eigen::Vector3d q = o + range * cam.PixelRay_W(uv + step).normalized();
      const Eigen::Vector3d d = q - (o + range * r);
      EXPECT_NEAR(d.dot(J * d), 1.0, 0.03) << "axis " << axis << " at " << p_W.transpose();
      // The step is along one of the information's principal directions.
      const Eigen::Vector3d e = (J * d).normalized();
      EXPECT_NEAR(std::abs(e.dot(d.normalized())), 1.0, 1e-3);
    }
  }
}

}  // namespace
}  // namespace safecell::perception
