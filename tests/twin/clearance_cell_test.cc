// The whole cell's clearance (CellClearanceQuery) on the real meshes, with
// both backends: a hand beside the base and driven into it, two persons each
// with their own clearance, a load's and a station's clearance, the load
// resting on its station (in a forked child: it must never abort), and FCL
// and Bullet agreeing on the cell's meshes over seeded operator poses.

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "tests/twin/clearance_conformance.h"
#include "tests/twin/two_robot_cell.h"
#include "twin/cell_clearance.h"
#include "twin/human_avatar.h"
#include "twin/mesh_io.h"

namespace safecell::twin::conformance {
namespace {

// ---- The cell: both backends on the real meshes ----

class CellClearanceTest : public ::testing::Test, protected testing::TwoRobotCell {
 protected:
  CellClearanceTest() { world->SetHumanPose(far); }
  std::string Pair(const CellClearanceQuery& c, const SignedDistancePair& r) const {
    return c.BodyName(r.body_a) + " / " + c.BodyName(r.body_b);
  }
  // How far p_W is from the surface of world body `id` (its nearest part).
  double SurfaceDistance(int id, const Vector3d& p_W) const {
    const WorldBody& b = world->bodies()[static_cast<size_t>(id)];
    const Vector3d p_B = b.X_WB.inverse() * p_W;
    double d = kInf;
    for (const TriangleMesh& part : b.mesh.parts) d = std::min(d, std::abs(HullSdf(part, p_B)));
    return d;
  }

};

// The hand (a box, half extents 0.045 x 0.015 x 0.0945 m below its frame)
// beside the AGV's side face at x = 0.45 m: 1 cm apart, then 1 cm in. The
// meshes' float coordinates (~1e-7 m) bound the error.
TEST_F(CellClearanceTest, AHandBesideTheBaseAndDrivenIntoIt) {
  for (ClearanceBackend backend : {ClearanceBackend::kFcl, ClearanceBackend::kBullet}) {
    CellClearanceQuery cell(*world, backend);
    EXPECT_EQ(cell.num_robots(), 2);
    EXPECT_EQ(cell.num_loads(), 1);
    EXPECT_EQ(cell.query().num_bodies(), static_cast<int>(world->bodies().size()) - 1) << "all but the floor";
    for (double gap : {0.01, -0.01}) {
      world->SetHumanPose(Only(HumanPart::kHandR, Translation(0.45 + 0.045 + gap, 0.0, 0.31 + 0.0945)));
      cell.Update();
      const CellClearance c = cell.Compute();
      ASSERT_TRUE(c.all_valid()) << ToString(backend);
      ASSERT_EQ(c.robot_human.size(), 2u);
      const SignedDistancePair& r = c.robot_human[0];
      EXPECT_NEAR(r.distance, gap, 1e-6) << ToString(backend) << " " << Pair(cell, r);
      EXPECT_EQ(Pair(cell, r), "wo1/base_link / hand_r") << ToString(backend);
      EXPECT_NEAR(r.nhat_BA_W.x(), -1.0, 1e-6) << "from the hand towards the base";
      EXPECT_EQ(Pair(cell, c.human), Pair(cell, r));
      EXPECT_GT(c.robot_human[1].distance, 5.0);
      EXPECT_GT(c.load_human[0].distance, 5.0);
    }
  }
}

// Two persons (the second one 1.85 m tall, in the yellow vest): each
// robot's clearance per person, and the least of them; the parts carry the
// persons' names; Bullet reports no contact between the two persons.
TEST_F(CellClearanceTest, TwoPersonsEachHaveTheirOwnClearanceAndTheLeastIsTheRobots) {
  WorldSpec two = spec;
  two.persons = {{"ana", 1.75, Vest::kOrange}, {"ben", 1.85, Vest::kYellow}};
  CellWorld w2(model, {"wo1", "wo2"}, two);
  ASSERT_EQ(w2.num_persons(), 2);
  auto pose_robots = [&](CellWorld* w) {
    auto ws = model.MakeWorkspace();
    std::vector<Eigen::Isometry3d> X;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
    model.CalcLinkPoses(q, ws.get(), &X);
    w->SetRobotLinkPoses(0, X);
    q(0) = -6.0;
    model.CalcLinkPoses(q, ws.get(), &X);
    w->SetRobotLinkPoses(1, X);
  };
  pose_robots(&w2);
  for (ClearanceBackend backend : {ClearanceBackend::kFcl, ClearanceBackend::kBullet}) {
    CellClearanceQuery cell(w2, backend);
    ASSERT_EQ(cell.num_persons(), 2);
    // Ana's hand 3 cm from wo1's chassis, Ben's hand 2 cm from wo2's; then
    // both hands at each other (a person-person overlap is no contact kind).
    w2.SetHumanPose(0, Only(HumanPart::kHandR, Translation(0.45 + 0.045 + 0.03, 0.0, 0.31 + 0.0945)));
    const double k = 1.85 / 1.75;  // Ben's parts are scaled to his stature
    w2.SetHumanPose(1, Only(HumanPart::kHandR, Translation(-6.0 + 0.45 + 0.045 * k + 0.02, 0.0, 0.31 + 0.0945 * k)));
    cell.Update();
    const CellClearance c = cell.Compute();
    ASSERT_TRUE(c.all_valid()) << ToString(backend);
    ASSERT_EQ(c.robot_person.size(), 2u);
    ASSERT_EQ(c.robot_person[0].size(), 2u);
    EXPECT_NEAR(c.robot_person[0][0].distance, 0.03, 1e-6) << ToString(backend);
    EXPECT_NEAR(c.robot_person[1][1].distance, 0.02, 1e-6) << ToString(backend);
    EXPECT_GT(c.robot_person[0][1].distance, 4.5);
    EXPECT_GT(c.robot_person[1][0].distance, 4.5);
    EXPECT_EQ(c.robot_human[0].distance, c.robot_person[0][0].distance);
    EXPECT_EQ(c.robot_human[1].distance, c.robot_person[1][1].distance);
    EXPECT_NEAR(c.human.distance, 0.02, 1e-6);
    EXPECT_EQ(Pair(cell, c.robot_person[0][0]), "wo1/base_link / ana/hand_r");
    EXPECT_EQ(Pair(cell, c.human), "wo2/base_link / ben/hand_r");
    ASSERT_EQ(c.load_person[0].size(), 2u);
  }
  HumanPose ana = far, ben = far;
  ana[static_cast<size_t>(HumanPart::kHandR)] = Translation(3, 3, 1);
  ben[static_cast<size_t>(HumanPart::kHandR)] = Translation(3, 3, 1);
  w2.SetHumanPose(0, ana);
  w2.SetHumanPose(1, ben);
  for (const auto& k : w2.DetectContacts()) ADD_FAILURE() << ToString(k.kind);
}

TEST_F(CellClearanceTest, ALoadAndAStationClearance) {
  CellClearanceQuery cell(*world, ClearanceBackend::kFcl);
  // The load plate's top face is its frame's z = 0; the hand 1 cm above it.
  world->SetHumanPose(Only(HumanPart::kHandL, Translation(0, 10, 0.85 + 0.189 + 0.01)));
  // Robot 2's chassis 1 cm into the station's pedestal (as cell_world_test).
  Eigen::VectorXd q2 = Eigen::VectorXd::Zero(8);
  q2(0) = 10.0 - 0.2 - 0.45 + 0.01;
  PoseRobot(1, q2);
  cell.Update();
  const CellClearance c = cell.Compute();
  ASSERT_TRUE(c.all_valid());
  EXPECT_NEAR(c.load_human[0].distance, 0.01, 1e-3);
  EXPECT_EQ(Pair(cell, c.load_human[0]), "load1 / hand_l");
  ASSERT_EQ(c.robot_station.size(), 2u);
  EXPECT_NEAR(c.robot_station[1].distance, -0.01, 1e-6);
  EXPECT_EQ(Pair(cell, c.robot_station[1]), "wo2/base_link / ps1");
  EXPECT_GT(c.robot_station[0].distance, 8.0);
  ASSERT_EQ(c.load_station.size(), 1u);
  EXPECT_GT(c.load_station[0].distance, 9.0);
}

// The load resting on its station, as on the paper run (the pose at which
// FCL aborted there, moved to this cell's station): the clearance between
// them is computed (CellClearance::load_station) and must be valid, about
// 0, every tick. In a forked child: an abort fails the test.
TEST_F(CellClearanceTest, ALoadRestingOnItsStationIsValidAndNeverAborts) {
  WorldSpec resting = spec;
  resting.loads[0].X_WL = Translation(10, 0, 0.85);
  CellWorld cell_world(model, std::vector<std::string>{"wo1", "wo2"}, resting);
  auto ws = model.MakeWorkspace();
  std::vector<Isometry3d> X;
  model.CalcLinkPoses(Eigen::VectorXd::Zero(8), ws.get(), &X);
  cell_world.SetRobotLinkPoses(0, X);
  Eigen::VectorXd q2 = Eigen::VectorXd::Zero(8);
  q2(0) = -6.0;
  model.CalcLinkPoses(q2, ws.get(), &X);
  cell_world.SetRobotLinkPoses(1, X);
  cell_world.SetHumanPose(far);
  // load2 at t = 47.246 s on the paper run, relative to its station.
  Isometry3d X_paper = Isometry3d::Identity();
  X_paper.matrix() << 0.99999999999989486, 3.1328265355927187e-07, 3.3604967847607978e-07, -2.9999999453387973,
      -3.1328272385285618e-07, 0.99999999999992928, 2.0889441078901169e-07, -1.8000000103233202,
      -3.3604961303302679e-07, -2.0889451606750319e-07, 0.99999999999992173, 0.85000006493406066, 0, 0, 0, 1;
  const Isometry3d poses[] = {Translation(10, 0, 0.85), Translation(10, 0, 0) * Translation(3.0, 1.8, 0) * X_paper};
  const MeshSet load = LoadMeshSet(kRoot + "/assets/meshes/cell/load.glb", "load");
  const MeshSet station = LoadMeshSet(kRoot + "/assets/meshes/cell/station.glb", "station");
  for (ClearanceBackend backend : {ClearanceBackend::kFcl, ClearanceBackend::kBullet}) {
    for (const Isometry3d& X_WL : poses) {
      double expected = kInf;
      for (const auto& a : load.parts)
        for (const auto& b : station.parts) expected = std::min(expected, SatGap(a, X_WL, b, Translation(10, 0, 0)));
      std::string how;
      const auto answers = RunInChild(
          3,
          [&](const std::function<void(std::vector<double>)>& send) {
            cell_world.SetLoadPose(0, X_WL);
            CellClearanceQuery cell(cell_world, backend);
            const CellClearance c = cell.Compute();
            send({c.load_station[0].valid ? 1.0 : 0.0, c.load_station[0].distance, c.all_valid() ? 1.0 : 0.0});
          },
          &how);
      ASSERT_TRUE(how.empty()) << ToString(backend) << ": " << how;
      ASSERT_EQ(answers.size(), 1u);
      if (backend == ClearanceBackend::kBullet && answers[0][0] == 0.0) continue;  // its EPA on parallel faces: may be unknown
      EXPECT_EQ(answers[0][0], 1.0) << ToString(backend) << ": load_station is unknown";
      EXPECT_EQ(answers[0][2], 1.0) << ToString(backend) << ": a clearance is unknown";
      EXPECT_NEAR(answers[0][1], expected, backend == ClearanceBackend::kFcl ? 1e-9 : kWitnessAbsTolerance)
          << ToString(backend);
      EXPECT_LT(std::abs(expected), 1e-6) << "resting: touching";
    }
  }
}

// The operator setting off from seeded places around robot 1 (0.3 .. 1.5 m
// from its base's centre, any direction) with seeded arm configurations:
// FCL and Bullet agree on every clearance within 1e-6 m (both exact on
// polytopes: the conformance cases, clearance_conformance_*_test.cc).
TEST_F(CellClearanceTest, FclAndBulletAgreeOnTheCellsMeshes) {
  CellClearanceQuery fcl(*world, ClearanceBackend::kFcl), bullet(*world, ClearanceBackend::kBullet);
  std::mt19937 rng(5);
  int negative = 0, near = 0;
  for (int i = 0; i < 100; ++i) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
    for (int j = 0; j < model.num_joints(); ++j) {
      const JointInfo& joint = model.joints()[static_cast<size_t>(j)];
      if (j >= model.num_base_joints()) q(j) = Uniform(rng, 0.6 * joint.lower, 0.6 * joint.upper);
    }
    PoseRobot(0, q);
    OperatorScriptConfig script;
    const double bearing = Uniform(rng, -M_PI, M_PI), range = Uniform(rng, 0.3, 1.5);
    script.start = Eigen::Vector2d(range * std::cos(bearing), range * std::sin(bearing));
    script.actions.push_back({OperatorAction::Kind::kWalk, script.start + 2.0 * RandomUnit(rng).head<2>().normalized(),
                              1.0, 0.0, "walk"});
    const HumanAvatar avatar(script, 1.75);
    world->SetHumanPose(avatar.Pose(Uniform(rng, 0.0, 1.0)));
    fcl.Update();
    bullet.Update();
    const CellClearance a = fcl.Compute(), b = bullet.Compute();
    ASSERT_TRUE(a.all_valid()) << i;
    ASSERT_TRUE(b.all_valid()) << i;
    // Equal distances; each backend's witnesses on its pair's surfaces (they
    // may differ where the contact is flat). 1e-6 m: the meshes' float
    // coordinates leave coplanar triangles coplanar to ~1e-7 m.
    auto agree = [&](const SignedDistancePair& x, const SignedDistancePair& y, const char* what) {
      EXPECT_NEAR(x.distance, y.distance, 1e-6) << what << " " << i << ": " << Pair(fcl, x) << " vs " << Pair(bullet, y);
      for (const SignedDistancePair* r : {&x, &y}) {
        EXPECT_LT(SurfaceDistance(r->body_a, r->p_WA), 1e-6) << what << " " << i << " " << Pair(fcl, *r);
        EXPECT_LT(SurfaceDistance(r->body_b, r->p_WB), 1e-6) << what << " " << i << " " << Pair(fcl, *r);
      }
    };
    agree(a.human, b.human, "human");
    for (size_t r = 0; r < a.robot_human.size(); ++r) agree(a.robot_human[r], b.robot_human[r], "robot_human");
    for (size_t r = 0; r < a.robot_station.size(); ++r) agree(a.robot_station[r], b.robot_station[r], "robot_station");
    for (size_t l = 0; l < a.load_human.size(); ++l) agree(a.load_human[l], b.load_human[l], "load_human");
    negative += a.robot_human[0].distance < 0 ? 1 : 0;
    near += a.robot_human[0].distance < 0.3 ? 1 : 0;
  }
  std::printf("cell: %d of 100 poses with the operator inside robot 1, %d within 0.3 m\n", negative, near);
  EXPECT_GT(negative, 10) << "the poses should include overlaps";
  EXPECT_GT(near, 30) << "and near misses";
}


}  // namespace
}  // namespace safecell::twin::conformance
