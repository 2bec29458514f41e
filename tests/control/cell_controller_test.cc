// control/cell_controller.h on a three-worker cell whose robots are their
// own tools (6 joints each, x_i = q_i: J = I), carrying a load 2 m and
// 0.5 rad in 4 s: the controller builds the leader's governor the method
// names, only the leader reads the reference and it reaches the others one
// bus hop per (delay + 1) ticks, the bus carries the state each agent used
// in its tick, the leader's zeta_d is sigma_r's, the start gate holds every
// robot until the agents agree, a damped inverse is reported at its onset
// and end, and the nominal carry (nobody near) keeps the task error within
// the lag of one-tick-old messages, which halves with the step.
#include "control/cell_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "tests/recording_sink.h"

namespace safecell::control {
namespace {

// The paper cell's grasps: 0.45 m from the load centre at 90, 210 and 330 degrees.
std::vector<GraspFrame> Grasps() {
  return {{Vector3(0.0, 0.45, 0.0), Vector3::Zero()},
          {Vector3(-0.3897, -0.225, 0.0), Vector3::Zero()},
          {Vector3(0.3897, -0.225, 0.0), Vector3::Zero()}};
}

struct ToolCell {
  explicit ToolCell(const std::vector<std::pair<int, int>>& edges = {{0, 1}, {1, 2}, {2, 0}})
      : task(3),
        graph(3, edges),
        path(task, {{Vector3(0, 0, 1), 0.0, 0.0, 1.0}, {Vector3(2, 0, 1), 0.5, 4.0, 1.0}}, Grasps()) {
    Vector dx, ddx;
    path.PosesAt(0.0, &x, &dx, &ddx);
    x_dot = Vector::Zero(task.dim());
    config.safety.f_min = 3.5;
  }
  // Every agent's prior: the truth x plus `error` (seeded), z = k_sigma J xh0, w = 0.
  std::vector<AgentMessage> Priors(double error, std::uint64_t seed = 3) const {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> nd(0.0, 1.0);
    std::vector<AgentMessage> m;
    for (int i = 0; i < 3; ++i) {
      const Vector xh0 = x + Vector::NullaryExpr(x.size(), [&] { return error * nd(rng); });
      m.push_back(MakeInitialAgentState(task, xh0, config.gains.observer.k_sigma));
    }
    return m;
  }
  std::unique_ptr<CellController> Make(const std::vector<AgentMessage>& initial) const {
    const std::vector<Vector> posture(3, Vector::Zero(6)), weight(3, Vector::Zero(6));
    return std::make_unique<CellController>(task, graph, path, config, initial, posture, weight);
  }
  std::vector<AgentSensors> Sensors() const {
    std::vector<AgentSensors> s(3);
    for (int i = 0; i < 3; ++i) {
      s[i].x = x.segment<6>(6 * i);
      s[i].J = Matrix6X::Identity(6, 6);
      s[i].Jdot_qdot.setZero();
      s[i].q = x.segment<6>(6 * i);
      s[i].q_dot = x_dot.segment<6>(6 * i);
    }
    return s;
  }
  // One tick of the cell: the controller, then the plant (semi-implicit Euler of q_ddot = y).
  void Tick(CellController* c, long k, EventSink* events) {
    const double t = k * dt;
    c->Step(k, t, dt, Sensors(), persons, &y, events);
    for (int i = 0; i < 3; ++i) {
      x_dot.segment<6>(6 * i) += dt * y[static_cast<size_t>(i)];
      x.segment<6>(6 * i) += dt * x_dot.segment<6>(6 * i);
    }
  }
  double TaskError(const CellController& c) const {
    Vector sigma;
    task.Apply(x, &sigma);
    return (c.safety().sigma_r() - sigma).norm();
  }

  TaskFunction task;
  CommGraph graph;
  LoadTransportPath path;
  CellControllerConfig config;
  Vector x, x_dot;
  std::vector<Vector> y;
  // One person, standing 50 m away: the paper's f stays far above f_min
  // (with nobody at all, its law stops on the path: the operator is unknown).
  std::vector<OperatorEstimate> persons = {[] {
    OperatorEstimate e;
    e.p_WO = Vector3(50.0, 50.0, 1.3);
    return e;
  }()};
  double dt = 1e-3;
};

TEST(CellController, MakeInitialAgentStateIsACellAtRestAtThePrior) {
  ToolCell c;
  const AgentMessage m = MakeInitialAgentState(c.task, c.x, 10.0);
  Vector sigma;
  c.task.Apply(c.x, &sigma);
  EXPECT_EQ(m.xh, c.x);
  EXPECT_LT((m.z - 10.0 * sigma).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(m.w, Vector::Zero(c.task.dim()));
}

TEST(CellController, RejectsMismatchedSizesALeaderOutOfRangeAndAPathOfAnotherDimension) {
  ToolCell c;
  const std::vector<AgentMessage> initial = c.Priors(0.0);
  const std::vector<Vector> three(3, Vector::Zero(6)), two(2, Vector::Zero(6));
  EXPECT_NO_THROW(CellController(c.task, c.graph, c.path, c.config, initial, three, three));
  EXPECT_THROW(CellController(c.task, c.graph, c.path, c.config, {initial[0], initial[1]}, three, three),
               std::invalid_argument);
  EXPECT_THROW(CellController(c.task, c.graph, c.path, c.config, initial, two, three), std::invalid_argument);
  EXPECT_THROW(CellController(c.task, c.graph, c.path, c.config, initial, three, two), std::invalid_argument);
  const CommGraph pair(2, {{0, 1}});
  EXPECT_THROW(CellController(c.task, pair, c.path, c.config, initial, three, three), std::invalid_argument);
  for (int leader : {-1, 3}) {
    CellControllerConfig bad = c.config;
    bad.leader = leader;
    EXPECT_THROW(CellController(c.task, c.graph, c.path, bad, initial, three, three), std::invalid_argument) << leader;
  }
  const TaskFunction task2(2);
  const LoadTransportPath path2(task2, {{Vector3(0, 0, 1), 0.0, 0.0, 1.0}, {Vector3(2, 0, 1), 0.0, 4.0, 1.0}},
                                {{Vector3(0, 0.4, 0), Vector3::Zero()}, {Vector3(0, -0.4, 0), Vector3::Zero()}});
  EXPECT_THROW(CellController(c.task, c.graph, path2, c.config, initial, three, three), std::invalid_argument);
}

TEST(CellController, TheLeadersGovernorIsTheOneItsMethodNamesAndThePapersWhenDisabled) {
  ToolCell c;
  c.config.envelope = FormationEnvelope({{"load", Vector2::Zero(), Vector2::Zero(), 0.6, -0.1, 0.1, true}});
  const std::vector<AgentMessage> initial = c.Priors(0.0);
  auto kind = [&](SafetyMethod method, bool enabled) {
    c.config.method = method;
    c.config.safety.enabled = enabled;
    const auto controller = c.Make(initial);
    const SafetyGovernor* g = &controller->safety();
    return dynamic_cast<const SafetyLayer*>(g) ? "paper"
           : dynamic_cast<const ProtectiveLayer*>(g) ? "protective"
           : dynamic_cast<const Shield*>(g)          ? "shield"
                                                     : "other";
  };
  EXPECT_STREQ(kind(SafetyMethod::kPaper, true), "paper");
  EXPECT_STREQ(kind(SafetyMethod::kProtective, true), "protective");
  EXPECT_STREQ(kind(SafetyMethod::kShield, true), "shield");
  // Disabled, every method is the paper's layer following the nominal path.
  for (SafetyMethod m : {SafetyMethod::kPaper, SafetyMethod::kProtective, SafetyMethod::kShield}) {
    EXPECT_STREQ(kind(m, false), "paper") << ToString(m);
  }
}

// Every agent starts with the same z, off zeta_d by 0.01: only the leader's
// alpha is non-zero, so only its w moves (sign(0) = 0 keeps the others' u
// at zero) until the leader's new state reaches them. A state changed in
// tick k is published in tick k + 1 and read d ticks later: worker k hops
// from the leader first moves its w in tick k (1 + d).
void ExpectTheReferenceSpreadsFromTheLeader(int leader, int delay) {
  ToolCell c({{0, 1}, {1, 2}});
  c.config.leader = leader;
  c.config.bus.delay_ticks = delay;
  c.config.start.enabled = false;
  std::vector<AgentMessage> initial = c.Priors(0.0);
  for (auto& m : initial) m.z.array() += 0.01;
  const auto controller = c.Make(initial);
  std::vector<long> first_moved(3, -1);
  for (long k = 0; k < 10 * (1 + delay); ++k) {
    c.Tick(controller.get(), k, nullptr);
    for (int i = 0; i < 3; ++i) {
      if (first_moved[i] < 0 && controller->agent(i).state().w.cwiseAbs().maxCoeff() > 0.0) first_moved[i] = k;
    }
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(first_moved[i], std::abs(i - leader) * (1 + delay)) << "worker " << i << ", leader " << leader << ", delay " << delay;
  }
}

TEST(CellController, OnlyTheLeaderReadsTheReferenceAndItSpreadsOneHopPerDelayPlusOneTicks) {
  ExpectTheReferenceSpreadsFromTheLeader(0, 1);
  ExpectTheReferenceSpreadsFromTheLeader(0, 3);
  ExpectTheReferenceSpreadsFromTheLeader(2, 1);
}

// Delay 1: after tick k every inbox holds the neighbour's state as it
// entered tick k (what it used), not the state it advanced to; one message
// per directed link per tick.
TEST(CellController, TheBusCarriesTheStateEachAgentUsedInItsTick) {
  ToolCell c;
  const auto controller = c.Make(c.Priors(0.05));
  for (long k = 0; k < 20; ++k) {
    std::vector<AgentMessage> used;
    for (int i = 0; i < 3; ++i) used.push_back(controller->agent(i).state());
    c.Tick(controller.get(), k, nullptr);
    for (int i = 0; i < 3; ++i) {
      const auto& nb = c.graph.neighbours(i);
      for (size_t s = 0; s < nb.size(); ++s) {
        const AgentMessage& got = controller->bus().Inbox(i, static_cast<int>(s));
        const AgentMessage& sent = used[static_cast<size_t>(nb[s])];
        ASSERT_EQ(got.z, sent.z) << "tick " << k;
        ASSERT_EQ(got.w, sent.w) << "tick " << k;
        ASSERT_EQ(got.xh, sent.xh) << "tick " << k;
        ASSERT_NE(got.xh, controller->agent(nb[s]).state().xh) << "tick " << k;  // the agent moved on
      }
    }
    EXPECT_EQ(controller->bus().delivered(), 6 * (k + 1));
  }
  EXPECT_EQ(controller->bus().dropped(), 0);
}

TEST(CellController, TheLeadersReferenceIsZetaOfTheGovernorsSigmaR) {
  ToolCell c;
  c.config.start.enabled = false;
  const auto controller = c.Make(c.Priors(0.0));
  const double k_sigma = c.config.gains.observer.k_sigma;
  for (long k = 0; k < 3000; ++k) {
    c.Tick(controller.get(), k, nullptr);
    if (k % 100 != 0) continue;
    const SafetyGovernor& g = controller->safety();
    ASSERT_LT((controller->zeta_d() - (g.sigma_r_dot() + k_sigma * g.sigma_r())).cwiseAbs().maxCoeff(), 1e-12);
    ASSERT_LT((controller->zeta_dot_d() - (g.sigma_r_ddot() + k_sigma * g.sigma_r_dot())).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// 5 cm priors: the agents disagree at first. While the gate is closed every
// command is -q_dot / dt (a robot given a speed is stopped in one tick) and
// the task's clock does not run; the gate opens once, with one task_start
// event, and the task's clock starts there.
TEST(CellController, TheStartGateHoldsEveryRobotUntilTheAgentsAgree) {
  ToolCell c;
  testing::RecordingSink events;
  const auto controller = c.Make(c.Priors(0.05));
  EXPECT_FALSE(controller->start_gate().open());
  EXPECT_FALSE(controller->safety().task_started());
  c.x_dot = Vector::LinSpaced(c.task.dim(), -0.1, 0.1);  // a speed the hold must cancel (the plant is not run)
  long k = 0;
  for (; k < 3000 && !controller->start_gate().open(); ++k) {
    controller->Step(k, k * c.dt, c.dt, c.Sensors(), c.persons, &c.y, &events);
    if (controller->start_gate().open()) break;  // this tick's command was the agents' own
    for (int i = 0; i < 3; ++i) {
      // y = -q_dot / dt: |q_dot| <= 0.1 over 1e-3 gives 100, rounded at 1e-14.
      ASSERT_LT((c.y[static_cast<size_t>(i)] + c.x_dot.segment<6>(6 * i) / c.dt).cwiseAbs().maxCoeff(), 1e-10)
          << "tick " << k << ", worker " << i;
    }
    ASSERT_EQ(controller->safety().status().s_n, 0.0) << "tick " << k;
    ASSERT_EQ(events.Count(EventKind::kTaskStart), 0);
  }
  ASSERT_TRUE(controller->start_gate().open()) << "the gate never opened";
  ASSERT_GT(k, 1) << "5 cm priors must take more than a tick to agree";
  // Opened after tick k: open from t = (k + 1) dt on.
  EXPECT_NEAR(controller->start_gate().opened_at(), (k + 1) * c.dt, 1e-12);
  EXPECT_TRUE(controller->safety().task_started());
  EXPECT_NEAR(controller->safety().task_start(), (k + 1) * c.dt, 1e-12);
  ASSERT_EQ(events.Count(EventKind::kTaskStart), 1);
  EXPECT_NEAR(events.Of(EventKind::kTaskStart)[0].t, (k + 1) * c.dt, 1e-12);
  // Without the hold the gate is open from the start, the clock runs from t = 0.
  c.config.start.enabled = false;
  const auto free = c.Make(c.Priors(0.05));
  EXPECT_TRUE(free->start_gate().open());
  EXPECT_TRUE(free->safety().task_started());
  EXPECT_EQ(free->safety().task_start(), 0.0);
}

// The carry with nobody near (one person 50 m away), from 5 cm priors held
// at the start, at the paper's step and at half of it.
struct CarryFigures {
  double max_error = 0.0;       // m, ||sigma_r - sigma|| once the gate is open
  double max_observer = 0.0;    // m, ||x_tilde*|| from 0.5 s after the gate
  double before_motion = 0.0;   // m, the task error over the last 0.1 s of the first dwell
  double at_end = 0.0;          // m, the task error on the last tick (1 s at rest, plus 2 s)
};

CarryFigures RunTheCarry(double dt) {
  ToolCell c;
  c.dt = dt;
  testing::RecordingSink events;
  const auto controller = c.Make(c.Priors(0.05));
  CarryFigures f;
  const long ticks = std::lround((c.path.final_s() + 3.0) / c.dt);
  for (long k = 0; k <= ticks; ++k) {
    c.Tick(controller.get(), k, &events);
    const SafetyStatus& st = controller->safety().status();
    // The paper's layer: nobody near, NOMINAL on every tick and s_r = s_n.
    EXPECT_EQ(st.mode, SafetyMode::kNominal) << "t = " << k * c.dt;
    EXPECT_EQ(st.s_r, st.s_n) << "t = " << k * c.dt;
    if (st.mode != SafetyMode::kNominal) break;
    if (!controller->start_gate().open()) continue;
    const double e = c.TaskError(*controller);
    f.max_error = std::max(f.max_error, e);
    if (st.s_n > 0.9 && st.s_n < 1.0) f.before_motion = std::max(f.before_motion, e);
    if (k * c.dt > controller->start_gate().opened_at() + 0.5) {
      f.max_observer = std::max(f.max_observer, controller->ObserverError(c.x));
    }
    f.at_end = e;
  }
  EXPECT_EQ(controller->safety().status().s_r, c.path.final_s());
  EXPECT_EQ(events.Count(EventKind::kTransition), 0);
  std::printf("  dt %.1e s: gate open at %.3f s; task error <= %.2e m (%.2e before the motion, %.2e at the end), "
              "observer error <= %.2e m\n",
              dt, controller->start_gate().opened_at(), f.max_error, f.before_motion, f.at_end, f.max_observer);
  return f;
}

TEST(CellController, TheNominalCarryKeepsTheTaskErrorBoundedOverTheWholeRun) {
  const CarryFigures a = RunTheCarry(1e-3), b = RunTheCarry(5e-4);
  // With exact estimates the agents track exactly (worker_agent_test); what
  // the carry leaves is the lag of messages one tick old and of explicit
  // Euler, proportional to dt times the formation's speed (peak 0.94 m/s
  // and 0.47 rad/s): 4.6 mm and 16 mm of observer error at 1 ms. Halving
  // the step halves both (1.6x at least asserted): a lag, not a bias.
  EXPECT_LT(a.max_error, 1e-2);
  EXPECT_LT(a.max_observer, 3e-2);
  EXPECT_GT(a.max_error / b.max_error, 1.6);
  EXPECT_GT(a.max_observer / b.max_observer, 1.6);
  // At rest again the carry's lag is gone: back to the level before it.
  for (const CarryFigures& f : {a, b}) {
    EXPECT_GT(f.before_motion, 0.0);
    EXPECT_LT(f.at_end, 1.5 * f.before_motion);
    EXPECT_LT(f.at_end, 1e-3);
  }
}

// sigma_min(J) = 0.01 < damping_threshold 0.05 damps worker 2's inverse:
// one damping_on event naming it, one damping_off once J is well again.
TEST(CellController, ADampedInverseIsReportedAtItsOnsetAndItsEnd) {
  ToolCell c;
  c.config.start.enabled = false;
  testing::RecordingSink events;
  const auto controller = c.Make(c.Priors(0.0));
  for (long k = 0; k < 30; ++k) {
    std::vector<AgentSensors> s = c.Sensors();
    if (k >= 10 && k < 20) s[1].J *= 0.01;
    controller->Step(k, k * c.dt, c.dt, s, c.persons, &c.y, &events);
    EXPECT_EQ(controller->step_info(1).local.mu > 0.0, k >= 10 && k < 20) << "tick " << k;
    EXPECT_EQ(controller->step_info(0).local.mu, 0.0);
  }
  ASSERT_EQ(events.Count(EventKind::kDampingOn), 1);
  ASSERT_EQ(events.Count(EventKind::kDampingOff), 1);
  EXPECT_NEAR(events.Of(EventKind::kDampingOn)[0].t, 10 * c.dt, 1e-12);
  EXPECT_NEAR(events.Of(EventKind::kDampingOff)[0].t, 20 * c.dt, 1e-12);
  EXPECT_EQ(events.Of(EventKind::kDampingOn)[0].detail.rfind("worker 2:", 0), 0u) << events.Of(EventKind::kDampingOn)[0].detail;
}

TEST(CellController, TheObserverErrorStacksEveryAgentsErrorAgainstTheTrueCell) {
  ToolCell c;
  std::vector<AgentMessage> initial = c.Priors(0.0);
  initial[0].xh(0) += 0.03;
  initial[2].xh(7) -= 0.04;
  const auto controller = c.Make(initial);
  EXPECT_NEAR(controller->ObserverError(c.x), 0.05, 1e-15);
  EXPECT_EQ(controller->num_workers(), 3);
}

}  // namespace
}  // namespace safecell::control
