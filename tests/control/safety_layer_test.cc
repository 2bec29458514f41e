#include "control/safety_layer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "control/load_transport_path.h"

namespace safecell::control {
namespace {

struct Recorded {
  double t;
  std::string kind, detail;
};
class RecordingSink : public EventSink {
 public:
  void Emit(double t, EventKind kind, const std::string& detail) override {
    events.push_back({t, ToString(kind), detail});
  }
  std::vector<std::string> Transitions() const {
    std::vector<std::string> out;
    for (const auto& e : events)
      if (e.kind == "transition") out.push_back(e.detail.substr(0, e.detail.find(':')));
    return out;
  }
  std::vector<Recorded> events;
};

struct Tick {
  double t;
  SafetyStatus st;
};

// Two workers carry a load 10 m along x in 20 s (at rest 1 s before and after).
struct LineCell {
  LineCell()
      : task(2),
        path(task, {{Vector3(-5, 0, 1), 0, 0, 1.0}, {Vector3(5, 0, 1), 0, 20.0, 1.0}},
             {{Vector3(0, 0.4, 0), Vector3::Zero()}, {Vector3(0, -0.4, 0), Vector3::Zero()}}) {}

  std::vector<Tick> Run(const std::function<OperatorEstimate(double)>& op, double t_end, RecordingSink* sink) {
    SafetyLayer layer(path, SafetyLayerParams{});
    std::vector<Tick> ticks;
    const double dt = 1e-3;
    for (long k = 0; k * dt <= t_end; ++k) {
      const double t = k * dt;
      layer.Step(t, op(t), dt, sink);
      ticks.push_back({t, layer.status()});
    }
    return ticks;
  }
  TaskFunction task;
  LoadTransportPath path;
};

OperatorEstimate At(const Vector3& p, const Vector3& v = Vector3::Zero()) {
  OperatorEstimate e;
  e.p_WO = p;
  e.v_WO = v;
  return e;
}

TEST(SafetyLayer, StaysNominalWhenTheOperatorIsFar) {
  LineCell cell;
  RecordingSink sink;
  const auto ticks = cell.Run([](double) { return At(Vector3(0, 40, 1.3)); }, 25.0, &sink);
  EXPECT_TRUE(sink.Transitions().empty());
  for (const auto& k : ticks) {
    ASSERT_EQ(k.st.mode, SafetyMode::kNominal);
    ASSERT_EQ(k.st.s_r, k.st.s_n);
  }
  EXPECT_NEAR(ticks.back().st.p_r.x(), 5.0, 1e-12);
}

// A person 4.8 m beside the path steps 1.5 m towards the oncoming load and
// back (quintic out and back over 4 s, from t = 8 s): her approach drives f
// down, the leader slows the task along the path holding f at f_min, then
// catches up once she is back.
OperatorEstimate StepTowardsThePath(double t) {
  const double t0 = 8.0, T = 4.0, amp = 1.5, tau = (t - t0) / T;
  double b = 0.0, db = 0.0, ddb = 0.0;
  if (tau > 0.0 && tau < 1.0) {
    const double x = tau < 0.5 ? 2.0 * tau : 2.0 - 2.0 * tau, dx = tau < 0.5 ? 2.0 / T : -2.0 / T;
    b = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
    db = 30.0 * x * x * (1.0 - 2.0 * x + x * x) * dx;
    ddb = 60.0 * x * (1.0 - 3.0 * x + 2.0 * x * x) * dx * dx;
  }
  OperatorEstimate e;
  e.p_WO = Vector3(0.0, 4.8 - amp * b, 1.3);
  e.v_WO = Vector3(0.0, -amp * db, 0.0);
  e.a_WO = Vector3(0.0, -amp * ddb, 0.0);
  return e;
}

TEST(SafetyLayer, ScalesWhileTheOperatorStepsCloseThenReturnsToNominal) {
  LineCell cell;
  RecordingSink sink;
  const auto ticks = cell.Run(StepTowardsThePath, 30.0, &sink);
  EXPECT_EQ(sink.Transitions(), (std::vector<std::string>{"nominal->scaling", "scaling->nominal"}));
  double worst = 0.0, min_ds = 0.0;
  for (const auto& k : ticks) {
    if (k.st.mode == SafetyMode::kScaling) worst = std::max(worst, 3.5 - k.st.f);
    min_ds = std::min(min_ds, k.st.ds);
    ASSERT_GE(k.st.s_r_dot, 0.0);  // (20): never backwards
    ASSERT_LE(k.st.s_r, cell.path.final_s() + 1e-12);
  }
  EXPECT_LT(worst, 1e-6);    // f >= f_min during scaling (f_tol = 1e-6)
  EXPECT_LT(min_ds, -0.1);   // it really slowed down
  EXPECT_EQ(ticks.back().st.mode, SafetyMode::kNominal);
  EXPECT_NEAR(ticks.back().st.p_r.x(), 5.0, 1e-9);
}

// The person stands ahead on the path: scaling stops the load, the stop
// cannot keep f >= f_min (Remark 1), the reference leaves the path; when
// she walks away it comes back to p_r(t_s) and resumes where it stopped.
TEST(SafetyLayer, LeavesThePathWhenScalingIsInfeasibleAndComesBack) {
  LineCell cell;
  RecordingSink sink;
  auto op = [](double t) {
    if (t < 12.0) return At(Vector3(2.0, 0.0, 1.3));
    return At(Vector3(2.0, 1.5 * (t - 12.0), 1.3), Vector3(0, 1.5, 0));  // walks off at 1.5 m/s
  };
  const auto ticks = cell.Run(op, 40.0, &sink);
  EXPECT_EQ(sink.Transitions(), (std::vector<std::string>{"nominal->scaling", "scaling->impedance",
                                                          "impedance->scaling", "scaling->nominal"}));
  // Find t_s and the return tick.
  size_t ts = 0, tr = 0;
  for (size_t k = 1; k < ticks.size(); ++k) {
    if (ticks[k].st.mode == SafetyMode::kImpedance && ticks[k - 1].st.mode != SafetyMode::kImpedance) ts = k;
    if (ticks[k].st.mode != SafetyMode::kImpedance && ticks[k - 1].st.mode == SafetyMode::kImpedance) tr = k;
  }
  ASSERT_GT(ts, 0u);
  ASSERT_GT(tr, ts);
  // Dp(t_s) = 0: p_r continues from where the path left it (one tick of motion).
  const Vector3 p_rs = ticks[ts].st.p_rs;
  EXPECT_EQ(ticks[ts].st.p_r, p_rs);
  EXPECT_LE((p_rs - ticks[ts - 1].st.p_r).norm(), 1.01 * (ticks[ts - 1].st.p_r - ticks[ts - 2].st.p_r).norm() + 1e-12);
  // f rises: the reference is pushed away while she is close.
  double f_max = 0.0;
  for (size_t k = ts; k < ts + 1000; ++k) f_max = std::max(f_max, ticks[k].st.f);
  EXPECT_GT(f_max, ticks[ts - 1].st.f + 1.0);
  EXPECT_GT(f_max, 3.5);
  // Back on the path at p_r(t_s), within the return tolerance (1 mm), with
  // s_r where it stopped, then tracking resumes.
  EXPECT_LT((ticks[tr].st.p_r - p_rs).norm(), 1e-3 + 1e-9);
  EXPECT_NEAR(ticks[tr].st.s_r, ticks[ts].st.s_r, 1e-12);
  EXPECT_GT(ticks[tr + 2000].st.s_r, ticks[tr].st.s_r + 0.1);
  EXPECT_EQ(ticks.back().st.mode, SafetyMode::kNominal);
  EXPECT_NEAR(ticks.back().st.p_r.x(), 5.0, 1e-9);
  // Every transition carries its time and a cause.
  for (const auto& e : sink.events) {
    EXPECT_GT(e.t, 0.0);
    EXPECT_GT(e.detail.size(), 20u) << e.detail;
  }
}

// The operator is lost for 3 s mid-carry: the leader brakes to a stop on
// the path (as hard as the constraints allow), holds, and resumes (catching
// up) once she is seen again; the transitions and the loss are logged.
TEST(SafetyLayer, ALostOperatorStopsTheTaskUntilSeenAgain) {
  LineCell cell;
  RecordingSink sink;
  auto op = [](double t) {
    OperatorEstimate e = At(Vector3(0, 40, 1.3));
    e.valid = !(t >= 8.0 && t < 11.0);
    return e;
  };
  const auto ticks = cell.Run(op, 40.0, &sink);
  double stopped_at = -1.0;
  for (const auto& k : ticks) {
    if (k.t >= 8.0 && k.t < 11.0) {
      ASSERT_EQ(k.st.mode, SafetyMode::kScaling) << k.t;
      if (k.st.s_r_dot == 0.0 && stopped_at < 0.0) stopped_at = k.t;
    }
    if (k.t > 9.0 && k.t < 11.0) {
      ASSERT_EQ(k.st.s_r_dot, 0.0) << k.t;  // holds
    }
  }
  EXPECT_GT(stopped_at, 8.0);
  EXPECT_LT(stopped_at, 8.5);  // from ~0.9 1/s at max_path_accel 4: ~0.25 s
  bool lost = false, found = false;
  for (const auto& e : sink.events) {
    lost |= e.kind == "operator_lost" && std::abs(e.t - 8.0) < 2e-3;
    found |= e.kind == "operator_found" && std::abs(e.t - 11.0) < 2e-3;
  }
  EXPECT_TRUE(lost);
  EXPECT_TRUE(found);
  EXPECT_EQ(ticks.back().st.mode, SafetyMode::kNominal);  // caught up
  EXPECT_NEAR(ticks.back().st.p_r.x(), 5.0, 1e-9);
}

}  // namespace
}  // namespace safecell::control

namespace safecell::control {
namespace {

// No estimate has arrived yet (the watchers' first frames): the paper's law
// has nothing to compute f from. It brakes on the path at once and holds;
// f, d and the bounds are unknown (NaN) on every such tick, not the values
// of some stand-in position; it believes nobody safe. When she appears far
// away, it resumes.
TEST(SafetyLayer, NeverSeenBrakesWithEverythingAboutHerUnknown) {
  LineCell cell;
  RecordingSink sink;
  const auto ticks = cell.Run(
      [](double t) {
        OperatorEstimate e = At(Vector3(0, 30, 1.3));
        e.valid = t >= 3.0;
        return e;
      },
      12.0, &sink);
  double max_rate_late = 0.0;
  for (const Tick& k : ticks) {
    if (k.t < 3.0) {
      ASSERT_TRUE(std::isnan(k.st.f) && std::isnan(k.st.d) && std::isnan(k.st.A2) && std::isnan(k.st.bound_lo))
          << "t = " << k.t;
      ASSERT_FALSE(k.st.believes_safe) << "t = " << k.t;
      ASSERT_NE(k.st.mode, SafetyMode::kNominal) << "t = " << k.t;
      ASSERT_LE(k.st.s_r_dot, 1.0 + 1e-12);
      if (k.t > 1.0) {
        ASSERT_EQ(k.st.s_r_dot, 0.0) << "stopped within 1 s (max_path_accel 4 /s^2), t = " << k.t;
      }
    } else {
      ASSERT_TRUE(std::isfinite(k.st.f)) << "t = " << k.t;
      if (k.t > 10.0) max_rate_late = std::max(max_rate_late, k.st.s_r_dot);
    }
  }
  EXPECT_GT(max_rate_late, 0.99) << "resumed once she was seen far away";
  ASSERT_FALSE(sink.events.empty());
  EXPECT_EQ(sink.events.front().kind, "operator_lost");
}

}  // namespace
}  // namespace safecell::control
