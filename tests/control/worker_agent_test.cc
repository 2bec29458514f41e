// control/worker_agent.h, one worker's tick on workers whose robot is its
// own tool (6 joints, x_i = q_i: J = I, J_dot = 0), so that every layer has
// a closed form: one step is (7)-(9), (10)-(11) and (12)-(14) written out
// with the dense J_sigma^-1, followed by the semi-implicit update; the
// residual is the observer's innovation or alpha / k_sigma, zero when every
// estimate agrees and the offset times the terms it enters otherwise; with
// exact estimates the velocity command is the cell's own velocity and the
// acceleration its own; and three agents on a path graph, over the bus,
// agree on a constant reference held by the leader alone, estimate the
// whole cell and drive it into the reference formation.
#include "control/worker_agent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>
#include <random>
#include <stdexcept>

#include "control/graph.h"
#include "control/message_bus.h"
#include "control/start_gate.h"

namespace safecell::control {
namespace {

// Worker i's sensors when its robot is its tool: x_i = q_i, J = I.
AgentSensors ToolRobot(const Vector6& q, const Vector6& q_dot) {
  AgentSensors s;
  s.x = q;
  s.J = Matrix6X::Identity(6, 6);
  s.Jdot_qdot.setZero();
  s.q = q;
  s.q_dot = q_dot;
  return s;
}

Vector Random(Eigen::Index n, double scale, std::mt19937_64* rng) {
  std::normal_distribution<double> nd(0.0, scale);
  return Vector::NullaryExpr(n, [&] { return nd(*rng); });
}

double Sign(double v) { return (v > 0.0) - (v < 0.0); }

// The agent's state and its neighbours' messages: everything a step reads.
struct OneStep {
  explicit OneStep(int agent_index) : task(3), graph(3, {{0, 1}, {1, 2}, {2, 0}}), i(agent_index) {
    std::mt19937_64 rng(23);
    self = {Random(task.dim(), 1.0, &rng), Random(task.dim(), 1.0, &rng), Random(task.dim(), 1.0, &rng)};
    for (size_t k = 0; k < graph.neighbours(i).size(); ++k) {
      nb.push_back({Random(task.dim(), 1.0, &rng), Random(task.dim(), 1.0, &rng), Random(task.dim(), 1.0, &rng)});
    }
    q = Random(6, 1.0, &rng);
    q_dot = Random(6, 1.0, &rng);
    zeta_d = Random(task.dim(), 1.0, &rng);
    zeta_dot_d = Random(task.dim(), 1.0, &rng);
  }
  std::vector<const AgentMessage*> Inbox() const {
    std::vector<const AgentMessage*> v;
    for (const auto& m : nb) v.push_back(&m);
    return v;
  }
  TaskFunction task;
  CommGraph graph;
  int i;
  WorkerGains gains;  // the paper's: k1 = 200, k2 = 10, k_o = 20, k_sigma = 10, lambda_sigma = 10
  AgentMessage self;
  std::vector<AgentMessage> nb;
  Vector6 q, q_dot;
  Vector zeta_d, zeta_dot_d;
};

void ExpectOneStepIsTheThreeLayers(int i, bool leader) {
  OneStep c(i);
  const double dt = 1e-3;
  WorkerAgent agent(i, c.task, c.gains, c.self, Vector::Zero(6), Vector::Zero(6));
  const ReferenceSignal ref = leader ? ReferenceSignal{&c.zeta_d, &c.zeta_dot_d} : ReferenceSignal{};
  Vector y;
  AgentStepInfo info;
  agent.Step(ToolRobot(c.q, c.q_dot), c.Inbox(), ref, dt, &y, &info);

  // (7)-(9): alpha, alpha_dot and u = k1 sign(alpha_dot + k2 sig(alpha)^1/2).
  const AgentMessage& s = c.self;
  Vector alpha = Vector::Zero(c.task.dim()), alpha_dot = Vector::Zero(c.task.dim());
  for (const auto& m : c.nb) alpha += m.z - s.z, alpha_dot += m.w - s.w;
  if (leader) alpha += c.zeta_d - s.z, alpha_dot += c.zeta_dot_d - s.w;
  Vector u(c.task.dim());
  for (Eigen::Index k = 0; k < u.size(); ++k) {
    u(k) = c.gains.estimator.k1 * Sign(alpha_dot(k) + c.gains.estimator.k2 * Sign(alpha(k)) * std::sqrt(std::abs(alpha(k))));
  }
  // (10)-(11) with the dense inverse: k_o (consensus + Pi_i (x - xh)) + J^-1 z - k_sigma xh.
  const double k_o = c.gains.observer.k_o, k_sigma = c.gains.observer.k_sigma;
  Vector innovation = Vector::Zero(c.task.dim());
  for (const auto& m : c.nb) innovation += m.xh - s.xh;
  innovation.segment<6>(6 * i) += c.q - s.xh.segment<6>(6 * i);
  const Matrix& Jinv = c.task.J_sigma_inverse();
  const Vector xh_dot = k_o * innovation + Jinv * s.z - k_sigma * s.xh;
  // (12)-(14) with J = I (sigma_min = 1: no damping, no null space):
  // y = v_dot + lambda_sigma (v - q_dot).
  const Vector6 v = (Jinv * s.z).segment<6>(6 * i) - k_sigma * s.xh.segment<6>(6 * i);
  const Vector6 v_dot = (Jinv * s.w).segment<6>(6 * i) - k_sigma * xh_dot.segment<6>(6 * i);
  const Vector6 y_expected = v_dot + c.gains.local.lambda_sigma * (v - c.q_dot);

  // Entries are O(1) to O(k_o k_sigma); the dense inverse and the agent's
  // prefix sums differ by rounding only (1e-12 relative to 1e3 is 1e-15 per op).
  EXPECT_LT((info.v - v).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_EQ(y.size(), 6);
  EXPECT_LT((y - y_expected).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + y_expected.cwiseAbs().maxCoeff()));
  EXPECT_EQ(info.local.mu, 0.0);
  EXPECT_NEAR(info.local.sigma_min, 1.0, 1e-9);
  // The residual: the larger of |innovation|_inf and |alpha|_inf / k_sigma.
  EXPECT_NEAR(info.residual, std::max(innovation.lpNorm<Eigen::Infinity>(), alpha.lpNorm<Eigen::Infinity>() / k_sigma),
              1e-12);
  // Semi-implicit Euler for (7): w first, then z with the new w; explicit Euler for xh.
  const AgentMessage& n = agent.state();
  EXPECT_LT((n.w - (s.w + dt * u)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((n.z - (s.z + dt * (s.w + dt * u))).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((n.xh - (s.xh + dt * xh_dot)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(WorkerAgent, AFollowersStepIsTheEstimatorTheObserverAndTheLocalControl) { ExpectOneStepIsTheThreeLayers(1, false); }

TEST(WorkerAgent, TheLeadersStepAddsTheReferenceToItsEstimator) { ExpectOneStepIsTheThreeLayers(0, true); }

// A cell at rest at x whose every agent knows it: z = k_sigma J_sigma x,
// w = 0, xh = x, the leader's reference the same.
struct AgreedCell {
  AgreedCell() : task(3), graph(3, {{0, 1}, {1, 2}, {2, 0}}) {
    std::mt19937_64 rng(5);
    x = Random(task.dim(), 1.0, &rng);
    task.Apply(x, &zeta);
    zeta *= gains.observer.k_sigma;
    state = {zeta, Vector::Zero(task.dim()), x};
    zeta_dot = Vector::Zero(task.dim());
  }
  AgentStepInfo StepAgent(int i, const std::vector<AgentMessage>& neighbours, const AgentMessage& own, Vector* y) {
    WorkerAgent agent(i, task, gains, own, Vector::Zero(6), Vector::Zero(6));
    std::vector<const AgentMessage*> inbox;
    for (const auto& m : neighbours) inbox.push_back(&m);
    const ReferenceSignal ref = i == 0 ? ReferenceSignal{&zeta, &zeta_dot} : ReferenceSignal{};
    AgentStepInfo info;
    agent.Step(ToolRobot(x.segment<6>(6 * i), Vector6::Zero()), inbox, ref, 1e-3, y, &info);
    return info;
  }
  TaskFunction task;
  CommGraph graph;
  WorkerGains gains;
  Vector x, zeta, zeta_dot;
  AgentMessage state;
};

TEST(WorkerAgent, TheResidualIsZeroWhenEveryEstimateAgreesAndTheOffsetTimesItsTermsOtherwise) {
  AgreedCell c;
  Vector y;
  for (int i = 0; i < 3; ++i) {
    const AgentStepInfo info = c.StepAgent(i, {c.state, c.state}, c.state, &y);
    // J^-1 (k_sigma J x) - k_sigma x: rounding of O(1) entries only.
    EXPECT_LT(info.residual, 1e-12) << "agent " << i;
    EXPECT_LT(info.v.cwiseAbs().maxCoeff(), 1e-12) << "agent " << i;
    EXPECT_LT(y.cwiseAbs().maxCoeff(), 1e-9) << "agent " << i;  // at rest, and told to stay
  }
  const double d = 0.01;
  // Agent 1 (neighbours 0 and 2; its own block is 1):
  //  - one neighbour's xh off by d in block 0: the consensus term is d;
  AgentMessage off = c.state;
  off.xh(0) += d;
  EXPECT_NEAR(c.StepAgent(1, {off, c.state}, c.state, &y).residual, d, 1e-12);
  //  - its own xh off by d in block 0: both consensus terms, 2 d;
  EXPECT_NEAR(c.StepAgent(1, {c.state, c.state}, off, &y).residual, 2 * d, 1e-12);
  //  - its own xh off by d in its own block: the measurement term too, 3 d;
  AgentMessage own = c.state;
  own.xh(6 + 2) += d;
  EXPECT_NEAR(c.StepAgent(1, {c.state, c.state}, own, &y).residual, 3 * d, 1e-12);
  //  - a neighbour's z off by d (xh all agree): alpha = d, the residual d / k_sigma.
  AgentMessage z_off = c.state;
  z_off.z(4) += d;
  EXPECT_NEAR(c.StepAgent(1, {c.state, z_off}, c.state, &y).residual, d / c.gains.observer.k_sigma, 1e-12);
}

// zeta = sigma_dot + k_sigma sigma and xh = x: v_i = Gamma_i J^-1 zeta -
// k_sigma x_i = x_dot_i; with w = zeta_dot, v_dot = x_ddot_i, and a robot
// already at x_dot_i is told to accelerate at x_ddot_i: exact tracking.
TEST(WorkerAgent, WithExactEstimatesTheCommandIsTheCellsOwnVelocityAndAcceleration) {
  const TaskFunction task(3);
  const WorkerGains gains;
  std::mt19937_64 rng(9);
  const Vector x = Random(task.dim(), 1.0, &rng), x_dot = Random(task.dim(), 0.5, &rng),
               x_ddot = Random(task.dim(), 0.5, &rng);
  const double k_sigma = gains.observer.k_sigma;
  Vector s, s_dot, s_ddot;
  task.Apply(x, &s);
  task.Apply(x_dot, &s_dot);
  task.Apply(x_ddot, &s_ddot);
  const AgentMessage exact{s_dot + k_sigma * s, s_ddot + k_sigma * s_dot, x};
  for (int i = 0; i < 3; ++i) {
    WorkerAgent agent(i, task, gains, exact, Vector::Zero(6), Vector::Zero(6));
    const Vector zeta = exact.z, zeta_dot = exact.w;
    const ReferenceSignal ref = i == 0 ? ReferenceSignal{&zeta, &zeta_dot} : ReferenceSignal{};
    Vector y;
    AgentStepInfo info;
    agent.Step(ToolRobot(x.segment<6>(6 * i), x_dot.segment<6>(6 * i)), {&exact, &exact}, ref, 1e-3, &y, &info);
    // Entries O(k_sigma): rounding at 1e-14; y carries k_o and k_sigma times it.
    EXPECT_LT((info.v - x_dot.segment<6>(6 * i)).cwiseAbs().maxCoeff(), 1e-12) << "agent " << i;
    EXPECT_LT((y - x_ddot.segment<6>(6 * i)).cwiseAbs().maxCoeff(), 1e-10) << "agent " << i;
    EXPECT_LT(info.residual, 1e-12) << "agent " << i;
  }
}

// Three agents on the path graph wo1 - wo2 - wo3, the leader wo1 the only
// one told the reference, messages one tick late on the bus; the robots
// start at rest 0.3 m and 0.2 rad from the reference formation, each
// agent's prior 5 cm off the truth and its z off zeta_d by 0.5 (std).
// What is left over the last of 8 s (e^-70 of the start at k_sigma = 10/s).
struct Settled {
  double z = 0.0, w = 0.0, xh = 0.0, task = 0.0, speed = 0.0, residual = 0.0;  // inf-norms
};

Settled RunToAConstantReference(double dt) {
  const TaskFunction task(3);
  const CommGraph graph(3, {{0, 1}, {1, 2}});
  const WorkerGains gains;
  const double k_sigma = gains.observer.k_sigma;
  std::mt19937_64 rng(31);
  const Vector x_d = Random(task.dim(), 1.0, &rng);
  Vector sigma_d, zeta_d;
  task.Apply(x_d, &sigma_d);
  zeta_d = k_sigma * sigma_d;
  const Vector zeta_dot_d = Vector::Zero(task.dim());
  Vector x = x_d + Vector::Constant(task.dim(), 0.3);
  for (int i = 0; i < 3; ++i) x.segment<3>(6 * i + 3) = x_d.segment<3>(6 * i + 3) - Vector3::Constant(0.2);
  Vector x_dot = Vector::Zero(task.dim());
  std::vector<AgentMessage> initial;
  for (int i = 0; i < 3; ++i) {
    initial.push_back({zeta_d + Random(task.dim(), 0.5, &rng), Vector::Zero(task.dim()), x + Random(task.dim(), 0.05, &rng)});
  }
  std::vector<WorkerAgent> agents;
  for (int i = 0; i < 3; ++i) agents.emplace_back(i, task, gains, initial[static_cast<size_t>(i)], Vector::Zero(6), Vector::Zero(6));
  MessageBus bus(graph, BusParams{}, initial);
  Settled out;
  const long ticks = std::lround(8.0 / dt);
  std::vector<Vector> y(3);
  for (long k = 0; k < ticks; ++k) {
    const bool last_second = k * dt >= 7.0;
    for (int i = 0; i < 3; ++i) {
      bus.Publish(k, i, agents[static_cast<size_t>(i)].state());
      std::vector<const AgentMessage*> inbox;
      for (size_t n = 0; n < graph.neighbours(i).size(); ++n) inbox.push_back(&bus.Inbox(i, static_cast<int>(n)));
      const ReferenceSignal ref = i == 0 ? ReferenceSignal{&zeta_d, &zeta_dot_d} : ReferenceSignal{};
      AgentStepInfo info;
      agents[static_cast<size_t>(i)].Step(ToolRobot(x.segment<6>(6 * i), x_dot.segment<6>(6 * i)), inbox, ref, dt,
                                          &y[static_cast<size_t>(i)], &info);
      if (last_second) out.residual = std::max(out.residual, info.residual);
    }
    bus.Deliver(k, k * dt, nullptr);
    for (int i = 0; i < 3; ++i) {  // the plant: semi-implicit Euler of q_ddot = y
      x_dot.segment<6>(6 * i) += dt * y[static_cast<size_t>(i)];
      x.segment<6>(6 * i) += dt * x_dot.segment<6>(6 * i);
    }
    if (!last_second) continue;
    for (const auto& a : agents) {
      out.z = std::max(out.z, (a.state().z - zeta_d).lpNorm<Eigen::Infinity>());
      out.w = std::max(out.w, a.state().w.lpNorm<Eigen::Infinity>());
      out.xh = std::max(out.xh, (a.state().xh - x).lpNorm<Eigen::Infinity>());
    }
    Vector sigma;
    task.Apply(x, &sigma);
    out.task = std::max(out.task, (sigma - sigma_d).lpNorm<Eigen::Infinity>());
    out.speed = std::max(out.speed, x_dot.lpNorm<Eigen::Infinity>());
  }
  std::printf("  dt %.1e s, last second: |z - zeta_d| <= %.2e, |w| <= %.2e, |xh - x| <= %.2e, |sigma - sigma_d| <= %.2e, "
              "|x_dot| <= %.2e, residual <= %.2e\n",
              dt, out.z, out.w, out.xh, out.task, out.speed, out.residual);
  return out;
}

TEST(WorkerAgent, ThreeAgentsOverTheBusAgreeOnAConstantReferenceAndDriveTheCellIntoIt) {
  const WorkerGains gains;
  const double k1 = gains.estimator.k1, k_sigma = gains.observer.k_sigma;
  const Settled a = RunToAConstantReference(1e-3), b = RunToAConstantReference(5e-4);
  for (const auto& [dt, s] : {std::pair<double, Settled>{1e-3, a}, {5e-4, b}}) {
    // u is -k1, 0 or k1: w is a multiple of k1 dt, and settled it chatters
    // within one step of zero.
    EXPECT_LE(s.w, k1 * dt * (1.0 + 1e-9)) << dt;
    // The cell follows z through k_sigma: a z off zeta_d by delta holds
    // sigma and xh off by delta / k_sigma (twice that: the agents' offsets add).
    EXPECT_LT(s.task, 2.0 * s.z / k_sigma) << dt;
    EXPECT_LT(s.xh, 2.0 * s.z / k_sigma) << dt;
    EXPECT_LT(s.speed, 2.0 * s.z) << dt;
    // Agreed in the start gate's sense (control/start_gate.h: 1 mm).
    EXPECT_LT(s.residual, StartHoldParams{}.tolerance) << dt;
  }
  // What is left is the discrete sign law's chatter, O(dt^2) (4x per halved
  // step; at least 2.5x asserted), not a bias of the laws: 2.9e-3 at 1 ms,
  // bounded at 5e-3 (and the cell at 5e-4 m, half a millimetre).
  EXPECT_LT(a.z, 5e-3);
  EXPECT_LT(a.task, 5e-4);
  EXPECT_GT(a.z / b.z, 2.5);
  EXPECT_GT(a.task / b.task, 2.5);
  EXPECT_GT(a.xh / b.xh, 2.5);
}

TEST(WorkerAgent, RejectsATaskWhosePosesAreNotSixDimensional) {
  const TaskFunction task(2, 3);
  const AgentMessage m{Vector::Zero(6), Vector::Zero(6), Vector::Zero(6)};
  EXPECT_THROW(WorkerAgent(0, task, WorkerGains{}, m, Vector::Zero(6), Vector::Zero(6)), std::invalid_argument);
}

}  // namespace
}  // namespace safecell::control
