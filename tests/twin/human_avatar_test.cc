// The operator's body: feet never below the floor, the chest in a plausible
// band and on the path while walking, a stride that grows with speed, and a
// chest whose velocity and acceleration are the derivatives of its position.
#include "twin/human_avatar.h"

#include <gtest/gtest.h>

#include "twin/mesh_io.h"

namespace safecell::twin {
namespace {

OperatorScriptConfig Walks() {
  OperatorScriptConfig c;
  c.start = Eigen::Vector2d(0.5, 4.8);
  c.chest_height = 1.31;
  c.actions = {{OperatorAction::Kind::kPause, {}, 1.0, 1.0, "pause"},
               {OperatorAction::Kind::kWalk, Eigen::Vector2d(-0.5, 4.8), 0.8, 0.0, "step"},
               {OperatorAction::Kind::kWalk, Eigen::Vector2d(2.5, -4.6), 1.2, 0.0, "cross"},
               {OperatorAction::Kind::kWalk, Eigen::Vector2d(5.0, -5.0), 0.6, 0.0, "slow"}};
  return c;
}

TEST(HumanAvatar, FeetNeverGoBelowTheFloor) {
  const HumanAvatar avatar(Walks(), 1.75);
  const std::string dir = std::string(SAFECELL_SOURCE_DIR) + "/assets/meshes/human/";
  const MeshSet foot_l = LoadMeshSet(dir + "foot_l.glb", "foot_l"), foot_r = LoadMeshSet(dir + "foot_r.glb", "foot_r");
  double lowest = 1.0;
  for (double t = 0.0; t < avatar.script().end_time() + 1.0; t += 0.01) {
    const HumanPose pose = avatar.Pose(t);
    lowest = std::min(lowest, foot_l.Transformed(pose[static_cast<size_t>(HumanPart::kFootL)]).BoundingBox().min().z());
    lowest = std::min(lowest, foot_r.Transformed(pose[static_cast<size_t>(HumanPart::kFootR)]).BoundingBox().min().z());
  }
  EXPECT_GE(lowest, -1e-9);
  EXPECT_LT(lowest, 0.01);  // and they do come down to it
}

TEST(HumanAvatar, ChestStaysInABandAndOnThePath) {
  const HumanAvatar avatar(Walks(), 1.75);
  const double standing = avatar.dims().hip_height + avatar.dims().chest_z;
  EXPECT_NEAR(standing, 1.31, 0.01);
  for (double t = 0.0; t < avatar.script().end_time(); t += 0.01) {
    const OperatorState chest = avatar.Chest(t), path = avatar.script().At(t);
    // Drop + bob <= 3.5 cm; lateral sway <= 1 cm.
    ASSERT_LE(chest.p_WC.z(), standing + 1e-12) << t;
    ASSERT_GE(chest.p_WC.z(), standing - 0.035) << t;
    ASSERT_LE((chest.p_WC.head<2>() - path.p_WC.head<2>()).norm(), 0.01 + 1e-12) << t;
  }
}

// Turning back from a walk, the arms and hands swing round with the body at
// a human pace: no part's frame jumps across the body in one tick.
TEST(HumanAvatar, TurningBackMovesTheHandsAtAHumanPace) {
  OperatorScriptConfig c;
  c.start = Eigen::Vector2d(0, 0);
  c.chest_height = 1.31;
  c.actions = {{OperatorAction::Kind::kWalk, Eigen::Vector2d(-1.5, 0), 0.8, 0.0, "west"},
               {OperatorAction::Kind::kPause, {}, 1.0, 2.0, "pause"},
               {OperatorAction::Kind::kWalk, Eigen::Vector2d(1.5, 0), 0.8, 0.0, "back"}};
  const HumanAvatar avatar(c, 1.75);
  const OperatorScript script(c);
  const double t0 = script.legs()[2].t0, dt = 1e-3;
  HumanPose prev = avatar.Pose(t0 - 0.1);
  double worst = 0.0;
  for (double t = t0 - 0.1 + dt; t < t0 + 1.0; t += dt) {
    const HumanPose now = avatar.Pose(t);
    for (HumanPart part : {HumanPart::kHandL, HumanPart::kHandR, HumanPart::kForearmL, HumanPart::kForearmR}) {
      const auto i = static_cast<size_t>(part);
      worst = std::max(worst, (now[i].translation() - prev[i].translation()).norm() / dt);
    }
    prev = now;
  }
  // A half turn in 0.8 s (peak 5.9 rad/s) with the hands about 0.3 m from
  // the body's axis, plus the walk: a few m/s; before the turn was smooth
  // the hands jumped 0.66 m in one tick (660 m/s).
  EXPECT_LT(worst, 4.0);
}

TEST(HumanAvatar, StrideGrowsWithSpeed) {
  const HumanAvatar avatar(Walks(), 1.75);
  // Walk ratio 0.39 m s: step = sqrt(0.39 v) up to the rest regularization.
  EXPECT_NEAR(avatar.StepLength(1.2), std::sqrt(0.39 * 1.2), 0.02);
  EXPECT_LT(avatar.StepLength(0.6), avatar.StepLength(0.9));
  EXPECT_LT(avatar.StepLength(0.9), avatar.StepLength(1.2));
  // Over a leg, the phase advances by distance / stride (2 steps per stride).
  const auto& legs = avatar.script().legs();
  const auto& cross = legs[2];
  const double strides = avatar.Phase(cross.t1) - avatar.Phase(cross.t0);
  EXPECT_GT(strides, cross.length / (2.0 * avatar.StepLength(1.2)) * 0.95);
  EXPECT_LT(strides, cross.length / (2.0 * avatar.StepLength(0.3)));
}

TEST(HumanAvatar, ChestDerivativesAreConsistent) {
  const HumanAvatar avatar(Walks(), 1.75);
  const double h = 1e-4;
  for (double t = 0.3; t < avatar.script().end_time(); t += 0.173) {
    const OperatorState a = avatar.Chest(t - h), b = avatar.Chest(t), c = avatar.Chest(t + h);
    EXPECT_LT(((c.p_WC - a.p_WC) / (2 * h) - b.v_WC).norm(), 1e-5) << t;
    EXPECT_LT(((c.v_WC - a.v_WC) / (2 * h) - b.a_WC).norm(), 1e-3) << t;
  }
}

TEST(HumanAvatar, ReachingBringsTheRightHandToTheTarget) {
  OperatorScriptConfig c = Walks();
  c.actions = {{OperatorAction::Kind::kPause, {}, 1.0, 10.0, "stand"}};
  const Eigen::Vector3d target(1.2, 4.8, 1.2);
  const HumanAvatar avatar(c, 1.75, {{2.0, 3.0, target}});
  auto hand = [&](double t) -> Eigen::Vector3d {
    return avatar.Pose(t)[static_cast<size_t>(HumanPart::kHandR)].translation();
  };
  const double before = (hand(1.0) - target).norm(), during = (hand(3.5) - target).norm();
  EXPECT_LT(during, before - 0.2);
  EXPECT_NEAR((hand(6.0) - target).norm(), before, 1e-9);  // back after the gesture
}

}  // namespace
}  // namespace safecell::twin
