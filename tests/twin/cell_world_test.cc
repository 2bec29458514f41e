// Contacts on hand-made cases: a body part driven into a link or the load
// is reported (with the link, the part and the depth), a 1 cm gap is not.
#include "twin/cell_world.h"

#include <gtest/gtest.h>

#include <cmath>

#include "twin/shape_builder.h"
#include "tests/twin/two_robot_cell.h"

namespace safecell::twin {
namespace {


class CellWorldTest : public ::testing::Test, protected testing::TwoRobotCell {
 protected:
  std::string Name(int body) const { return world->bodies()[static_cast<size_t>(body)].name; }
};

TEST_F(CellWorldTest, BuildsOneBodyPerLinkPartStationAndLoad) {
  // floor + 1 station + 1 load + 2 robots x 9 links + 16 body parts.
  EXPECT_EQ(world->bodies().size(), 1u + 1u + 1u + 18u + 16u);
  world->SetHumanPose(far);
  for (const auto& c : world->DetectContacts()) ADD_FAILURE() << ToString(c.kind) << ": " << Name(c.body_a) << " " << Name(c.body_b);
}

// The hand (a box of half extents 0.045 x 0.015 x 0.0945 m below its frame)
// beside the AGV's chassis (its side face at x = 0.45 m, 0.12 .. 0.50 m high).
TEST_F(CellWorldTest, AHandDrivenIntoTheBaseIsReportedAGapOfOneCentimetreIsNot) {
  auto hand_at = [&](double gap) {
    return Only(HumanPart::kHandR, Translation(0.45 + 0.045 + gap, 0.0, 0.31 + 0.0945));
  };
  world->SetHumanPose(hand_at(0.01));
  EXPECT_TRUE(world->DetectContacts().empty());
  world->SetHumanPose(hand_at(-0.01));
  const auto& c = world->DetectContacts();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_STREQ(ToString(c[0].kind), "robot-human");
  const std::string pair = Name(c[0].body_a) + " " + Name(c[0].body_b);
  EXPECT_NE(pair.find("wo1/base_link"), std::string::npos) << pair;
  EXPECT_NE(pair.find("hand_r"), std::string::npos) << pair;
  EXPECT_NEAR(c[0].depth, 0.01 + 2 * spec.margin, 2e-3);  // the overlap of the margin-inflated hulls
}

// The world keeps its broadphase boxes fat and poses them again only once a
// body may have moved further than their slack: a hand creeping up on the
// base in 1 mm steps (the box re-posed every few centimetres, not every
// step), then backing away, is in contact on exactly the steps its gap says,
// with the depth the gap says; and one that jumps from far away straight in
// is found on that step.
TEST_F(CellWorldTest, AHandCreepingUpOnTheBaseIsInContactOnExactlyTheStepsItsGapSays) {
  auto hand_at = [&](double gap) {
    return Only(HumanPart::kHandR, Translation(0.45 + 0.045 + gap, 0.0, 0.31 + 0.0945));
  };
  const double touch = 2 * spec.margin;  // the margin-inflated hulls meet below this gap
  int in_contact = 0;
  auto check = [&](double gap) {
    world->SetHumanPose(hand_at(gap));
    const auto& c = world->DetectContacts();
    if (std::abs(gap - touch) < 2e-3) return;  // too near the boundary to say
    if (gap < touch) {
      ASSERT_EQ(c.size(), 1u) << "gap " << gap;
      EXPECT_NEAR(c[0].depth, touch - gap, 2e-3) << "gap " << gap;
      ++in_contact;
    } else {
      ASSERT_TRUE(c.empty()) << "gap " << gap;
    }
  };
  for (int k = 500; k >= -20; --k) check(1e-3 * k);   // in (from beyond both boxes' slack)
  for (int k = -20; k <= 500; ++k) check(1e-3 * k);   // and out
  EXPECT_GT(in_contact, 40);
  world->SetHumanPose(far);
  EXPECT_TRUE(world->DetectContacts().empty());
  world->SetHumanPose(hand_at(-0.01));  // straight in from far away
  EXPECT_EQ(world->DetectContacts().size(), 1u);
}

// The load plate's top face is its frame's z = 0.
TEST_F(CellWorldTest, AHandOnTheLoadIsALoadHumanContact) {
  const Eigen::Isometry3d X_load = Translation(0, 10, 0.85);
  auto hand_above = [&](double gap) { return Only(HumanPart::kHandL, Translation(0, 10, 0.85 + 0.189 + gap)); };
  world->SetHumanPose(hand_above(0.01));
  EXPECT_TRUE(world->DetectContacts().empty());
  world->SetHumanPose(hand_above(-0.005));
  const auto& c = world->DetectContacts();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_STREQ(ToString(c[0].kind), "load-human");
  (void)X_load;
}

TEST_F(CellWorldTest, RobotsTouchingEachOtherAndAStation) {
  auto ws = model.MakeWorkspace();
  std::vector<Eigen::Isometry3d> X;
  Eigen::VectorXd q2 = Eigen::VectorXd::Zero(8);
  q2(0) = 0.89;  // chassis 0.9 m long: 1 cm overlap with robot 1's
  model.CalcLinkPoses(q2, ws.get(), &X);
  world->SetRobotLinkPoses(1, X);
  world->SetHumanPose(far);
  auto c = world->DetectContacts();
  ASSERT_FALSE(c.empty());
  EXPECT_STREQ(ToString(c[0].kind), "robot-robot");
  q2(0) = 10.0 - 0.2 - 0.45 + 0.01;  // robot 2's chassis into the station's pedestal
  model.CalcLinkPoses(q2, ws.get(), &X);
  world->SetRobotLinkPoses(1, X);
  c = world->DetectContacts();
  ASSERT_FALSE(c.empty());
  EXPECT_STREQ(ToString(c[0].kind), "robot-station");
}

TEST_F(CellWorldTest, AMissingLinkMeshNamesTheFileAndTheLink) {
  WorldSpec bad = spec;
  bad.human_mesh_dir = "/nonexistent/human";
  try {
    CellWorld w(model, {"wo1"}, bad);
    FAIL();
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/human/pelvis.glb"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("body part 'pelvis'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace safecell::twin
