// The worker's meshes: every link has one, its bounding box matches the
// link it belongs to, and its frame agrees with the kinematics.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <unistd.h>

#include "twin/cell_world.h"
#include "twin/mesh_io.h"
#include "twin/robot_model.h"

namespace safecell::twin {
namespace {

namespace fs = std::filesystem;
const std::string kUrdf = std::string(SAFECELL_SOURCE_DIR) + "/assets/worker/smart5six_worker.urdf";

struct Expect {
  const char* link;
  Eigen::Vector3d lo, hi;  // expected bounding box in the link frame, +-1 cm
};

// Boxes from the DH data: a1 = 0.15, d1 = 0.45, a2 = 0.59, a3 = 0.13,
// d4 = 0.6471, d6 = 0.095, the tool 0.15 beyond the flange; hub radii as
// authored by tools/generate_meshes.cc.
const Expect kExpected[] = {
    {"base_link", {-0.45, -0.35, 0.0}, {0.45, 0.35, 0.50}},           // AGV, top plate at the 0.50 m mount
    {"arm_base", {-0.22, -0.22, 0.0}, {0.22, 0.22, 0.20}},
    {"shoulder", {-0.19, -0.19, 0.20}, {0.28, 0.19, 0.58}},           // joint 2 at (0.15, 0, 0.45), r 0.13
    {"upper_arm", {-0.12, -0.69, -0.12}, {0.12, 0.12, 0.12}},         // joint 2 hub .. joint 3 hub at -0.59
    {"elbow", {-0.105, -0.17, -0.115}, {0.18, 0.105, 0.115}},
    {"forearm", {-0.075, -0.075, 0.17}, {0.075, 0.075, 0.55}},         // towards the wrist at 0.6471
    {"wrist", {-0.06, -0.09, -0.07}, {0.06, 0.055, 0.07}},
    {"flange_link", {-0.063, -0.063, 0.06}, {0.063, 0.063, 0.095}},    // the flange disc ends at d6
    {"tool", {-0.055, -0.055, 0.0}, {0.055, 0.055, 0.15}},             // pads at the TCP, body to the flange
};

TEST(RobotGeometry, EveryLinkHasAMeshOfTheLinksSize) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  ASSERT_EQ(model.link_geometry().size(), std::size(kExpected));
  size_t triangles = 0;
  for (const Expect& e : kExpected) {
    const auto it = std::find_if(model.link_geometry().begin(), model.link_geometry().end(),
                                 [&](const LinkGeometry& g) { return g.link == e.link; });
    ASSERT_NE(it, model.link_geometry().end()) << e.link;
    ASSERT_FALSE(it->collision_mesh.empty()) << e.link;
    EXPECT_EQ(it->visual_mesh, it->collision_mesh) << e.link;
    const MeshSet m = LoadMeshSet(it->collision_mesh, e.link);
    const Eigen::AlignedBox3d box = m.BoundingBox();
    EXPECT_LT((box.min() - e.lo).cwiseAbs().maxCoeff(), 0.01) << e.link << " min " << box.min().transpose();
    EXPECT_LT((box.max() - e.hi).cwiseAbs().maxCoeff(), 0.01) << e.link << " max " << box.max().transpose();
    EXPECT_GT(m.Volume(), 0.0) << e.link;
    triangles += m.num_triangles();
  }
  EXPECT_GT(triangles, 1000u);  // a few thousand per robot is plenty
  EXPECT_LT(triangles, 5000u);
}

// Posed with the kinematics, each arm link's mesh spans its joints: the
// joint it turns about and the next one lie inside (or at the surface of)
// its world bounding box, for random configurations.
TEST(RobotGeometry, MeshFramesAgreeWithTheKinematics) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  auto ws = model.MakeWorkspace();
  std::vector<Eigen::Isometry3d> X;
  Eigen::VectorXd q(8);
  for (int trial = 0; trial < 20; ++trial) {
    q = Eigen::VectorXd::Random(8);
    q(4) = -std::abs(q(4)) - 0.3;  // joint 3 within [-170, 0] deg
    model.CalcLinkPoses(q, ws.get(), &X);
    std::map<std::string, Eigen::AlignedBox3d> world_box;
    for (const auto& g : model.link_geometry()) {
      world_box[g.link] = LoadMeshSet(g.collision_mesh, g.link).Transformed(X[g.segment]).BoundingBox();
    }
    // Link frames (origins of the joints): segment tips in chain order.
    auto origin = [&](const char* link) {
      for (const auto& g : model.link_geometry())
        if (g.link == link) return Eigen::Vector3d(X[g.segment].translation());
      return Eigen::Vector3d(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    };
    auto inside = [&](const char* link, const Eigen::Vector3d& p) {
      return world_box[link].exteriorDistance(p) < 1e-6;
    };
    EXPECT_TRUE(inside("upper_arm", origin("upper_arm"))) << trial;  // joint 2
    EXPECT_TRUE(inside("upper_arm", origin("elbow"))) << trial;      // joint 3
    EXPECT_TRUE(inside("elbow", origin("elbow"))) << trial;
    EXPECT_TRUE(inside("wrist", origin("wrist"))) << trial;          // joint 5: the wrist centre
    EXPECT_TRUE(inside("tool", origin("tool"))) << trial;            // the TCP at the gripper pads
    // The tool link's frame is the FK tool frame, and the link frames cached
    // by the fast kinematics are the same.
    const Eigen::Isometry3d X_WE = model.CalcEndEffectorPose(q, ws.get());
    EXPECT_TRUE(origin("tool").isApprox(X_WE.translation(), 1e-12));
    EndEffectorKinematics k;
    model.CalcEndEffectorKinematics(q, Eigen::VectorXd::Zero(8), Eigen::Vector3d::Zero(), ws.get(), &k);
    const auto& cached = model.EvalLinkPoses(*ws);
    ASSERT_EQ(cached.size(), X.size());
    for (size_t s = 0; s < X.size(); ++s) EXPECT_TRUE(cached[s].isApprox(X[s], 1e-12)) << s;
  }
}

// assets/meshes/ is the generator's output, byte for byte.
TEST(RobotGeometry, CommittedMeshesAreTheGeneratorsOutput) {
  const fs::path out = fs::temp_directory_path() / ("safecell_meshgen_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string(SAFECELL_GENERATOR) + " " + out.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const fs::path committed = fs::path(SAFECELL_SOURCE_DIR) / "assets" / "meshes";
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), out);
    auto read = [](const fs::path& p) {
      std::ifstream in(p, std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      return ss.str();
    };
    EXPECT_EQ(read(e.path()), read(committed / rel)) << rel << " differs: run build/tools/generate_meshes assets/meshes";
    ++files;
  }
  EXPECT_EQ(files, 9u + 4u + 16u);
  fs::remove_all(out);
}

// Every committed mesh's vertex normals agree with its faces' winding (the
// meshes are closed and wound outwards), so any viewer shades them right.
// Before: assimp 5.2's exporter gave 966 faces of 30 parts a neighbour's
// normal, sideways or inward.
TEST(RobotGeometry, EveryCommittedFacesNormalAgreesWithItsWinding) {
  const fs::path committed = fs::path(SAFECELL_SOURCE_DIR) / "assets" / "meshes";
  long faces = 0, files = 0;
  for (const auto& e : fs::recursive_directory_iterator(committed)) {
    if (!e.is_regular_file() || e.path().extension() != ".glb") continue;
    const FaceNormalCheck c = CheckFaceNormals(e.path().string());
    EXPECT_EQ(c.without_normals, 0) << e.path();
    EXPECT_EQ(c.disagreeing, 0) << e.path() << ": " << c.disagreeing << " of " << c.faces << " faces";
    faces += c.faces;
    ++files;
  }
  EXPECT_EQ(files, 9 + 4 + 16);
  EXPECT_EQ(faces, 5424);
}

// A URDF whose link names a mesh that is not there: the world cannot be
// built, and the message names the mesh file and the link.
TEST(RobotGeometry, AMissingLinkMeshNamesTheFileAndTheLink) {
  std::ifstream in(kUrdf);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string from = "../meshes/worker/forearm.glb";
  for (size_t p = text.find(from); p != std::string::npos; p = text.find(from, p + 1)) {
    text.replace(p, from.size(), "../meshes/worker/no_forearm.glb");
  }
  const fs::path urdf = fs::path(SAFECELL_SOURCE_DIR) / "assets" / "worker" /
                        ("missing_mesh_" + std::to_string(::getpid()) + ".urdf");
  std::ofstream(urdf) << text;
  const RobotModel model = RobotModel::FromUrdfFile(urdf.string());
  WorldSpec spec;
  const std::string root = SAFECELL_SOURCE_DIR;
  spec.floor_mesh = root + "/assets/meshes/cell/floor.glb";
  spec.human_mesh_dir = root + "/assets/meshes/human";
  std::string msg;
  try {
    CellWorld world(model, {"wo1"}, spec);
  } catch (const MeshError& e) {
    msg = e.what();
  }
  fs::remove(urdf);
  EXPECT_NE(msg.find(urdf.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("no_forearm.glb"), std::string::npos) << msg;
  EXPECT_NE(msg.find("link 'forearm'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
}

TEST(RobotGeometry, PackageUrlsResolveAgainstAnAncestorFolder) {
  const std::string urdf = std::string(SAFECELL_SOURCE_DIR) + "/assets/worker/x.urdf";
  EXPECT_EQ(ResolveMeshPath("package://assets/meshes/worker/forearm.glb", urdf, "forearm"),
            std::string(SAFECELL_SOURCE_DIR) + "/assets/meshes/worker/forearm.glb");
  EXPECT_EQ(ResolveMeshPath("../meshes/worker/forearm.glb", urdf, "forearm"),
            std::string(SAFECELL_SOURCE_DIR) + "/assets/meshes/worker/forearm.glb");
  try {
    ResolveMeshPath("package://no_such_package/m.glb", urdf, "forearm");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("forearm"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("x.urdf"), std::string::npos);
  }
}

}  // namespace
}  // namespace safecell::twin
