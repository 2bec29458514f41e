// The association's pieces: the gated minimum-cost assignment (optimal
// where nearest-first is not) and the pixel Mahalanobis distance against
// its definition.
#include <gtest/gtest.h>

#include <limits>

#include "perception/association.h"

namespace safecell::perception {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Association, TheAssignmentIsTheLeastTotalCostNotNearestFirst) {
  // Nearest first would give row 0 column 0 (1.0) and leave row 1 with 9.0;
  // the optimum crosses them (2.0 + 2.0).
  const std::vector<std::vector<double>> cost = {{1.0, 2.0}, {2.0, 9.0}};
  EXPECT_EQ(AssignMinCost(cost, kPixelGate2), (std::vector<int>{1, 0}));
  // A column nobody may take (inf) and a row better left unassigned (cost above the gate).
  const std::vector<std::vector<double>> gated = {{kInf, 3.0}, {kInf, 1.0}, {20.0, kInf}};
  EXPECT_EQ(AssignMinCost(gated, kPixelGate2), (std::vector<int>{-1, 1, -1}));
  EXPECT_EQ(AssignMinCost({}, kPixelGate2), std::vector<int>{});
  EXPECT_EQ(AssignMinCost({{}, {}}, kPixelGate2), (std::vector<int>{-1, -1}));
}

TEST(Association, ThePixelDistanceIsMahalanobisOfTheProjection) {
  CameraConfig c;
  c.position = Eigen::Vector3d(0, 0, 0);
  c.look_at = Eigen::Vector3d(0, 5, 0);
  const CameraModel cam(c);
  const Eigen::Vector3d p(0.2, 5.0, 0.1);
  const Eigen::Vector2d uv = cam.ProjectWorld(p);
  // Certain position: the distance is the pixel offset over the detection noise.
  EXPECT_NEAR(PixelMahalanobis2(cam, p, Eigen::Matrix3d::Zero(), uv + Eigen::Vector2d(3.0, 4.0), 2.0), 25.0 / 4.0, 1e-9);
  // Position uncertainty along the ray does not move the pixel; across it, it does (by f sigma / depth).
  const Eigen::Vector3d ray = (p - c.position).normalized();
  const Eigen::Matrix3d along = 0.25 * ray * ray.transpose();
  EXPECT_NEAR(PixelMahalanobis2(cam, p, along, uv + Eigen::Vector2d(3.0, 4.0), 2.0), 25.0 / 4.0, 1e-3);
  const Eigen::Matrix3d across = 0.01 * Eigen::Matrix3d::Identity();  // 10 cm at 5 m: about f / 50 px
  EXPECT_LT(PixelMahalanobis2(cam, p, across, uv + Eigen::Vector2d(3.0, 4.0), 2.0), 25.0 / 4.0);
  EXPECT_EQ(PixelMahalanobis2(cam, Eigen::Vector3d(0, -5, 0), Eigen::Matrix3d::Zero(), uv, 2.0), kInf);  // behind
}

}  // namespace
}  // namespace safecell::perception
