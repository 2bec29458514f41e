// sim/cell_simulation.h, the tick on the paper cell (ideal perception):
// Evaluate() describes the cell at time() and leaves the robots alone;
// Advance() integrates this tick's commands and steps the clock; the same
// scenario and seed give bit-identical runs, another seed changes the
// agents' priors (and through them the motion) but not the truth the seed
// does not enter; and the stages are wired as docs/TICK.md says: the loads
// read the leader's command of the previous tick, the world is posed from
// this tick's kinematics, loads and bodies, contacts are detected when due.
#include "sim/cell_simulation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/recording_sink.h"
#include "tests/test_util.h"

namespace safecell::sim {
namespace {

using control::EventKind;

scenario::ScenarioConfig Paper(bool world) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  c.perception.mode = scenario::PerceptionMode::kIdeal;
  c.world_enabled = world;
  c.validation.enabled = false;
  return c;
}

TEST(CellSimulation, EvaluateLeavesTheRobotsAloneAndAdvanceIntegratesItsCommands) {
  CellSimulation sim(Paper(false), 7, nullptr);
  EXPECT_EQ(sim.tick(), 0);
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_EQ(sim.dt(), 1e-3);
  for (long k = 0; k < 1500; ++k) {
    const std::vector<RobotState> before = sim.robots();
    sim.Evaluate();
    ASSERT_EQ(sim.tick(), k);
    for (size_t i = 0; i < before.size(); ++i) {
      ASSERT_EQ(sim.robots()[i].q, before[i].q) << "tick " << k;
      ASSERT_EQ(sim.robots()[i].q_dot, before[i].q_dot) << "tick " << k;
    }
    const std::vector<Eigen::VectorXd> y = sim.joint_accelerations();
    const long hits = sim.limit_hits();
    sim.Advance();
    ASSERT_EQ(sim.tick(), k + 1);
    ASSERT_EQ(sim.time(), (k + 1) * sim.dt());
    if (sim.limit_hits() != hits) continue;  // a limit clamps the plant (plant_stage_test)
    // Stage 9: semi-implicit Euler of this tick's y.
    for (size_t i = 0; i < before.size(); ++i) {
      const Eigen::VectorXd q_dot = before[i].q_dot + sim.dt() * y[i];
      ASSERT_EQ(sim.robots()[i].q_dot, q_dot) << "tick " << k;
      ASSERT_EQ(sim.robots()[i].q, before[i].q + sim.dt() * q_dot) << "tick " << k;
    }
  }
  // The start hold opened within the 1.5 s and the robots moved.
  EXPECT_TRUE(sim.controller().start_gate().open());
  EXPECT_GT(sim.robots()[0].q_dot.norm(), 0.0);
}

// Runs of 1.2 s (the start hold and the first motion) with the world on and
// both of the seed's streams in use: the agents' priors and the network's
// drops (10 %).
TEST(CellSimulation, TheSameSeedGivesBitIdenticalRunsAnotherChangesOnlyWhatItSeeds) {
  scenario::ScenarioConfig c = Paper(true);
  c.controller.bus.drop_probability = 0.1;
  testing::RecordingSink ea, eb;
  CellSimulation a(c, 7, &ea), b(c, 7, &eb), other(c, 8, nullptr);
  std::vector<long> drops_a, drops_other;
  // The seed draws the agents' priors: the same for a and b, another for `other`.
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.controller().agent(i).state().xh, b.controller().agent(i).state().xh);
    EXPECT_NE(a.controller().agent(i).state().xh, other.controller().agent(i).state().xh);
  }
  bool diverged = false;
  for (long k = 0; k < 1200; ++k) {
    a.Evaluate();
    b.Evaluate();
    other.Evaluate();
    for (size_t i = 0; i < 3; ++i) {
      ASSERT_EQ(a.robots()[i].q, b.robots()[i].q) << "tick " << k;
      ASSERT_EQ(a.robots()[i].q_dot, b.robots()[i].q_dot) << "tick " << k;
      ASSERT_EQ(a.joint_accelerations()[i], b.joint_accelerations()[i]) << "tick " << k;
      ASSERT_EQ(a.controller().agent(static_cast<int>(i)).state().xh, b.controller().agent(static_cast<int>(i)).state().xh);
      diverged = diverged || a.robots()[i].q != other.robots()[i].q;
    }
    ASSERT_EQ(a.x(), b.x()) << "tick " << k;
    ASSERT_EQ(a.controller().safety().status().s_r, b.controller().safety().status().s_r) << "tick " << k;
    for (size_t l = 0; l < a.loads().X_W_loads().size(); ++l) {
      ASSERT_TRUE(a.loads().X_W_loads()[l].isApprox(b.loads().X_W_loads()[l], 0.0)) << "tick " << k;
    }
    // The operator's walk is the scenario's, not the seed's.
    ASSERT_EQ(a.operator_truth().p_WC, other.operator_truth().p_WC) << "tick " << k;
    ASSERT_EQ(a.operator_estimate().p_WO, other.operator_estimate().p_WO) << "tick " << k;
    ASSERT_EQ(a.controller().bus().dropped(), b.controller().bus().dropped()) << "tick " << k;
    drops_a.push_back(a.controller().bus().dropped());
    drops_other.push_back(other.controller().bus().dropped());
    a.Advance();
    b.Advance();
    other.Advance();
  }
  // The same events, in the same order, with the same words.
  ASSERT_EQ(ea.events.size(), eb.events.size());
  for (size_t i = 0; i < ea.events.size(); ++i) {
    ASSERT_EQ(ea.events[i].t, eb.events[i].t) << i;
    ASSERT_EQ(ea.events[i].kind, eb.events[i].kind) << i;
    ASSERT_EQ(ea.events[i].detail, eb.events[i].detail) << i;
  }
  EXPECT_GT(ea.Count(EventKind::kMessageDropped), 0);
  EXPECT_NE(drops_a, drops_other);  // another seed drops other messages
  EXPECT_EQ(a.controller().start_gate().opened_at(), b.controller().start_gate().opened_at());
  // The priors decide when the agents agree, and the motion from there.
  EXPECT_TRUE(diverged);
  EXPECT_NE(a.controller().start_gate().opened_at(), other.controller().start_gate().opened_at());
  for (int kind = 0; kind < twin::kNumContactKinds; ++kind) {
    EXPECT_EQ(a.world_stage()->contacts()[static_cast<size_t>(kind)].ticks,
              b.world_stage()->contacts()[static_cast<size_t>(kind)].ticks);
  }
}

// Stage 3 reads the leader's command of the previous tick: on the tick the
// leader's s_r first reaches the grasp's s, load1 is not yet picked up; on
// the next it is. Stage 4 poses the world from this tick's link frames,
// loads (the carried one marked) and body; stage 7 detects every world
// period (1 ms in the paper cell).
TEST(CellSimulation, TheStagesAreWiredAsTheTickSays) {
  testing::RecordingSink events;
  CellSimulation sim(Paper(true), 7, &events);
  ASSERT_NE(sim.world(), nullptr);
  EXPECT_EQ(sim.validation(), nullptr);  // validation.enabled: false
  EXPECT_EQ(sim.watchers(), nullptr);    // ideal perception
  ASSERT_EQ(events.Count(EventKind::kGainCondition), 1);  // (15), at construction
  EXPECT_EQ(events.events[0].t, 0.0);
  const double s_grasp = sim.model().load_actions[0].s;
  long crossed = -1;
  for (long k = 0; k < 2500; ++k) {
    sim.Evaluate();
    const double s_r = sim.controller().safety().status().s_r;
    if (crossed < 0 && s_r >= s_grasp) {
      crossed = k;
      EXPECT_EQ(sim.loads().attached_load(), -1) << "picked up on the tick the leader decided it";
    } else if (crossed >= 0 && k == crossed + 1) {
      EXPECT_EQ(sim.loads().attached_load(), 0) << "not picked up on the next tick";
      EXPECT_EQ(events.Count(EventKind::kGrasp), 1);
      EXPECT_NEAR(events.Of(EventKind::kGrasp)[0].t, sim.time(), 1e-12);
    }
    if (crossed < 0) {
      ASSERT_EQ(sim.loads().attached_load(), -1);
    }
    // This tick's world: every link at this tick's link frames, every load, her body.
    if (k % 50 == 0 || k == crossed + 1) {
      for (const twin::WorldBody& b : sim.world()->bodies()) {
        if (b.kind == twin::BodyKind::kRobotLink) {
          ASSERT_TRUE(b.X_WB.isApprox(sim.kinematics_stage().EvalLinkPoses(b.robot)[static_cast<size_t>(b.index)], 0.0))
              << b.name << " at tick " << k;
        } else if (b.kind == twin::BodyKind::kLoad) {
          ASSERT_TRUE(b.X_WB.isApprox(sim.loads().X_W_loads()[static_cast<size_t>(b.index)], 0.0)) << b.name;
        } else if (b.kind == twin::BodyKind::kHuman) {
          ASSERT_TRUE(b.X_WB.isApprox(sim.operator_output().body[static_cast<size_t>(b.index)], 0.0)) << b.name;
        }
      }
      ASSERT_EQ(sim.world()->carried_load(), sim.loads().attached_load());
      // Stage 2's tool poses are what the controller's agents sense and what the task error is of.
      for (int i = 0; i < 3; ++i) {
        ASSERT_EQ(sim.kinematics().sensors[static_cast<size_t>(i)].x, sim.x().segment<6>(6 * i));
      }
      Eigen::VectorXd sigma;
      sim.task().Apply(sim.x(), &sigma);
      ASSERT_EQ(sim.TaskError(), (sim.controller().safety().sigma_r() - sigma).norm());
      ASSERT_EQ(sim.ObserverError(), sim.controller().ObserverError(sim.x()));
    }
    sim.Advance();
  }
  ASSERT_GT(crossed, 0) << "the leader never reached the grasp";
  // Picked up at mid-dwell on the first waypoint: s_r = 1 s after the gate opened.
  EXPECT_NEAR(crossed * sim.dt(), sim.controller().start_gate().opened_at() + s_grasp, 2 * sim.dt());
  // The carried load on its pick-up station: a planned load-station contact, every tick since.
  const ContactCounts& ls = sim.world_stage()->contacts(twin::ContactKind::kLoadStation);
  EXPECT_EQ(ls.onsets, ls.planned);
  EXPECT_EQ(ls.unplanned, 0);
  EXPECT_EQ(sim.world_stage()->contacts(twin::ContactKind::kRobotHuman).onsets, 0);
}

// world.period 5 ms: contacts only on every fifth tick (each counts the 5
// ticks of its period), and the world posed only then (no watchers, no validation).
TEST(CellSimulation, ContactsAreDetectedOnlyWhenTheWorldPeriodIsDue) {
  scenario::ScenarioConfig c = Paper(true);
  c.world_period = 0.005;
  CellSimulation sim(c, 7, nullptr);
  ASSERT_EQ(sim.model().world_every, 5);
  long last_ticks = -1;
  std::vector<Eigen::Isometry3d> posed;
  for (long k = 0; k < 2500; ++k) {
    sim.Evaluate();
    const ContactCounts& ls = sim.world_stage()->contacts(twin::ContactKind::kLoadStation);
    if (last_ticks >= 0 && k % 5 != 0) {
      ASSERT_EQ(ls.ticks, last_ticks) << "tick " << k;
    }
    EXPECT_EQ(ls.ticks % 5, 0);
    last_ticks = ls.ticks;
    const auto& bodies = sim.world()->bodies();
    if (k % 5 == 0) {
      posed.clear();
      for (const auto& b : bodies) posed.push_back(b.X_WB);
    } else {
      for (size_t b = 0; b < bodies.size(); ++b) ASSERT_TRUE(bodies[b].X_WB.isApprox(posed[b], 0.0)) << "tick " << k;
    }
    sim.Advance();
  }
  EXPECT_GT(last_ticks, 0) << "the carried load never touched its station";
  // On demand: UpdateWorld poses at time() and detects.
  sim.Evaluate();
  sim.UpdateWorld();
  for (const twin::WorldBody& b : sim.world()->bodies()) {
    if (b.kind == twin::BodyKind::kRobotLink) {
      ASSERT_TRUE(b.X_WB.isApprox(sim.kinematics_stage().EvalLinkPoses(b.robot)[static_cast<size_t>(b.index)], 0.0));
    }
  }
}

TEST(CellSimulation, WithoutAWorldThereIsNoWorldStageAndNoValidation) {
  scenario::ScenarioConfig c = Paper(false);
  c.validation.enabled = true;
  CellSimulation sim(c, 7, nullptr);
  EXPECT_EQ(sim.world(), nullptr);
  EXPECT_EQ(sim.world_stage(), nullptr);
  EXPECT_EQ(sim.validation(), nullptr);
  sim.Evaluate();
  sim.UpdateWorld();  // nothing to pose: a no-op
  sim.Advance();
  EXPECT_EQ(sim.tick(), 1);
  // With the world, validation.enabled gives the stage.
  scenario::ScenarioConfig w = Paper(true);
  w.validation.enabled = true;
  CellSimulation with(w, 7, nullptr);
  EXPECT_NE(with.validation(), nullptr);
}

}  // namespace
}  // namespace safecell::sim
