// The shield's catch-up bound (control/catch_up_profile.h), checked at every
// sample of the path: never below the nominal rate, the nominal rate in a
// dwell, within the joints' share everywhere it exceeds 1, and braked ahead
// so that a formation at the cap can follow it down at the declared rate.
// And in the shield: after a stop, the path rate never exceeds the cap.
#include "control/catch_up_profile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "control/load_transport_path.h"
#include "control/shield.h"

namespace safecell::control {
namespace {

// Two workers: rest 2 s, a 4 s lift, a 10 s carry, rest 2 s.
struct Carry {
  Carry()
      : task(2),
        path(task,
             {{Vector3(-4, 0, 0.85), 0, 0, 2.0},
              {Vector3(-4, 0, 1.10), 0, 4.0, 0.0},
              {Vector3(4, 0, 1.10), 0.5, 10.0, 2.0}},
             {{Vector3(0, 0.4, 0), Vector3::Zero()}, {Vector3(0, -0.4, 0), Vector3::Zero()}}) {}
  // A joint share like the cell's: the load's speed per unit rate over 1 m/s.
  JointRateUse Use(double step) const {
    JointRateUse u;
    u.step = step;
    for (double s = 0.0; s <= path.final_s() + 1e-9; s += step) u.use.push_back(path.LoadAt(s).dp.norm() / 1.0);
    return u;
  }
  TaskFunction task;
  LoadTransportPath path;
};

TEST(CatchUpProfile, NeverBelowNominalAndNominalInADwell) {
  Carry c;
  const CatchUpParams p{3.0, 0.9, 1.0};
  const CatchUpProfile prof(c.path, p, c.Use(0.02));
  for (double s = 0.0; s <= c.path.final_s(); s += 1e-3) {
    const double cap = prof.RateCap(s);
    ASSERT_GE(cap, 1.0) << "s = " << s;
    ASSERT_LE(cap, p.top_rate) << "s = " << s;
    if (c.path.DwellEnd(s) > s) {
      ASSERT_EQ(cap, 1.0) << "s = " << s << " lies in a dwell";
    }
  }
}

TEST(CatchUpProfile, KeepsEveryJointWithinItsShare) {
  Carry c;
  const CatchUpParams p{3.0, 0.9, 1.0};
  const JointRateUse use = c.Use(0.005);  // finer than the profile's table: between its samples too
  const CatchUpProfile prof(c.path, p, c.Use(0.02));
  long above_nominal = 0;
  for (size_t k = 0; k < use.use.size(); ++k) {
    const double s = k * use.step;
    const double cap = prof.RateCap(s);
    if (cap <= 1.0) continue;
    ++above_nominal;
    // Where the nominal program itself uses less than the share, the cap's
    // motion uses at most the share (1e-9: rounding).
    ASSERT_LE(cap * use.use[k], p.joint_fraction + 1e-9) << "s = " << s;
  }
  EXPECT_GT(above_nominal, static_cast<long>(use.use.size() / 4)) << "a catch-up faster than nominal somewhere";
  // In the middle of the carry the load moves at 1.875 x 8 m / 10 s = 1.5 m/s
  // at rate 1: more than 0.9 of the limit already, so no catch-up there.
  EXPECT_EQ(prof.RateCap(2.0 + 4.0 + 5.0), 1.0);
}

TEST(CatchUpProfile, IsBrakedAheadAtItsAcceleration) {
  Carry c;
  for (const double accel : {0.5, 1.0, 2.0}) {
    const CatchUpParams p{3.0, 0.9, accel};
    const CatchUpProfile prof(c.path, p, c.Use(0.02));
    // Following the cap forward in time (ds = rate dt), braking at most at
    // accel keeps the rate at or below the cap: d(rate^2)/ds >= -2 accel.
    const double ds = 1e-3;
    for (double s = 0.0; s + ds <= c.path.final_s(); s += ds) {
      const double a = prof.RateCap(s), b = prof.RateCap(s + ds);
      ASSERT_GE(b * b - a * a, -2.0 * accel * ds * (1.0 + 1e-9) - 1e-12) << "s = " << s << " accel " << accel;
    }
  }
}

TEST(CatchUpProfile, WithoutTheJointsNoCatchUpFasterThanNominal) {
  Carry c;
  // No joint table, or one whose shares are all unknown (+inf): rate 1.
  JointRateUse unknown = c.Use(0.02);
  for (double& u : unknown.use) u = std::numeric_limits<double>::infinity();
  for (const JointRateUse& joints : {JointRateUse{}, unknown}) {
    const CatchUpProfile none(c.path, {2.5, 0.9, 1.0}, joints);
    for (double s = 0.0; s <= c.path.final_s(); s += 0.01) ASSERT_EQ(none.RateCap(s), 1.0) << "s = " << s;
  }
  // Shares of zero (a path that does not move the joints): the top rate
  // between dwells.
  JointRateUse still = c.Use(0.02);
  for (double& u : still.use) u = 0.0;
  EXPECT_EQ(CatchUpProfile(c.path, {2.5, 0.9, 1.0}, still).RateCap(2.0 + 4.0 + 5.0), 2.5);
}

TEST(CatchUpProfile, AJointTableFinerThanTheProfileIsReadOverTheWholeSpan) {
  Carry c;
  const CatchUpParams p{3.0, 0.9, 1.0};
  const JointRateUse fine = c.Use(0.005);
  const CatchUpProfile prof(c.path, p, fine);  // profile step 0.02, joint step 0.005
  for (size_t k = 0; k < fine.use.size(); ++k) {
    const double s = k * fine.step;
    if (prof.RateCap(s) > 1.0) {
      ASSERT_LE(prof.RateCap(s) * fine.use[k], p.joint_fraction + 1e-9) << "s = " << s;
    }
  }
}

TEST(CatchUpProfile, ADwellShorterThanATableStepIsHeldToNominal) {
  TaskFunction task(2);
  const LoadTransportPath path(task,
                               {{Vector3(-4, 0, 1.1), 0, 0, 0.0},
                                {Vector3(0, 0, 1.1), 0, 4.0, 0.005},  // 5 ms at rest
                                {Vector3(4, 0, 1.1), 0, 4.0, 0.0}},
                               {{Vector3(0, 0.4, 0), Vector3::Zero()}, {Vector3(0, -0.4, 0), Vector3::Zero()}});
  JointRateUse still;
  for (double s = 0.0; s <= path.final_s() + 1e-9; s += 0.02) still.use.push_back(0.0);
  const CatchUpProfile prof(path, {3.0, 0.9, 1.0}, still);
  for (double s = 4.0; s <= 4.005; s += 1e-3) EXPECT_EQ(prof.RateCap(s), 1.0) << "s = " << s;
}

TEST(CatchUpProfile, RefusesWhatIsNotARateBound) {
  Carry c;
  EXPECT_THROW(CatchUpProfile(c.path, {0.9, 0.9, 1.0}), std::invalid_argument);
  EXPECT_THROW(CatchUpProfile(c.path, {std::numeric_limits<double>::infinity(), 0.9, 1.0}), std::invalid_argument);
  EXPECT_THROW(CatchUpProfile(c.path, {2.0, 0.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(CatchUpProfile(c.path, {2.0, 1.1, 1.0}), std::invalid_argument);
  EXPECT_THROW(CatchUpProfile(c.path, {2.0, 0.9, 0.0}), std::invalid_argument);
}

// In the shield: a person stands by the path's start and leaves; the
// formation stops, then catches up, and on every tick its path rate is
// within the cap, and above 1 somewhere (it does catch up faster).
TEST(CatchUpProfile, TheShieldsRateStaysUnderTheCapAfterAStop) {
  Carry c;
  const FormationEnvelope env({{"a", Vector2(0, 0.9), Vector2(0, 0.9), 0.5, 0.0, 1.2, false},
                               {"b", Vector2(0, -0.9), Vector2(0, -0.9), 0.5, 0.0, 1.2, false},
                               {"load", Vector2::Zero(), Vector2::Zero(), 0.6, -0.1, 0.1, true}});
  SafetyLayerParams params;
  const JointRateUse use = c.Use(0.02);
  Shield shield(c.path, params, env, use);
  const double dt = 1e-3;
  double max_rate = 0.0, worst_excess = -1.0;
  bool stopped = false;
  for (long k = 0; k * dt <= 40.0; ++k) {
    const double t = k * dt;
    std::vector<OperatorEstimate> persons;
    if (t < 8.0) {
      OperatorEstimate e;
      e.t_capture = t;
      e.p_WO = Vector3(-2.0, 1.8, 1.3);  // beside the carry's start, within reach
      persons.push_back(e);
    }
    shield.Step(t, persons, dt, nullptr);
    const SafetyStatus& st = shield.status();
    stopped = stopped || st.mode == SafetyMode::kStandstill;
    max_rate = std::max(max_rate, st.s_r_dot);
    worst_excess = std::max(worst_excess, st.s_r_dot - shield.catch_up().RateCap(st.s_r));
  }
  EXPECT_TRUE(stopped) << "she stood within reach: the formation held";
  EXPECT_GT(max_rate, 1.2) << "it caught up faster than nominal where the joints allow";
  EXPECT_LE(worst_excess, 1e-6) << "the rate within the cap where each step ends";
}

}  // namespace
}  // namespace safecell::control
