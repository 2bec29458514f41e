// sim/motion_bound.h: the validation's bound on how far a rigid body's
// points moved between two poses. Checked against the points themselves
// (the vertices of a body at their farthest, random directions) over random
// motions from large to 1e-9 rad, where rounding matters; and never looser
// than the angle-axis bound it replaced (|d o| + theta rho).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/motion_bound.h"

namespace safecell::sim {
namespace {

Eigen::Isometry3d Pose(std::mt19937& rng, double angle, double shift) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  axis.normalize();
  Eigen::Vector3d t(n(rng), n(rng), n(rng));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  X.translation() = shift * t;
  return X;
}

TEST(MotionBound, EveryPointWithinRhoMovesNoFartherThanTheBound) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double rho = 1.7;
  long pairs = 0;
  for (const double angle : {1.0, 0.1, 1e-3, 1e-6, 1e-9, 0.0}) {
    for (const double shift : {0.0, 1e-9, 1e-4, 0.05}) {
      for (int trial = 0; trial < 200; ++trial) {
        const Eigen::Isometry3d X0 = Pose(rng, 3.0 * u(rng), 2.0);
        const Eigen::Isometry3d dX = Pose(rng, angle, shift);
        const Eigen::Isometry3d X1 = X0 * dX;
        const double bound = RigidDisplacementBound(X0, X1, rho);
        // Points at the farthest radius (the worst case) and inside.
        for (int k = 0; k < 50; ++k) {
          Eigen::Vector3d p(n(rng), n(rng), n(rng));
          p *= (k % 2 ? rho : rho * u(rng)) / p.norm();
          const double moved = (X1 * p - X0 * p).norm();
          ASSERT_LE(moved, bound) << "angle " << angle << " shift " << shift;
        }
        // Never looser than |d o| + theta rho, but for its slack: the root
        // of kTraceSlack plus the trace's own rounding (~1e-15, well under
        // another kTraceSlack), times rho.
        const double arc = (X1.translation() - X0.translation()).norm() + angle * rho;
        EXPECT_LE(bound, arc + rho * std::sqrt(2.0 * kTraceSlack));
        ++pairs;
      }
    }
  }
  EXPECT_EQ(pairs, 6 * 4 * 200);
}

TEST(MotionBound, ThePointOnTheRotationsEquatorAtRhoAttainsIt) {
  // A rotation by theta about z moves (rho, 0, 0) along its chord 2 rho sin(theta/2).
  const double rho = 0.8, theta = 0.3;
  Eigen::Isometry3d X1 = Eigen::Isometry3d::Identity();
  X1.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double bound = RigidDisplacementBound(Eigen::Isometry3d::Identity(), X1, rho);
  EXPECT_NEAR(bound, 2.0 * rho * std::sin(theta / 2.0), 1e-7 * rho);
  EXPECT_LT(bound, theta * rho);  // the chord is shorter than the arc
}

TEST(MotionBound, APoseThatIsNotFiniteBoundsNothing) {
  Eigen::Isometry3d X1 = Eigen::Isometry3d::Identity();
  X1.translation().x() = std::nan("");
  EXPECT_EQ(RigidDisplacementBound(Eigen::Isometry3d::Identity(), X1, 1.0), std::numeric_limits<double>::infinity());
  X1 = Eigen::Isometry3d::Identity();
  X1.linear()(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(RigidDisplacementBound(Eigen::Isometry3d::Identity(), X1, 1.0), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace safecell::sim
