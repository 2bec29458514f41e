// The shield on hand-made cases: the safety channel's stop ramp (exact),
// ISO 13855's approach distance, and the shield on a straight carry. The
// properties are checked on every tick of the phase they claim: each step
// taken verified; a person walking at the formation never within her
// reach of it while it moves; one failsafe per encounter under noisy
// estimates (hysteresis); a lost person stops the formation before her
// last estimate's reachable set could reach it; two persons each her own.
#include "control/shield.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "control/load_transport_path.h"
#include "control/safe_stop.h"

namespace safecell::control {
namespace {

TEST(SafeStopRamp, VelocitiesRampLinearlyToExactlyZeroAndStayThere) {
  SafeStopRamp ramp;
  const double dt = 1e-3;
  StopCommand cmd{true, 1, 2.0, 0.25};
  Vector q_dot(3);
  q_dot << 0.5, -1.2, 0.03;
  const Vector q_dot0 = q_dot;
  Vector y;
  for (int k = 0; k < 400; ++k) {
    const double t = 2.0 + k * dt;
    ramp.Command(cmd, t, dt, q_dot, &y);
    q_dot += dt * y;  // the plant's integration
    const double scale = std::max(0.0, 1.0 - (k + 1) * dt / 0.25);
    ASSERT_LE((q_dot - scale * q_dot0).cwiseAbs().maxCoeff(), 1e-14) << "tick " << k;
  }
  EXPECT_LE(q_dot.cwiseAbs().maxCoeff(), 1e-15);
  // A new stop takes the velocities it finds.
  q_dot << 0.1, 0.0, 0.0;
  cmd.id = 2;
  cmd.t0 = 3.0;
  ramp.Command(cmd, 3.0, dt, q_dot, &y);
  EXPECT_NEAR(y(0), -0.1 / 0.25, 1e-12);
}

TEST(HumanReach, ApproachDistanceFollowsIso13855) {
  HumanReachParams p;
  EXPECT_NEAR(ApproachDistance(p, 0.1, 0.0), 0.2, 1e-15);   // 2.0 m/s while S <= 0.5 m
  EXPECT_NEAR(ApproachDistance(p, 0.25, 0.0), 0.5, 1e-15);
  EXPECT_NEAR(ApproachDistance(p, 0.3, 0.0), 0.5, 1e-15);   // then 1.6 m/s, but at least 0.5 m
  EXPECT_NEAR(ApproachDistance(p, 1.0, 0.0), 1.6, 1e-15);
  EXPECT_NEAR(ApproachDistance(p, 1.0, 2.5), 2.5, 1e-15);   // her measured speed when faster
  // Never shrinking with the horizon.
  double last = 0.0;
  for (double T = 0.0; T < 3.0; T += 1e-3) {
    const double d = ApproachDistance(p, T, 0.0);
    ASSERT_GE(d, last - 1e-15);
    last = d;
  }
}

// ---- the shield on a straight carry -----------------------------------------

struct Tick {
  double t;
  SafetyStatus st;
  bool stop;
};

class Sink : public EventSink {
 public:
  void Emit(double t, EventKind kind, const std::string& detail) override {
    if (kind == EventKind::kTransition) transitions.push_back({t, detail});
  }
  int Count(const std::string& what) const {
    int n = 0;
    for (const auto& [t, d] : transitions) n += d.find(what) != std::string::npos;
    return n;
  }
  std::vector<std::pair<double, std::string>> transitions;
};

// Two workers carry a load 10 m along +x in 20 s (at rest 1 s before and after).
struct LineCell {
  LineCell()
      : task(2),
        path(task, {{Vector3(-5, 0, 1), 0, 0, 1.0}, {Vector3(5, 0, 1), 0, 20.0, 1.0}},
             {{Vector3(0, 0.4, 0), Vector3::Zero()}, {Vector3(0, -0.4, 0), Vector3::Zero()}}),
        env({{"a", Vector2(0, 0.9), Vector2(0, 0.9), 0.5, 0.0, 1.2, false},
             {"b", Vector2(0, -0.9), Vector2(0, -0.9), 0.5, 0.0, 1.2, false},
             {"load", Vector2::Zero(), Vector2::Zero(), 0.6, -0.1, 0.1, true}}) {}
  using PersonsAt = std::function<std::vector<OperatorEstimate>(double)>;
  std::vector<Tick> Run(const PersonsAt& persons, double t_end, Sink* sink) {
    shield = std::make_unique<Shield>(path, params, env);
    std::vector<Tick> ticks;
    const double dt = 1e-3;
    for (long k = 0; k * dt <= t_end; ++k) {
      const double t = k * dt;
      shield->Step(t, persons(t), dt, sink);
      ticks.push_back({t, shield->status(), shield->stop().active});
    }
    return ticks;
  }
  // The plan distance from the envelope at s to the point p.
  double Distance(double s, const Vector2& p) const {
    std::vector<PlanCapsule> posed;
    env.Pose(shield->motion().PoseAt(s, Vector2::Zero()), &posed);
    double d = std::numeric_limits<double>::infinity();
    for (const auto& c : posed) d = std::min(d, CapsuleToDisc(c, p, 0.0).distance);
    return d;
  }
  TaskFunction task;
  LoadTransportPath path;
  FormationEnvelope env;
  SafetyLayerParams params;
  std::unique_ptr<Shield> shield;
};

OperatorEstimate Person(double t, const Vector2& p, const Vector2& v = Vector2::Zero()) {
  OperatorEstimate e;
  e.t_capture = t;
  e.p_WO = Vector3(p.x(), p.y(), 1.3);
  e.v_WO = Vector3(v.x(), v.y(), 0.0);
  return e;
}

// Every tick that moved on the path took a verified step (or executed the
// committed failsafe).
void ExpectEveryStepVerified(const std::vector<Tick>& ticks) {
  for (const Tick& k : ticks) {
    if (k.st.mode != SafetyMode::kNominal && k.st.mode != SafetyMode::kScaling) continue;
    if (std::isnan(k.st.sep_margin)) continue;  // nobody known
    ASSERT_GE(k.st.sep_margin, 0.0) << "t = " << k.t;
  }
}

TEST(Shield, WithNobodyThePathRunsNominal) {
  LineCell cell;
  Sink sink;
  const auto ticks = cell.Run([](double) { return std::vector<OperatorEstimate>{}; }, 25.0, &sink);
  for (const Tick& k : ticks) {
    ASSERT_EQ(k.st.mode, SafetyMode::kNominal) << k.t;
    ASSERT_FALSE(k.stop);
    ASSERT_NEAR(k.st.s_r, std::min(k.t, cell.path.final_s()), 1e-12);
  }
}

// She walks at the formation head-on at 1.6 m/s and on through it: while
// the formation moves, her reachable set (reach radius, Z_d and C, grown at
// ISO 13855's speeds over the failsafe's own horizon) never touches its
// envelope, so the formation is at a standstill by the time she is within
// reach; it resumes once she is behind it and far enough.
TEST(Shield, APersonWalkingAtTheFormationFindsItStoppedWhereverSheCanReachIt) {
  for (const double speed : {1.2, 1.6, 2.0}) {
    for (const double y0 : {0.0, 0.8}) {
      LineCell cell;
      Sink sink;
      auto where = [&](double t) { return Vector2(6.0 - speed * std::max(0.0, t - 3.0), y0); };
      auto persons = [&](double t) {
        const Vector2 v = t > 3.0 ? Vector2(-speed, 0.0) : Vector2::Zero();
        return std::vector<OperatorEstimate>{Person(t, where(t), v)};
      };
      const auto ticks = cell.Run(persons, 40.0, &sink);
      SCOPED_TRACE("speed " + std::to_string(speed) + " y0 " + std::to_string(y0));
      ExpectEveryStepVerified(ticks);
      const ShieldParams& sp = cell.params.shield;
      const double reach = sp.reach_radius + sp.z_d_min + sp.intrusion;
      int held_close = 0;
      for (const Tick& k : ticks) {
        const double d = cell.Distance(k.st.s_r, where(k.t));
        if (d < reach) {
          // Within her reach: the reference and every robot at rest.
          ASSERT_EQ(k.st.mode, SafetyMode::kStandstill) << "t = " << k.t << ", d = " << d;
          ASSERT_TRUE(k.stop);
          ++held_close;
        }
      }
      EXPECT_GT(held_close, 100) << "she did walk within reach";
      EXPECT_EQ(sink.Count("->failsafe"), 1);
      EXPECT_NEAR(ticks.back().st.s_r, cell.path.final_s(), 1e-9) << "the task finished after she passed";
    }
  }
}

TEST(Shield, TheFailsafeEndsWhereTheVerificationSaidAtTheRateItSaid) {
  LineCell cell;
  Sink sink;
  // She stands on the path at x = 1.5 (the load arrives there at about 14 s).
  const auto ticks = cell.Run([](double t) { return std::vector<OperatorEstimate>{Person(t, Vector2(1.5, 0.0))}; },
                              25.0, &sink);
  ExpectEveryStepVerified(ticks);
  size_t commit = 0;
  for (size_t k = 1; k < ticks.size(); ++k) {
    if (ticks[k].st.mode == SafetyMode::kFailsafe && ticks[k - 1].st.mode != SafetyMode::kFailsafe) commit = k;
  }
  ASSERT_GT(commit, 0u);
  const double v0 = ticks[commit].st.s_r_dot, s0 = ticks[commit].st.s_r;
  const double T = cell.shield->StopTime(v0);
  // The rate ramps linearly to zero over T, every tick of the ramp.
  size_t k = commit;
  for (; ticks[k].st.mode == SafetyMode::kFailsafe; ++k) {
    const double tau = ticks[k].t - ticks[commit].t;
    ASSERT_NEAR(ticks[k].st.s_r_dot, std::max(0.0, v0 * (1.0 - tau / T)), 2e-3 * v0 + 1e-12) << tau;
  }
  EXPECT_NEAR(ticks[k].t - ticks[commit].t, T, 1.5e-3);
  // ... to the standstill the verification assumed: s0 + v0 T / 2.
  EXPECT_NEAR(ticks[k].st.s_r, s0 + 0.5 * v0 * T, 2e-3);
  for (; k < ticks.size(); ++k) {
    ASSERT_EQ(ticks[k].st.mode, SafetyMode::kStandstill);  // she never leaves
    ASSERT_EQ(ticks[k].st.s_r_dot, 0.0);
  }
}

TEST(Shield, NoisyEstimatesOfAPersonNearTheResumeThresholdDoNotMakeItStopAndGo) {
  // She stands beside the path; noisy estimates (2 cm std, a new one every
  // 33 ms) wander about the distance at which the shield stops.
  int worst = 0;
  for (const double y : {1.9, 2.0, 2.1, 2.2}) {
    LineCell cell;
    Sink sink;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> n(0.0, 0.02);
    OperatorEstimate e;
    auto persons = [&](double t) {
      if (std::fmod(t, 0.033) < 1e-3 || t == 0.0) {
        e = Person(t, Vector2(0.0 + n(rng), y + n(rng)));
        e.position_cov = Eigen::Matrix3d::Identity() * 4e-4;
      }
      return std::vector<OperatorEstimate>{e};
    };
    const auto ticks = cell.Run(persons, 40.0, &sink);
    ExpectEveryStepVerified(ticks);
    worst = std::max(worst, sink.Count("->failsafe"));
    EXPECT_LE(sink.Count("->failsafe"), 1) << "y = " << y;
  }
  std::printf("  most failsafes in one pass beside the path: %d\n", worst);
}

TEST(Shield, ALostPersonStopsTheFormationBeforeHerLastEstimateCouldReachIt) {
  LineCell cell;
  Sink sink;
  // Seen at (4, 3) until 5 s, then lost for good.
  auto persons = [](double t) {
    OperatorEstimate e = Person(std::min(t, 5.0), Vector2(4.0, 3.0));
    e.valid = t < 5.0;
    return std::vector<OperatorEstimate>{e};
  };
  const auto ticks = cell.Run(persons, 30.0, &sink);
  const ShieldParams& sp = cell.params.shield;
  for (const Tick& k : ticks) {
    if (k.t < 5.0) continue;
    // Where she could be: ISO 13855 from her last estimate.
    const double r = sp.reach_radius + sp.z_d_min + sp.intrusion + ApproachDistance(sp.reach, k.t - 5.0, 0.0);
    if (cell.Distance(k.st.s_r, Vector2(4.0, 3.0)) < r) {
      ASSERT_EQ(k.st.mode, SafetyMode::kStandstill) << k.t;
    }
  }
  EXPECT_EQ(ticks.back().st.mode, SafetyMode::kStandstill);
}

// A person beside the formation while it rests at its first waypoint (the
// path's first second is a dwell): the shield stops, and while it stands the
// path's timing runs on to the dwell's end, never beyond, with the reference
// unmoved on every tick; when she has gone it resumes from there and
// finishes.
TEST(Shield, HeldInADwellThePathTimingRunsToTheDwellsEndAndNoFurther) {
  LineCell cell;
  Sink sink;
  const auto ticks = cell.Run(
      [](double t) {
        return std::vector<OperatorEstimate>{Person(t, t < 4.0 ? Vector2(-5.0, 1.6) : Vector2(20.0, 20.0))};
      },
      30.0, &sink);
  const Vector3 p_start = ticks.front().st.p_r;
  double s_held_max = 0.0;
  int standstill_ticks = 0;
  for (const Tick& k : ticks) {
    if (k.t >= 4.0) break;
    ASSERT_NE(k.st.mode, SafetyMode::kNominal) << "t = " << k.t;
    ASSERT_LE(k.st.s_r, 1.0 + 1e-12) << "t = " << k.t;
    ASSERT_EQ((k.st.p_r - p_start).norm(), 0.0) << "t = " << k.t;
    if (k.st.mode == SafetyMode::kStandstill) {
      ++standstill_ticks;
      s_held_max = std::max(s_held_max, k.st.s_r);
    }
  }
  EXPECT_GT(standstill_ticks, 2000);
  EXPECT_DOUBLE_EQ(s_held_max, 1.0);
  EXPECT_DOUBLE_EQ(ticks.back().st.s_r, cell.path.final_s());
  ExpectEveryStepVerified(ticks);
}

TEST(Shield, TwoPersonsAreEachHerOwn) {
  LineCell cell;
  Sink sink;
  // Person 1 far away at all times; person 2 stands on the path until 20 s.
  auto persons = [](double t) {
    return std::vector<OperatorEstimate>{Person(t, Vector2(-4.0, 5.0)),
                                         Person(t, t < 20.0 ? Vector2(0.5, 0.0) : Vector2(0.5, 8.0))};
  };
  const auto ticks = cell.Run(persons, 45.0, &sink);
  ExpectEveryStepVerified(ticks);
  bool held = false;
  for (const Tick& k : ticks) {
    if (k.st.mode == SafetyMode::kStandstill && k.t < 20.0) {
      held = true;
      EXPECT_EQ(k.st.binding_person, 1) << k.t;
    }
  }
  EXPECT_TRUE(held);
  EXPECT_NEAR(ticks.back().st.s_r, cell.path.final_s(), 1e-9);
}

}  // namespace
}  // namespace safecell::control
