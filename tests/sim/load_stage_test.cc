// sim/load_stage.h, stage 3 on the paper cell: a load at rest does not
// move and none is carried; the leader's s_r crossing an action's
// mid-dwell picks a load up or puts it down, in path order, never while
// avoiding (the action waits for the path); a carried load is the rigid fit
// of the grasp points to the tool points (a rigid motion of the tools moves
// it exactly so, a deformed one in the least-squares sense); and over the
// first carry of the paper cell (CellSimulation, the whole tick) the grasp
// points stay on the tools on every carried tick and the load put down at
// DS stays there.
#include "sim/load_stage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "scenario/scenario.h"
#include "sim/cell_builder.h"
#include "sim/cell_model.h"
#include "sim/cell_simulation.h"
#include "sim/kinematics_stage.h"
#include "tests/recording_sink.h"
#include "tests/test_util.h"

namespace safecell::sim {
namespace {

using control::EventKind;

class LoadStageTest : public ::testing::Test {
 protected:
  LoadStageTest() : model(BuildCellModel(scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml")))) {
    kinematics = std::make_unique<KinematicsStage>(*model);
    SolveStartConfigurations(*model, kinematics.get());
    x0 = kinematics->output().x;  // every tool at its grasp on load1 (IK)
  }
  // The tool points of x moved by the rigid X (orientations untouched: the fit reads positions only).
  Eigen::VectorXd Moved(const Eigen::Isometry3d& X) const {
    Eigen::VectorXd x = x0;
    for (int i = 0; i < model->num_workers; ++i) x.segment<3>(6 * i) = X * x0.segment<3>(6 * i);
    return x;
  }
  std::unique_ptr<CellModel> model;
  std::unique_ptr<KinematicsStage> kinematics;
  Eigen::VectorXd x0;
  testing::RecordingSink events;
};

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::max((a.translation() - b.translation()).norm(), (a.linear() - b.linear()).norm());
}

TEST_F(LoadStageTest, TheScheduleIsEachGraspAndReleaseAtItsWaypointsMidDwell) {
  const auto& a = model->load_actions;
  ASSERT_EQ(a.size(), 4u);
  // paper.yaml: grasp load1 at ps1 (waypoint 0), release at ds (4), grasp load2 at ps2 (8), stack at ds (12).
  const int wp[4] = {0, 4, 8, 12};
  const int load[4] = {0, 0, 1, 1};
  const bool grasp[4] = {true, false, true, false};
  const char* support[4] = {"ps1", "ds", "ps2", "ds"};
  for (size_t k = 0; k < 4; ++k) {
    const auto& w = model->config.waypoints[static_cast<size_t>(wp[k])];
    EXPECT_NEAR(a[k].s, model->path->ArrivalS(wp[k]) + 0.5 * w.dwell, 1e-12) << k;
    EXPECT_EQ(a[k].load, load[k]) << k;
    EXPECT_EQ(a[k].grasp, grasp[k]) << k;
    EXPECT_EQ(a[k].support, support[k]) << k;
  }
  EXPECT_NEAR(a[0].s, 1.0, 1e-12);  // the first dwell: 2 s from s = 0
}

TEST_F(LoadStageTest, ALoadAtRestDoesNotMoveAndNoneIsCarried) {
  LoadStage loads(*model);
  ASSERT_EQ(loads.X_W_loads().size(), 2u);
  EXPECT_EQ(loads.attached_load(), -1);
  // The tools wander (0.3 m, 0.4 rad) before the first grasp's s: nothing follows them.
  for (int k = 0; k < 500; ++k) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(0.3, -0.2, 0.1) * std::sin(0.01 * k);
    X.linear() = Eigen::AngleAxisd(0.4 * std::sin(0.02 * k), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    loads.Run(k * model->dt, {0.999 * k / 500.0, false}, Moved(X), &events);
    ASSERT_EQ(loads.attached_load(), -1);
    for (size_t l = 0; l < 2; ++l) ASSERT_TRUE(loads.X_W_loads()[l].isApprox(model->X_W_loads0[l], 0.0)) << k;
  }
  EXPECT_TRUE(events.events.empty());
}

// s_r swept over the whole path at rate 1: each action at the first tick
// with s_r >= its s, in path order, and the carried load in between.
TEST_F(LoadStageTest, GraspsAndReleasesHappenAtTheirSInPathOrder) {
  LoadStage loads(*model);
  const double dt = model->dt, s_f = model->path->final_s();
  std::vector<int> carried;
  for (long k = 0; k * dt <= s_f + dt; ++k) {
    loads.Run(k * dt, {k * dt, false}, x0, &events);
    carried.push_back(loads.attached_load());
  }
  const auto& a = model->load_actions;
  ASSERT_EQ(events.events.size(), a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    const auto& e = events.events[i];
    EXPECT_EQ(e.kind, a[i].grasp ? EventKind::kGrasp : EventKind::kRelease) << i;
    // t = k dt = s_r: the first tick at or past s (one tick of rounding either side of an exact multiple).
    EXPECT_GE(e.t, a[i].s - 1e-9) << i;
    EXPECT_LT(e.t, a[i].s + dt + 1e-9) << i;
    const std::string& name = model->config.loads[static_cast<size_t>(a[i].load)].name;
    EXPECT_EQ(e.detail.rfind(name + (a[i].grasp ? " picked up" : " put down"), 0), 0u) << e.detail;
  }
  // Carried: load1 from its grasp to its release, load2 from its grasp to its release.
  for (size_t k = 0; k < carried.size(); ++k) {
    const double s = k * dt;
    const int expected = s >= a[0].s - 1e-9 && s < a[1].s - 1e-9 ? 0 : s >= a[2].s - 1e-9 && s < a[3].s - 1e-9 ? 1 : -1;
    if (std::abs(s - a[0].s) < 2e-9 || std::abs(s - a[1].s) < 2e-9 || std::abs(s - a[2].s) < 2e-9 ||
        std::abs(s - a[3].s) < 2e-9) {
      continue;  // s on an action's s to rounding: either side is right
    }
    ASSERT_EQ(carried[k], expected) << "s = " << s;
  }
}

// While avoiding (the leader off its path) no action happens even past its
// s; the first tick back on the path does it, and a jump over several
// actions does them all in one tick, in order.
TEST_F(LoadStageTest, NoGraspOrReleaseWhileAvoidingAndSkippedActionsInOrder) {
  LoadStage loads(*model);
  const auto& a = model->load_actions;
  loads.Run(0.0, {a[0].s - 0.1, false}, x0, &events);
  for (int k = 1; k <= 100; ++k) {
    loads.Run(k * 1e-3, {a[0].s + 0.3, true}, x0, &events);  // past the grasp, avoiding
    ASSERT_EQ(loads.attached_load(), -1);
  }
  EXPECT_TRUE(events.events.empty());
  loads.Run(0.101, {a[0].s + 0.3, false}, x0, &events);  // back on the path
  ASSERT_EQ(events.events.size(), 1u);
  EXPECT_EQ(events.events[0].kind, EventKind::kGrasp);
  EXPECT_NE(events.events[0].detail.find("s_r = 1.300 s"), std::string::npos) << events.events[0].detail;
  EXPECT_EQ(loads.attached_load(), 0);
  // Past load1's release and load2's grasp at once: both, in that order.
  loads.Run(0.102, {a[2].s + 0.01, false}, x0, &events);
  ASSERT_EQ(events.events.size(), 3u);
  EXPECT_EQ(events.events[1].kind, EventKind::kRelease);
  EXPECT_EQ(events.events[1].detail.rfind("load1 put down", 0), 0u);
  EXPECT_EQ(events.events[2].kind, EventKind::kGrasp);
  EXPECT_EQ(events.events[2].detail.rfind("load2 picked up", 0), 0u);
  EXPECT_EQ(loads.attached_load(), 1);
  // s_r going back does not undo anything.
  loads.Run(0.103, {0.0, false}, x0, &events);
  EXPECT_EQ(events.events.size(), 3u);
  EXPECT_EQ(loads.attached_load(), 1);
}

// Tools moved as one rigid body X: the fit of the grasp points is X times
// the fit at the grasp, so the load is X times where it was picked up
// (Umeyama's SVD on coordinates of a few metres: rounding at 1e-14, the
// bound 1e-10). Put down, it stays while the tools go on.
TEST_F(LoadStageTest, ACarriedLoadMovesRigidlyWithTheToolsAndStaysWhereItIsPutDown) {
  LoadStage loads(*model);
  const auto& a = model->load_actions;
  loads.Run(0.0, {a[0].s, false}, x0, &events);
  ASSERT_EQ(loads.attached_load(), 0);
  const Eigen::Isometry3d X_W_load0 = model->X_W_loads0[0];
  EXPECT_LT(PoseError(loads.X_W_loads()[0], X_W_load0), 1e-12);  // picked up where it lay
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int k = 1; k <= 200; ++k) {
    const double u = k / 200.0;
    X.translation() = Eigen::Vector3d(6.0 * u, -1.8 * u, 0.25 * std::sin(3.0 * u));
    X.linear() = (Eigen::AngleAxisd(0.5 * u, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.1 * u, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    // X is applied about the world origin: the load swings with it.
    loads.Run(k * 1e-3, {a[0].s + 0.001 * k, false}, Moved(X), &events);
    ASSERT_LT(PoseError(loads.X_W_loads()[0], X * X_W_load0), 1e-10) << "tick " << k;
    ASSERT_TRUE(loads.X_W_loads()[1].isApprox(model->X_W_loads0[1], 0.0));  // the other one rests
  }
  const Eigen::Isometry3d put_down = loads.X_W_loads()[0];
  loads.Run(0.201, {a[1].s, false}, Moved(X), &events);
  EXPECT_EQ(loads.attached_load(), -1);
  EXPECT_TRUE(loads.X_W_loads()[0].isApprox(put_down, 0.0));  // released where the tools left it
  for (int k = 0; k < 50; ++k) {
    X.translation().x() -= 0.01;
    loads.Run(0.202 + k * 1e-3, {a[1].s + 0.001 * k, false}, Moved(X), &events);
    ASSERT_TRUE(loads.X_W_loads()[0].isApprox(put_down, 0.0)) << k;
  }
}

// The start's IK puts each tool on its grasp point of load1 as it lies:
// what the fit at the grasp starts from.
TEST_F(LoadStageTest, TheStartPutsEveryToolOnItsGraspPoint) {
  for (int i = 0; i < model->num_workers; ++i) {
    const Eigen::Vector3d g = model->X_W_loads0[0] * model->grasp_points_L.col(i);
    EXPECT_LT((g - x0.segment<3>(6 * i)).norm(), 1e-6) << "tool " << i;
  }
}

// Tools that do not keep the formation: each moved off by up to 2.1 mm. The
// fit (the least-squares rigid transform) keeps the grasp points' centroid
// on the tools' centroid, and each grasp point within the offsets' size of
// its tool.
TEST_F(LoadStageTest, ADeformedFormationIsFittedInTheLeastSquaresSense) {
  LoadStage loads(*model);
  loads.Run(0.0, {model->load_actions[0].s, false}, x0, &events);
  Eigen::VectorXd x = x0;
  const Eigen::Vector3d d[3] = {{0.002, 0.0, 0.0}, {0.0, -0.0015, 0.001}, {-0.001, 0.0005, -0.0015}};
  for (int i = 0; i < 3; ++i) x.segment<3>(6 * i) += d[i];
  loads.Run(1e-3, {model->load_actions[0].s + 1e-3, false}, x, &events);
  const Eigen::Isometry3d& X = loads.X_W_loads()[0];
  Eigen::Vector3d c_fit = Eigen::Vector3d::Zero(), c_tool = Eigen::Vector3d::Zero();
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d g = X * model->grasp_points_L.col(i), p = x.segment<3>(6 * i);
    c_fit += g / 3.0;
    c_tool += p / 3.0;
    worst = std::max(worst, (g - p).norm());
  }
  // Exact for the fit; the load carries the grasp's IK residual (< 1e-6 m, above) with it.
  EXPECT_LT((c_fit - c_tool).norm(), 2e-6);
  // The load where it was (the tools' offsets as residuals) is one rigid
  // candidate: the fit's sum of squares is at most theirs, so no residual
  // exceeds their root sum of squares.
  EXPECT_LT(worst, std::sqrt(d[0].squaredNorm() + d[1].squaredNorm() + d[2].squaredNorm()) + 2e-6);
  EXPECT_GT(worst, 1e-4);                // and the tools are not all on the fitted points
}

// The paper cell, ideal perception, from the start to 1 s after load1 is
// put down at DS: on every carried tick each grasp point is within the
// formation's deformation of its tool. The relative part of the task error
// sigma_2 bounds how far the tools are from a rigid copy of their start
// (|x_j - x_i| error <= |sigma - sigma_r|); the start hold keeps that under
// 5 mm (start_hold_test), so 5 mm bounds every grasp point's distance.
// Put down, load1 stays where it is until the run ends; load2 never moves.
TEST(LoadStageRun, TheFirstCarryKeepsTheGraspPointsOnTheToolsAndTheLoadStaysPutDown) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  c.perception.mode = scenario::PerceptionMode::kIdeal;
  c.world_enabled = false;
  c.validation.enabled = false;
  testing::RecordingSink events;
  CellSimulation sim(c, c.seed, &events);
  const auto& a = sim.model().load_actions;
  double worst = 0.0, worst_task = 0.0;
  long carried = 0;
  double released_at = -1.0;
  Eigen::Isometry3d put_down = Eigen::Isometry3d::Identity();
  for (long k = 0; k < std::lround(40.0 / sim.dt()); ++k) {
    sim.Evaluate();
    const LoadStage& loads = sim.loads();
    ASSERT_TRUE(loads.X_W_loads()[1].isApprox(sim.model().X_W_loads0[1], 0.0)) << "t = " << sim.time();
    if (loads.attached_load() == 0) {
      ++carried;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d g = loads.X_W_loads()[0] * sim.model().grasp_points_L.col(i);
        worst = std::max(worst, (g - sim.x().segment<3>(6 * i)).norm());
      }
      worst_task = std::max(worst_task, sim.TaskError());
    } else if (carried == 0) {
      ASSERT_TRUE(loads.X_W_loads()[0].isApprox(sim.model().X_W_loads0[0], 0.0)) << "t = " << sim.time();
    } else if (released_at < 0.0) {
      released_at = sim.time();
      put_down = loads.X_W_loads()[0];
    } else if (released_at >= 0.0) {
      ASSERT_TRUE(loads.X_W_loads()[0].isApprox(put_down, 0.0)) << "t = " << sim.time();
      if (sim.time() > released_at + 1.0) break;
    }
    sim.Advance();
  }
  std::printf("  carried %ld ticks, released at %.3f s; grasp point to tool <= %.2e m (task error <= %.2e m)\n",
              carried, released_at, worst, worst_task);
  ASSERT_GT(released_at, 0.0) << "load1 was never put down";
  EXPECT_GT(carried, std::lround((a[1].s - a[0].s) / sim.dt()) - 1);  // at least the nominal carry, delays add
  EXPECT_LT(worst, 5e-3);
  EXPECT_EQ(events.Count(EventKind::kGrasp), 1);
  EXPECT_EQ(events.Count(EventKind::kRelease), 1);
  // Put down on DS: its frame at DS's waypoint (the top face at 0.85 m) within the formation's error.
  const Eigen::Vector3d ds = c.waypoints[4].position;
  EXPECT_LT((put_down.translation() - ds).norm(), 5e-3);
}

}  // namespace
}  // namespace safecell::sim
