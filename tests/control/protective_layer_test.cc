// The protective layer on a straight carry: the rule holds on every moving
// tick, the switch to avoidance comes while the path still brakes, the
// release lets the task finish, noisy estimates do not make it toggle, the
// evasion keeps its clearance from a station, and two persons are each kept
// by the rule. Its ingredients have their own tests (plan_geometry_test,
// formation_envelope_test, separation_rule_test).
#include "control/protective_layer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "control/load_transport_path.h"
#include "control/plan_geometry.h"
#include "control/separation_rule.h"

namespace safecell::control {
namespace {

// ---- plan geometry --------------------------------------------------------

// ---- the layer on a straight carry -----------------------------------------

struct Tick {
  double t;
  SafetyStatus st;
  Vector2 offset;
};

class Sink : public EventSink {
 public:
  void Emit(double t, EventKind kind, const std::string& detail) override {
    if (kind == EventKind::kTransition) transitions.push_back({t, detail});
    if (kind == EventKind::kPathRelease) releases.push_back(t);
  }
  std::vector<std::pair<double, std::string>> transitions;
  std::vector<double> releases;
};

// Two workers carry a load 10 m along +x in 20 s (at rest 1 s before and after).
struct LineCell {
  LineCell()
      : task(2),
        path(task, {{Vector3(-5, 0, 1), 0, 0, 1.0}, {Vector3(5, 0, 1), 0, 20.0, 1.0}},
             {{Vector3(0, 0.4, 0), Vector3::Zero()}, {Vector3(0, -0.4, 0), Vector3::Zero()}}) {}
  using PersonsAt = std::function<std::vector<OperatorEstimate>(double)>;
  std::vector<Tick> Run(const PersonsAt& persons, double t_end, Sink* sink, CellObstacles obstacles = {}) {
    FormationEnvelope env({{"a", Vector2(0, 0.9), Vector2(0, 0.9), 0.5, 0.0, 1.2, false},
                           {"b", Vector2(0, -0.9), Vector2(0, -0.9), 0.5, 0.0, 1.2, false},
                           {"load", Vector2::Zero(), Vector2::Zero(), 0.6, -0.1, 0.1, true}});
    layer = std::make_unique<ProtectiveLayer>(path, params, env, std::move(obstacles));
    std::vector<Tick> ticks;
    const double dt = 1e-3;
    for (long k = 0; k * dt <= t_end; ++k) {
      const double t = k * dt;
      layer->Step(t, persons(t), dt, sink);
      ticks.push_back({t, layer->status(), layer->offset()});
    }
    return ticks;
  }
  TaskFunction task;
  LoadTransportPath path;
  SafetyLayerParams params;
  std::unique_ptr<ProtectiveLayer> layer;
};

OperatorEstimate Person(double t, const Vector2& p, const Vector2& v = Vector2::Zero()) {
  OperatorEstimate e;
  e.t_capture = t;
  e.p_WO = Vector3(p.x(), p.y(), 1.3);
  e.v_WO = Vector3(v.x(), v.y(), 0.0);
  return e;
}

// On every tick the formation moves along its path, the rule holds for
// everyone (within the 1 mm of its one-tick-ahead cap).
void ExpectRuleOnEveryMovingTick(const std::vector<Tick>& ticks, double tol = 1e-3) {
  int moving = 0;
  for (const Tick& k : ticks) {
    if (IsOffPath(k.st.mode) || k.st.s_r_dot <= 1e-9 || std::isnan(k.st.sep_margin)) continue;
    ++moving;
    ASSERT_GE(k.st.sep_margin, -tol) << "t = " << k.t << " s_r_dot = " << k.st.s_r_dot;
  }
  EXPECT_GT(moving, 1000);
}

TEST(ProtectiveLayer, APersonStandingOnThePathStopsTheFormationInTimeAndTheTaskFinishesWhenSheLeaves) {
  LineCell cell;
  Sink sink;
  // She stands on the path at x = 1.5 until 14 s, then walks off to y = 6.
  auto persons = [](double t) {
    const Vector2 p = t < 14.0 ? Vector2(1.5, 0.0) : Vector2(1.5, std::min(6.0, 1.2 * (t - 14.0)));
    const Vector2 v = t < 14.0 || t > 19.0 ? Vector2(0, 0) : Vector2(0, 1.2);
    return std::vector<OperatorEstimate>{Person(t, p, v)};
  };
  const auto ticks = cell.Run(persons, 60.0, &sink);
  ExpectRuleOnEveryMovingTick(ticks);
  // Timely switch: avoidance begins while the path still moves.
  ASSERT_FALSE(sink.transitions.empty());
  double t_avoid = -1.0;
  for (const auto& [t, d] : sink.transitions) {
    if (t_avoid < 0 && d.find("->avoidance") != std::string::npos) t_avoid = t;
  }
  ASSERT_GT(t_avoid, 0.0);
  const Tick& at_switch = ticks[static_cast<size_t>(std::lround(t_avoid / 1e-3))];
  EXPECT_GT(at_switch.st.s_r_dot, 0.05) << "the switch came only once the path had stopped";
  // While she stands there, nothing of the formation gets within S_p(0) of
  // her disc: D >= v_h T_r + C - 1 mm on every tick (the envelope never
  // drives towards her; it evades).
  for (const Tick& k : ticks) {
    if (k.t < 14.0) {
      ASSERT_GE(k.st.sep_distance, 1.6 * 0.25 + 0.1 - 1e-3) << k.t;
    }
  }
  // Released after she left, back on the path, task finished.
  ASSERT_FALSE(sink.releases.empty());
  EXPECT_GT(sink.releases.front(), 14.0);
  EXPECT_LT(sink.releases.front(), 22.0);
  EXPECT_NEAR(ticks.back().st.s_r, cell.path.final_s(), 1e-9);
  EXPECT_EQ(ticks.back().st.mode, SafetyMode::kNominal);
}

TEST(ProtectiveLayer, APersonApproachingHeadOnIsAvoidedWhileThePathStillBrakes) {
  LineCell cell;
  Sink sink;
  // She walks at 1.6 m/s along the path towards the formation from x = 6,
  // stops at x = 0.5 and leaves after 5 s.
  auto persons = [](double t) {
    const double t0 = 3.0, t_stop = t0 + 5.5 / 1.6;
    if (t < t0) return std::vector<OperatorEstimate>{Person(t, Vector2(6.0, 0.0))};
    if (t < t_stop) return std::vector<OperatorEstimate>{Person(t, Vector2(6.0 - 1.6 * (t - t0), 0.0), Vector2(-1.6, 0))};
    if (t < t_stop + 5.0) return std::vector<OperatorEstimate>{Person(t, Vector2(0.5, 0.0))};
    const double y = std::min(7.0, 1.5 * (t - t_stop - 5.0));
    return std::vector<OperatorEstimate>{Person(t, Vector2(0.5, -y), Vector2(0, y < 7.0 ? -1.5 : 0.0))};
  };
  const auto ticks = cell.Run(persons, 70.0, &sink);
  ExpectRuleOnEveryMovingTick(ticks);
  double t_avoid = -1.0;
  for (const auto& [t, d] : sink.transitions) {
    if (t_avoid < 0 && d.find("->avoidance") != std::string::npos) t_avoid = t;
  }
  ASSERT_GT(t_avoid, 0.0);
  EXPECT_GT(ticks[static_cast<size_t>(std::lround(t_avoid / 1e-3))].st.s_r_dot, 0.05);
  EXPECT_NEAR(ticks.back().st.s_r, cell.path.final_s(), 1e-9);
}

// A noisy estimate (2 cm and 0.3 m/s of seeded white noise, at 1 kHz) of a
// person standing 1.2 m beside the path: no toggling between modes, and the
// offset's acceleration never exceeds evade_accel (no spikes from a gain
// switching between 0 and 1).
TEST(ProtectiveLayer, NoisyEstimatesDoNotMakeItToggle) {
  LineCell cell;
  Sink sink;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  auto persons = [&](double t) {
    OperatorEstimate e = Person(t, Vector2(0.0 + 0.02 * n(rng), 2.1 + 0.02 * n(rng)), Vector2(0.3 * n(rng), 0.3 * n(rng)));
    e.position_cov = 0.02 * 0.02 * Eigen::Matrix3d::Identity();
    return std::vector<OperatorEstimate>{e};
  };
  const auto ticks = cell.Run(persons, 30.0, &sink);
  EXPECT_LE(sink.transitions.size(), 6u);
  for (size_t k = 1; k < ticks.size(); ++k) {
    const double a = ticks[k].st.f_r.head<2>().norm();  // the offset's acceleration
    ASSERT_LE(a, cell.params.protective.evade_accel + 1e-9) << ticks[k].t;
  }
  // The cap looks one tick ahead on a D that moves at most (v_h + lambda
  // s_dot) dt; white noise moves it by up to a few sigma per tick: the rule
  // holds on the estimate within 3 sigma, the amount the disc is inflated by.
  ExpectRuleOnEveryMovingTick(ticks, 3 * 0.02);
}

// The evasion from a person who walks up to the formation's side keeps the
// formation clear of a station on its other side: every part's plan
// distance to the station stays >= obstacle_clearance (it started beyond).
TEST(ProtectiveLayer, EvasionKeepsItsClearanceFromAStation) {
  LineCell cell;
  Sink sink;
  CellObstacles obstacles;
  // A station 2.3 m south of the path at x = -1.
  obstacles.boxes.push_back({Vector2(-1.0, -2.3), Vector2(0.35, 0.35), 0.0, 0.8});
  obstacles.names.push_back("st");
  auto persons = [](double t) {
    // From the north at 1.2 m/s, stopping 1.6 m from the path, at 5 s.
    const double y = std::max(1.6, 6.0 - 1.2 * std::max(0.0, t - 1.0));
    return std::vector<OperatorEstimate>{Person(t, Vector2(-0.5, y), Vector2(0, y > 1.6 ? -1.2 : 0.0))};
  };
  const auto ticks = cell.Run(persons, 25.0, &sink, obstacles);
  bool avoided = false;
  std::vector<PlanCapsule> posed;
  for (const Tick& k : ticks) {
    if (k.st.mode != SafetyMode::kAvoidance) continue;
    avoided = true;
    cell.layer->envelope().Pose(cell.layer->PoseAt(k.st.s_r, k.offset), &posed);
    for (const auto& part : posed) {
      if (!HeightsOverlap(part.z_lo, part.z_hi, 0.0, 0.8)) continue;
      ASSERT_GE(CapsuleToBox(part, obstacles.boxes[0]).distance, cell.params.protective.obstacle_clearance - 1e-3)
          << k.t;
    }
  }
  EXPECT_TRUE(avoided);
}

// Two persons, one on each side of the path: the rule keeps both.
TEST(ProtectiveLayer, TwoPersonsAreEachKeptByTheRule) {
  LineCell cell;
  Sink sink;
  auto persons = [](double t) {
    // 0.8 m and 0.9 m of plan distance from the passing envelope: it may pass, slowly.
    return std::vector<OperatorEstimate>{Person(t, Vector2(0.0, 2.6)), Person(t, Vector2(2.0, -2.7))};
  };
  const auto ticks = cell.Run(persons, 40.0, &sink);
  ExpectRuleOnEveryMovingTick(ticks);  // the binding one is the least margin of the two
  // Each person's own margin on every moving tick, from the layer's model.
  for (size_t k = 0; k < ticks.size(); k += 50) {
    const Tick& tk = ticks[k];
    if (IsOffPath(tk.st.mode) || tk.st.s_r_dot <= 1e-9) continue;
    for (const auto& p : persons(tk.t)) {
      const auto r = cell.layer->RuleFor(p, tk.t, tk.st.s_r, tk.offset, tk.st.s_r_dot);
      ASSERT_GE(r.margin, tk.st.sep_margin - 1e-9);
    }
  }
  EXPECT_NEAR(ticks.back().st.s_r, cell.path.final_s(), 1e-9);
}

}  // namespace
}  // namespace safecell::control
