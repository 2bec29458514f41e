// The protective separation distance against hand-worked cases
// (shared/ssm-reference.md section 3) and its defining properties.
#include "validation/ssm.h"

#include <gtest/gtest.h>

#include <cmath>

namespace safecell::validation {
namespace {

TEST(Ssm, TheWorkedCheckOfTheReference) {
  // v_h = 1.6 m/s, T_r = 0.15 s, a = 1 m/s^2, C' = C + Z_d + Z_r = 0.4 m, v_r = 0.5 m/s:
  // S_h = 1.6 (0.15 + 0.5) = 1.04, S_r = 0.075, S_s = 0.125 -> S_p = 1.64 m.
  SsmParams p;
  p.reaction_time = 0.15;
  p.robot_deceleration = 1.0;
  p.intrusion = 0.3;
  p.robot_uncertainty = 0.0;
  const SsmTerms s = ProtectiveSeparation(p, 0.0, 0.5, 0.1);
  EXPECT_NEAR(s.S_h, 1.04, 1e-12);
  EXPECT_NEAR(s.S_r, 0.075, 1e-12);
  EXPECT_NEAR(s.S_s, 0.125, 1e-12);
  EXPECT_NEAR(s.T_s, 0.5, 1e-12);
  EXPECT_NEAR(s.S_p, 1.64, 1e-12);
}

TEST(Ssm, AtStandstillOnlyThePersonsTravelAndTheAllowancesRemain) {
  // The stop threshold of the reference: C' + v_h T_r = 0.4 + 1.6 x 0.15 = 0.64 m.
  SsmParams p;
  p.reaction_time = 0.15;
  p.intrusion = 0.3;
  p.robot_uncertainty = 0.0;
  EXPECT_NEAR(ProtectiveSeparation(p, 0.0, 0.0, 0.1).S_p, 0.64, 1e-12);
  // A robot moving away counts as standing still.
  EXPECT_NEAR(ProtectiveSeparation(p, 0.0, -2.0, 0.1).S_p, 0.64, 1e-12);
}

TEST(Ssm, TheHumanSpeedNeverFallsBelowTheIso13855ValueAndAFasterOneCounts) {
  SsmParams p;
  EXPECT_DOUBLE_EQ(ProtectiveSeparation(p, 0.3, 0.0, 0.0).v_h, 1.6);
  EXPECT_DOUBLE_EQ(ProtectiveSeparation(p, -1.0, 0.0, 0.0).v_h, 1.6);
  EXPECT_DOUBLE_EQ(ProtectiveSeparation(p, 2.2, 0.0, 0.0).v_h, 2.2);
}

TEST(Ssm, GrowsWithTheRobotsSpeedAsTheQuadraticSays) {
  // S_p(v_r) = v_h (T_r + v_r / a) + v_r T_r + v_r^2 / (2 a) + const: check
  // its derivative v_h / a + T_r + v_r / a by central differences.
  SsmParams p;
  for (double v : {0.1, 0.5, 1.0, 2.0}) {
    const double h = 1e-6;
    const double fd = (ProtectiveSeparation(p, 0.0, v + h, 0.0).S_p - ProtectiveSeparation(p, 0.0, v - h, 0.0).S_p) / (2 * h);
    EXPECT_NEAR(fd, p.human_speed / p.robot_deceleration + p.reaction_time + v / p.robot_deceleration, 1e-6) << v;
  }
}

// Her reachable occupancy (control/human_reach.h): the body's travel plus
// the limb's, the limb's capped by its reach.
TEST(Ssm, ALimbAddsItsSpeedUntilItsReachIsUsedUp) {
  SsmParams p;
  p.reaction_time = 0.1;
  p.intrusion = 0.0;
  p.robot_uncertainty = 0.0;
  HumanApproach h;
  h.v_body = 1.6;
  h.limb = true;
  h.v_limb = 2.0;
  h.limb_room = 0.3;
  EXPECT_NEAR(ProtectiveSeparation(p, h, 0.0, 0.0).S_h, 0.2, 1e-12);  // the hand's 2 m/s x 0.1 s
  h.limb_room = 0.01;
  EXPECT_NEAR(ProtectiveSeparation(p, h, 0.0, 0.0).S_h, 0.16 + 0.01, 1e-12);  // its reach is used up
  // A foot at 5 m/s, a robot at 1 m/s: T = 0.1 + 1 s; the reach binds.
  h.v_limb = 5.0;
  h.limb_room = 0.3;
  const SsmTerms s = ProtectiveSeparation(p, h, 1.0, 0.0);
  EXPECT_NEAR(s.S_h, 1.6 * 1.1 + 0.3, 1e-12);
  EXPECT_NEAR(s.S_p, s.S_h + 0.1 + 0.5, 1e-12);
  // Her body running faster than the limb's figure: the limb is at least as fast.
  h.v_body = 3.0;
  h.v_limb = 2.0;
  EXPECT_NEAR(ProtectiveSeparation(p, h, 0.0, 0.0).S_h, 0.3, 1e-12);
  // A torso part: no limb term, the ISO 13855 floor on v_h.
  EXPECT_NEAR(ProtectiveSeparation(p, 0.0, 0.0, 0.0).S_h, 0.16, 1e-12);
}

TEST(Ssm, HerBodysApproachSpeedIsIso13855sOrTheMeasuredOne) {
  control::HumanReachParams r;
  EXPECT_DOUBLE_EQ(control::BodyApproachSpeed(r, 2.0, 0.3), 1.6);
  EXPECT_DOUBLE_EQ(control::BodyApproachSpeed(r, 0.5, 0.3), 2.0);  // within 0.5 m: K = 2000 mm/s
  EXPECT_DOUBLE_EQ(control::BodyApproachSpeed(r, 0.2, -1.0), 2.0);
  EXPECT_DOUBLE_EQ(control::BodyApproachSpeed(r, 2.0, 2.7), 2.7);  // running: the measured speed
}

}  // namespace
}  // namespace safecell::validation
