// Stage 8 on hand-made scenes of the paper cell: a link driven into a body
// part gives a negative clearance and an SSM violation the leader does not
// believe; a body without a finite pose gives "clearance unknown", counted,
// never a distance, and the verdict cannot pass.
#include "sim/validation_stage.h"

#include <gtest/gtest.h>

#include <set>

#include <cmath>
#include <cstdio>
#include <limits>

#include "sim/cell_builder.h"
#include "sim/kinematics_stage.h"
#include "sim/world_stage.h"
#include "tests/test_util.h"
#include "twin/human_avatar.h"
#include "validation/verdict.h"

namespace safecell::sim {
namespace {

class ValidationStageTest : public ::testing::Test {
 protected:
  ValidationStageTest() { Build("ideal", 1); }
  void Build(const std::string& perception, long check_every) {
    scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
    c.perception.mode = *scenario::ParsePerceptionMode(perception);
    model = BuildCellModel(c);
    kinematics = std::make_unique<KinematicsStage>(*model);
    robots = SolveStartConfigurations(*model, kinematics.get());
    std::vector<std::string> names;
    for (const auto& w : c.workers) names.push_back(w.name);
    world = std::make_unique<twin::CellWorld>(*model->robot, names, MakeWorldSpec(*model));
    for (int i = 0; i < model->num_workers; ++i) world->SetRobotLinkPoses(i, kinematics->EvalLinkPoses(i));
    validation = std::make_unique<ValidationStage>(*model, *world, check_every);
  }

  // The operator standing with her chest at (x, y).
  void StandAt(double x, double y) {
    twin::OperatorScriptConfig script;
    script.start = Eigen::Vector2d(x, y);
    script.chest_height = 1.31;
    script.actions.push_back({twin::OperatorAction::Kind::kPause, {}, 1.0, 100.0, "stand"});
    const twin::HumanAvatar avatar(script, 1.75);
    world->SetHumanPose(avatar.Pose(0.0));
  }

  void Run(long tick) { Run(tick, {control::OperatorEstimate{}}, {}); }
  void Run(long tick, const std::vector<control::OperatorEstimate>& estimates, const std::vector<PersonBelief>& persons,
           control::SafetyMode mode = control::SafetyMode::kNominal) {
    Clock clock;
    clock.tick = tick;
    clock.dt = model->dt;
    control::SafetyStatus leader;  // the leader believes the person safe
    leader.mode = mode;
    leader.believes_safe = true;
    validation->Run(clock, -1, estimates, persons, leader, 3.5, nullptr);
  }

  std::unique_ptr<CellModel> model;
  std::unique_ptr<KinematicsStage> kinematics;
  std::vector<RobotState> robots;
  std::unique_ptr<twin::CellWorld> world;
  std::unique_ptr<ValidationStage> validation;
};

// With the watchers, an estimate farther from her chest than Z_d is set
// against the true SSM margin of its tick (queried even where the bound
// would skip it): covered far from the robots, uncovered beside one.
TEST_F(ValidationStageTest, AnEstimateFartherThanZdIsQueriedAndSetAgainstTheTrueMargin) {
  Build("watchers", 1000000);  // no forced query from the log's period
  control::OperatorEstimate est;
  est.valid = true;
  est.position_cov = Eigen::Matrix3d::Identity() * 1e-4;  // 3 sigma = 3 sqrt(3e-4) = 5.2 cm, under the 0.1 m floor
  twin::OperatorState truth;
  auto tick = [&](long k, const Eigen::Vector2d& chest, double error, bool on_script = true) {
    StandAt(chest.x(), chest.y());
    truth.p_WC = Eigen::Vector3d(chest.x(), chest.y(), 1.31);
    est.p_WO = truth.p_WC + Eigen::Vector3d(error, 0.0, 0.0);
    Run(k, {est}, {{&est, &truth, on_script}});
    return validation->output();
  };
  const Eigen::Vector2d far(6.0, 5.0);
  const Eigen::Vector2d base = robots[0].q.head<2>();
  const Eigen::Vector2d near(base.x() + 0.9, base.y());
  // The first tick is always queried; beside wo1 it sets minima that the far ticks cannot lower.
  ValidationOutput o = tick(0, near, 0.0);
  ASSERT_TRUE(o.checked);
  EXPECT_NEAR(o.z_d, 0.1, 1e-12);
  tick(1, far, 0.0);
  o = tick(2, far, 0.05);  // within Z_d
  EXPECT_EQ(o.over_z_d, 0);
  o = tick(3, far, 0.5);  // 0.5 m off: queried, and the margin (metres) covers it
  EXPECT_TRUE(o.checked);
  EXPECT_EQ(o.over_z_d, 1);
  EXPECT_EQ(validation->totals().over_z_d, 1);
  EXPECT_EQ(validation->totals().over_z_d_uncovered, 0);
  // Beside wo1's base, standing still: nothing moves, nothing to hide.
  o = tick(4, near, 0.5);
  EXPECT_TRUE(o.checked);
  EXPECT_EQ(validation->totals().over_z_d_uncovered, 0);
  // ... and with wo1 moving towards her at 1 m/s (1 mm in the 1 ms tick): a
  // margin under 0.5 m, so the same error is uncovered.
  std::vector<Eigen::Isometry3d> X = kinematics->EvalLinkPoses(0);
  for (auto& x : X) x.translation().x() += 1e-3;
  world->SetRobotLinkPoses(0, X);
  o = tick(5, near, 0.5);
  double least = std::numeric_limits<double>::infinity();
  for (const MoverSsm& m : o.movers) {
    if (m.moving) least = std::min(least, m.margin);
  }
  ASSERT_LT(least, 0.5);
  EXPECT_EQ(validation->totals().over_z_d, 3);
  EXPECT_EQ(validation->totals().over_z_d_uncovered, 1);
  EXPECT_NEAR(validation->totals().over_z_d_worst_excess, 0.5 - least, 1e-12);
  EXPECT_EQ(validation->totals().over_z_d_on_script, 3);
  // After her script's time (a walk's stand at its exit): counted over Z_d, not on her script.
  tick(6, far, 0.5, /*on_script=*/false);
  EXPECT_EQ(validation->totals().over_z_d, 4);
  EXPECT_EQ(validation->totals().over_z_d_on_script, 3);
  // Ideal perception: Z_d is the stated constant and never judged against an error.
  Build("ideal", 1000000);
  tick(0, far, 0.0);
  tick(1, far, 0.5);
  EXPECT_EQ(validation->totals().over_z_d, 0);
}

// A committed stop (the shield's failsafe) is judged by the sensing it was
// committed with: her covariance growing while the robots brake (a track
// born again from one view: trace 9e-4 -> 0.19 m^2 within the 0.1 s ramp,
// her error unchanged) does not widen the Z_d their braking is judged with;
// once the stop is over, and at the next commit, the current Z_d counts.
TEST_F(ValidationStageTest, ACommittedStopIsJudgedByTheZdItWasCommittedWith) {
  Build("watchers", 1);
  const double k = model->config.validation.ssm.uncertainty_sigmas;
  const double floor = model->config.validation.ssm.position_uncertainty;
  StandAt(6.0, 5.0);
  twin::OperatorState truth;
  truth.p_WC = Eigen::Vector3d(6.0, 5.0, 1.31);
  control::OperatorEstimate est;
  est.valid = true;
  est.p_WO = truth.p_WC;
  const Eigen::Matrix3d tight = Eigen::Matrix3d::Identity() * 3e-4, wide = Eigen::Matrix3d::Identity() * (0.19 / 3.0);
  const double z_tight = std::max(floor, k * std::sqrt(tight.trace())), z_wide = std::max(floor, k * std::sqrt(wide.trace()));
  ASSERT_GT(z_wide, 5.0 * z_tight);
  using control::SafetyMode;
  auto tick = [&](long n, const Eigen::Matrix3d& cov, SafetyMode mode) {
    est.position_cov = cov;
    Run(n, {est}, {{&est, &truth}}, mode);
    return validation->output().z_d;
  };
  EXPECT_NEAR(tick(0, tight, SafetyMode::kScaling), z_tight, 1e-12);
  EXPECT_NEAR(tick(1, tight, SafetyMode::kFailsafe), z_tight, 1e-12);  // committed with this Z_d
  EXPECT_NEAR(tick(2, wide, SafetyMode::kFailsafe), z_tight, 1e-12);   // her track reborn while they brake
  EXPECT_NEAR(tick(3, wide, SafetyMode::kFailsafe), z_tight, 1e-12);
  EXPECT_NEAR(tick(4, wide, SafetyMode::kStandstill), z_wide, 1e-12);  // the stop is over: the current one
  EXPECT_NEAR(tick(5, wide, SafetyMode::kFailsafe), z_wide, 1e-12);    // a new commit takes the Z_d of its own tick
  EXPECT_NEAR(tick(6, tight, SafetyMode::kFailsafe), z_tight, 1e-12);  // and never more than the current
}

TEST_F(ValidationStageTest, AFarPersonHasAPositiveClearanceAndNoViolation) {
  StandAt(6.0, 5.0);
  Run(0);
  const ValidationOutput& o = validation->output();
  ASSERT_TRUE(o.known);
  EXPECT_GT(o.human_clearance, 3.0);
  EXPECT_FALSE(o.violation);
  EXPECT_EQ(validation->totals().unknown_ticks, 0);
}

TEST_F(ValidationStageTest, ALinkDrivenIntoTheBodyIsANegativeClearanceAViolationAndAFalseBelief) {
  // wo1's base at its start; the person first 1 m away, then (one tick
  // later) walked into it: the base moves towards her between the ticks.
  const Eigen::Vector2d base = robots[0].q.head<2>();
  StandAt(base.x() + 0.9, base.y());
  Run(0);
  ASSERT_TRUE(validation->output().known);
  // Drive wo1 into her: every link moved by the gap plus 1 cm along the
  // direction that closes it, within one 1 ms tick (a 1 cm overlap).
  const twin::SignedDistancePair before = validation->output().clearance.robot_human[0];
  ASSERT_GT(before.distance, 0.0);
  ASSERT_TRUE(before.nhat_well_defined);
  const double step = before.distance + 0.01;
  std::vector<Eigen::Isometry3d> X = kinematics->EvalLinkPoses(0);
  for (auto& x : X) x.translation() -= step * before.nhat_BA_W;
  world->SetRobotLinkPoses(0, X);
  Run(1);
  const ValidationOutput& o = validation->output();
  ASSERT_TRUE(o.known);
  EXPECT_LT(o.human_clearance, 0.0);
  EXPECT_LT(o.clearance.robot_human[0].distance, 0.0);
  EXPECT_TRUE(o.violation);
  EXPECT_TRUE(o.belief_vs_truth);  // the leader is nominal: it believes her safe
  ASSERT_GE(o.worst, 0);
  EXPECT_EQ(o.movers[static_cast<size_t>(o.worst)].name, "wo1");
  // The witness point approaches her (step / dt = several 100 m/s along the
  // old direction; the overlap's direction may differ from the gap's, so
  // only the sign and "far from standstill" are asserted).
  EXPECT_GT(o.movers[static_cast<size_t>(o.worst)].v_r_toward, 1.0);
  EXPECT_EQ(validation->totals().violations, 1);
  EXPECT_EQ(validation->totals().belief_events, 1);
  EXPECT_LT(validation->totals().human.value, 0.0);

  // The verdict fails on what this stage measured alone (no contact is
  // given to it): the clearance under the threshold, the SSM violation and
  // the leader's belief, each criterion by itself.
  validation::VerdictInputs in;
  in.critical_contacts = 0;
  in.standing_contacts = 0;
  in.furniture_contacts = 0;
  in.min_human_clearance = validation->totals().human_moving.value;
  in.ssm_violations = validation->totals().violations;
  in.belief_events = validation->totals().belief_events;
  in.unknown_clearance_ticks = 0;
  in.checked_ticks = 2;
  in.perception_over_z_d = 0;
  in.task_completed = true;
  const validation::Verdict v = validation::Judge(in);
  EXPECT_FALSE(v.pass);
  std::set<std::string> failed;
  for (const auto& c : v.criteria) {
    if (c.judged && c.pass == false) failed.insert(c.name.substr(0, 20));
  }
  EXPECT_EQ(failed.size(), 3u);
  for (const char* name : {"minimum human cleara", "ISO/TS 15066 separat", "belief vs truth (the"}) {
    EXPECT_EQ(failed.count(name), 1u) << name;
  }
}

TEST_F(ValidationStageTest, ANonFinitePoseIsClearanceUnknownNeverADistance) {
  StandAt(6.0, 5.0);
  twin::HumanPose pose;
  for (auto& X : pose) {
    X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(6.0, 5.0, std::numeric_limits<double>::quiet_NaN());
  }
  world->SetHumanPose(pose);
  Run(0);
  const ValidationOutput& o = validation->output();
  EXPECT_FALSE(o.known);
  EXPECT_TRUE(std::isnan(o.human_clearance));
  EXPECT_EQ(o.worst, -1);
  EXPECT_FALSE(o.clearance.human.valid);
  EXPECT_EQ(validation->totals().unknown_ticks, 1);
  EXPECT_FALSE(validation->totals().human.known());

  // The verdict cannot pass with an unknown tick, even if all else is fine.
  validation::VerdictInputs in;
  in.critical_contacts = 0;
  in.furniture_contacts = 0;
  in.min_human_clearance = std::nullopt;
  in.ssm_violations = 0;
  in.belief_events = 0;
  in.unknown_clearance_ticks = validation->totals().unknown_ticks;
  in.checked_ticks = validation->totals().ticks_checked;
  in.perception_over_z_d = 0;
  in.task_completed = true;
  const validation::Verdict v = validation::Judge(in);
  EXPECT_FALSE(v.pass);
  bool unknown_failed = false;
  for (const auto& c : v.criteria) {
    if (c.name.find("clearance known") != std::string::npos) unknown_failed = c.pass.has_value() && !*c.pass;
  }
  EXPECT_TRUE(unknown_failed);
}

}  // namespace
}  // namespace safecell::sim

namespace safecell::sim {
namespace {

// Her reachable occupancy (control/human_reach.h) in the SSM: a foot
// swinging at 5 m/s while her body stands is held to its leg's reach from the
// hip; her whole body running at a moving robot is a violation.
class ReachTest : public ValidationStageTest {
 protected:
  // She stands `gap` m beyond wo1's base (+x), her right foot kicked 0.35 m
  // toward it; wo1's links move `v_r` m/s toward her and, one 1 ms tick
  // later, her foot has moved `v_foot` m/s and her whole body `v_body` m/s
  // toward the base. Returns wo1's SSM entry at the second tick.
  MoverSsm Approach(double gap, double v_r, double v_foot, double v_body) {
    const Eigen::Vector2d base = robots[0].q.head<2>();
    twin::OperatorScriptConfig script;
    script.start = Eigen::Vector2d(base.x() + gap, base.y());
    script.chest_height = 1.31;
    script.actions.push_back({twin::OperatorAction::Kind::kPause, {}, 1.0, 100.0, "stand"});
    const twin::HumanAvatar avatar(script, 1.75);
    twin::HumanPose pose = avatar.Pose(0.0);
    const Eigen::Vector3d toward(-1.0, 0.0, 0.0);
    const auto foot = static_cast<size_t>(twin::HumanPart::kFootR);
    pose[foot].translation() += 0.35 * toward;
    world->SetHumanPose(pose);
    Run(0);
    const double dt = model->dt;
    for (auto& X : pose) X.translation() += v_body * dt * toward;
    pose[foot].translation() += (v_foot - v_body) * dt * toward;
    world->SetHumanPose(pose);
    std::vector<Eigen::Isometry3d> X = kinematics->EvalLinkPoses(0);
    for (auto& x : X) x.translation() -= v_r * dt * toward;
    world->SetRobotLinkPoses(0, X);
    Run(1);
    const ValidationOutput& o = validation->output();
    EXPECT_TRUE(o.known);
    for (const MoverSsm& m : o.movers) {
      if (m.name == "wo1") return m;
    }
    ADD_FAILURE() << "no entry for wo1";
    return {};
  }
};

TEST_F(ReachTest, AFootsSwingAloneIsHeldToTheLegsReach) {
  const MoverSsm m = Approach(2.6, 0.3, 5.0, 0.0);
  const std::string part = world->bodies()[static_cast<size_t>(m.pair.body_b)].name;
  ASSERT_EQ(part, "foot_r") << "the foot must be the nearest part";
  EXPECT_TRUE(m.moving);
  EXPECT_NEAR(m.v_r_toward, 0.3, 0.02);
  EXPECT_NEAR(m.v_limb_toward, 5.0, 0.05);     // measured: the foot toward the base
  EXPECT_NEAR(m.v_h_toward, 0.0, 1e-9);        // her body stands
  EXPECT_DOUBLE_EQ(m.terms.v_h, 1.6);          // ISO 13855's walking speed beyond 0.5 m
  // The leg reaches at most thigh + shank + ankle + foot = 0.682 x 1.75 m from the hip.
  EXPECT_GT(m.limb_room, 0.0);
  EXPECT_LT(m.limb_room, 0.682 * 1.75);
  const double T = m.terms.T_s + model->config.validation.ssm.reaction_time;
  EXPECT_NEAR(m.terms.S_h, std::min(5.0 * T, 1.6 * T + m.limb_room), 1e-3);
  EXPECT_LT(m.terms.S_h, 5.0 * T) << "held to the leg's reach";
  // The foot's speed held over the whole stopping time (the old model)
  // would call this a violation; her body's motion and reach cannot.
  const validation::SsmTerms old =
      validation::ProtectiveSeparation(model->config.validation.ssm, 5.0, m.v_r_toward, m.terms.Z_d);
  std::printf("foot %.3f m from wo1: S_p %.3f m (S_h %.3f, limb room %.3f); a foot speed held over T: S_p %.3f m\n",
              m.pair.distance, m.terms.S_p, m.terms.S_h, m.limb_room, old.S_p);
  EXPECT_LT(m.pair.distance, old.S_p) << "the case must be one the old model failed";
  EXPECT_GT(m.margin, 0.0);
  EXPECT_FALSE(validation->output().violation);
}

TEST_F(ReachTest, HerWholeBodyRunningAtAMovingRobotIsAViolation) {
  const MoverSsm m = Approach(2.0, 0.3, 3.0, 3.0);  // her foot about 1.1 m from the base
  EXPECT_NEAR(m.v_h_toward, 3.0, 0.05);
  EXPECT_NEAR(m.terms.v_h, 3.0, 0.05);  // faster than ISO 13855's figure: the measured speed counts
  EXPECT_LT(m.margin, 0.0);
  EXPECT_TRUE(validation->output().violation);
}

TEST_F(ReachTest, ARobotAtStandstillIsNoViolationWhateverSheDoes) {
  const MoverSsm m = Approach(1.0, 0.0, 3.0, 3.0);
  EXPECT_FALSE(m.moving);
  EXPECT_FALSE(validation->output().violation);
}

}  // namespace
}  // namespace safecell::sim
