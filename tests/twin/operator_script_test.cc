#include "twin/operator_script.h"

#include <gtest/gtest.h>

#include <cmath>

namespace safecell::twin {
namespace {

OperatorScriptConfig Script() {
  OperatorScriptConfig c;
  c.start = Eigen::Vector2d(0, 0);
  c.chest_height = 1.3;
  c.ramp_time = 0.8;
  c.actions = {{OperatorAction::Kind::kPause, {}, 1.0, 2.0, "pause"},
               {OperatorAction::Kind::kWalk, Eigen::Vector2d(6, 8), 1.2, 0.0, "walk"},
               {OperatorAction::Kind::kWalk, Eigen::Vector2d(6, 8.3), 1.2, 0.0, "short walk"}};
  return c;
}

TEST(OperatorScript, TimingAndEndpoints) {
  const OperatorScript s(Script());
  ASSERT_EQ(s.legs().size(), 3u);
  EXPECT_DOUBLE_EQ(s.legs()[1].t0, 2.0);
  EXPECT_NEAR(s.legs()[1].t1, 2.0 + 10.0 / 1.2 + 0.8, 1e-12);  // L / v + ramp
  // A leg too short for the cruise speed: the two ramps meet (v = L / ramp).
  EXPECT_NEAR(s.legs()[2].speed, 0.3 / 0.8, 1e-12);
  EXPECT_TRUE(s.At(1.0).p_WC.isApprox(Eigen::Vector3d(0, 0, 1.3)));
  EXPECT_TRUE(s.At(100.0).p_WC.isApprox(Eigen::Vector3d(6, 8.3, 1.3)));
  EXPECT_EQ(s.At(100.0).v_WC.norm(), 0.0);
  // Cruise speed reached in the middle of the long walk.
  EXPECT_NEAR(s.At(6.0).v_WC.norm(), 1.2, 1e-12);
}

TEST(OperatorScript, VelocityAndAccelerationAreDerivativesOfPosition) {
  const OperatorScript s(Script());
  const double h = 1e-5;
  for (double t = 0.05; t < s.end_time() + 1.0; t += 0.0731) {
    const auto a = s.At(t - h), b = s.At(t), c = s.At(t + h);
    EXPECT_LT(((c.p_WC - a.p_WC) / (2 * h) - b.v_WC).norm(), 1e-7) << t;
    EXPECT_LT(((c.v_WC - a.v_WC) / (2 * h) - b.a_WC).norm(), 1e-5) << t;
  }
  // Continuous velocity at leg boundaries (no jumps anywhere).
  for (const auto& leg : s.legs()) {
    EXPECT_LT((s.At(leg.t0 + 1e-9).v_WC - s.At(leg.t0 - 1e-9).v_WC).norm(), 1e-6);
    EXPECT_LT((s.At(leg.t1 + 1e-9).v_WC - s.At(leg.t1 - 1e-9).v_WC).norm(), 1e-6);
  }
}

// She turns towards a new walk while setting off, the short way round, over
// the ramp (a smoothstep: peak rate 1.5 turn / ramp), never in one tick.
TEST(OperatorScript, SheTurnsWhileSettingOffNeverSpinsInOneTick) {
  OperatorScriptConfig c;
  c.start = Eigen::Vector2d(0, 0);
  c.ramp_time = 0.8;
  c.actions = {{OperatorAction::Kind::kWalk, Eigen::Vector2d(-2, 0), 1.0, 0.0, "west"},
               {OperatorAction::Kind::kPause, {}, 1.0, 1.0, "pause"},
               {OperatorAction::Kind::kWalk, Eigen::Vector2d(3, 0), 1.0, 0.0, "back east"},
               {OperatorAction::Kind::kWalk, Eigen::Vector2d(3, 3), 1.0, 0.0, "north"}};
  const OperatorScript s(c);
  const double dt = 1e-3;
  double yaw_prev = s.At(0.0).facing_yaw, worst_rate = 0.0;
  EXPECT_NEAR(yaw_prev, M_PI, 1e-12);  // faces the first walk from the start
  for (double t = dt; t < s.end_time(); t += dt) {
    const double yaw = s.At(t).facing_yaw;
    worst_rate = std::max(worst_rate, std::abs(std::remainder(yaw - yaw_prev, 2 * M_PI)) / dt);
    yaw_prev = yaw;
  }
  EXPECT_LE(worst_rate, 1.5 * M_PI / 0.8 * 1.001);  // the half-turn's smoothstep peak
  // At the end of each ramp she faces her walk.
  const auto& legs = s.legs();
  EXPECT_NEAR(std::remainder(s.At(legs[2].t0 + 0.8).facing_yaw - 0.0, 2 * M_PI), 0.0, 1e-9);
  EXPECT_NEAR(std::remainder(s.At(legs[3].t0 + 0.8).facing_yaw - M_PI / 2, 2 * M_PI), 0.0, 1e-9);
}

TEST(OperatorScript, RejectsBadActions) {
  OperatorScriptConfig c = Script();
  c.actions[1].speed = 0.0;
  EXPECT_THROW(OperatorScript{c}, std::invalid_argument);
  c = Script();
  c.actions[0].duration = -1.0;
  EXPECT_THROW(OperatorScript{c}, std::invalid_argument);
}

}  // namespace
}  // namespace safecell::twin
