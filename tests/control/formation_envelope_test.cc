// control/formation_envelope.h: the envelope's distance to a person's disc
// and its rates in the path parameter and in her motion, against central
// finite differences; the speed bound per unit path rate.
#include "control/formation_envelope.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace safecell::control {
namespace {

FormationEnvelope TwoPartEnvelope() {
  return FormationEnvelope({{"base", Vector2(1.2, -0.6), Vector2(1.2, -0.6), 0.6, 0.0, 1.1, false},
                            {"arm", Vector2(1.2, -0.6), Vector2(0.3, -0.2), 0.35, -0.1, 0.6, true},
                            {"load", Vector2::Zero(), Vector2::Zero(), 0.6, -0.1, 0.1, true}});
}

FormationPose PoseAlong(double s) {
  // Translating and turning: p_L(s) = p0 + s v, yaw(s) = yaw0 + s w.
  FormationPose p;
  p.p_WL = Vector3(0.3 + 0.4 * s, -0.2 + 0.25 * s, 1.1);
  p.yaw = 0.3 + 0.2 * s;
  p.dp_ds = Vector2(0.4, 0.25);
  p.dyaw_ds = 0.2;
  return p;
}

TEST(FormationEnvelope, DistanceRatesMatchFiniteDifferences) {
  const FormationEnvelope env = TwoPartEnvelope();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    PersonDisc person{Vector2(u(rng), u(rng)), Vector2(0.3 * u(rng), 0.3 * u(rng)), 0.4};
    const double s = 0.25 * (u(rng) + 4.0);
    const EnvelopeProximity e = env.Proximity(PoseAlong(s), person);
    if (e.distance < 0.05) continue;  // the derivative is of the smooth part (apart)
    const double h = 1e-6;
    const double d_plus = env.Proximity(PoseAlong(s + h), person).distance;
    const double d_minus = env.Proximity(PoseAlong(s - h), person).distance;
    const double fd_s = (d_plus - d_minus) / (2 * h);
    PersonDisc ahead = person, behind = person;
    ahead.p += h * person.v;
    behind.p -= h * person.v;
    const double fd_t = (env.Proximity(PoseAlong(s), ahead).distance - env.Proximity(PoseAlong(s), behind).distance) /
                        (2 * h);
    // Central differences of a C^1 function with h = 1e-6: O(h^2) truncation,
    // O(1e-16 / h) rounding; 1e-7 bounds both. A witness switching part
    // inside [s - h, s + h] would break it: those are the only skips.
    if (env.Proximity(PoseAlong(s + h), person).part != e.part ||
        env.Proximity(PoseAlong(s - h), person).part != e.part) {
      continue;
    }
    EXPECT_NEAR(e.dD_ds, fd_s, 1e-7) << "trial " << trial;
    EXPECT_NEAR(e.dD_dt_person, fd_t, 1e-7) << "trial " << trial;
    ++checked;
  }
  EXPECT_GT(checked, 150);
  // The speed bound bounds the rate of every part (here of the witness).
  EXPECT_NEAR(env.SpeedPerRate(PoseAlong(0.0)), std::hypot(0.4, 0.25) + 0.2 * env.plan_radius(), 1e-15);
}

}  // namespace
}  // namespace safecell::control
