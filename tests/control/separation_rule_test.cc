// control/separation_rule.h: the allowed rate inverts the protective
// separation S_p, and braking from the rule's rate stops at least the
// intrusion distance C from a person who keeps coming (worst case, 1-D).
#include "control/separation_rule.h"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>

namespace safecell::control {
namespace {

TEST(SeparationRule, AllowedRateInvertsTheSeparation) {
  const SeparationParams p;
  for (double lambda : {0.0, 0.3, 0.8}) {
    for (double D : {0.6, 1.0, 2.5, 6.0}) {
      const double v = AllowedRate(p, 1.6, 0.3, lambda, D);
      ASSERT_GT(v, 0.0);
      EXPECT_NEAR(ProtectiveSeparation(p, 1.6, 0.3, lambda, v), D, 1e-12);
    }
  }
  // Closer than her reaction-time travel plus C: no rate at all, by how much.
  EXPECT_NEAR(AllowedRate(p, 1.6, 0.25, 0.5, 0.3), -(1.6 * 0.25 + 0.1 - 0.3), 1e-15);
}

// The guarantee, worst case in one dimension: the formation heads straight at
// her at lambda s_dot, she walks straight at it at v_h; at t = 0, D = S_p.
// The formation reacts after T_r and brakes at a_b; at its standstill the
// gap is still >= C.
TEST(SeparationRule, BrakingFromTheRuleStopsAtLeastCFromHer) {
  const SeparationParams p;  // v_h 1.6, T_r 0.25, a_b 2, C 0.1
  for (double lambda : {0.3, 0.6, 1.0}) {
    for (double s_dot0 : {0.2, 0.7, 1.0, 1.25}) {
      for (double v_h : {1.6, 2.0}) {
        const double D0 = ProtectiveSeparation(p, v_h, p.t_reaction, lambda, s_dot0);
        double D = D0, s_dot = s_dot0, t = 0.0;
        const double dt = 1e-5;
        while (s_dot > 0.0) {
          if (t >= p.t_reaction) s_dot = std::max(0.0, s_dot - p.brake_accel * dt);
          D -= (lambda * s_dot + v_h) * dt;
          t += dt;
        }
        // At the standstill (she keeps coming, but the formation is still):
        // the gap is C + what she has not yet covered of S_p's own terms.
        EXPECT_GE(D, p.intrusion - 1e-4) << "lambda " << lambda << " s_dot " << s_dot0 << " v_h " << v_h;
        EXPECT_NEAR(D, p.intrusion, 2e-4 + 1e-3 * s_dot0);  // and S_p is tight, not a loose bound
      }
    }
  }
}

}  // namespace
}  // namespace safecell::control
