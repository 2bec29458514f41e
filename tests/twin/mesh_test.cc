#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "twin/mesh_io.h"
#include "twin/shape_builder.h"

namespace safecell::twin {
namespace {

namespace fs = std::filesystem;

// This process's scratch folder, removed when the process exits.
fs::path TempDir() {
  struct RemovedAtExit {
    fs::path path;
    ~RemovedAtExit() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const RemovedAtExit dir{fs::temp_directory_path() / ("safecell_mesh_test_" + std::to_string(::getpid()))};
  fs::create_directories(dir.path);
  return dir.path;
}

// Closed, outward, and close to the analytic volume (a 24-gon cylinder has
// sin(2 pi / 24) / (2 pi / 24) = 0.989 of the round one's volume).
TEST(Shapes, ClosedOutwardSolidsOfTheRightVolume) {
  const TriangleMesh box = MakeBox("b", Eigen::Vector3d(0.1, 0.2, 0.3), Translation(1, 2, 3));
  EXPECT_NEAR(SignedVolume(box), 0.2 * 0.4 * 0.6, 1e-12);
  const TriangleMesh cyl = MakeCylinder("c", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.3, 0.4, 0), 0.1, 0.1, 24);
  const double polygon = 0.5 * 24 * std::sin(2 * M_PI / 24) * 0.01;  // area of the 24-gon
  EXPECT_NEAR(SignedVolume(cyl), polygon * 0.5, 1e-12);
  const TriangleMesh cap = MakeCapsule("k", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, -0.4), 0.05, 20, 5);
  const double round_cap = M_PI * 0.05 * 0.05 * 0.4 + 4.0 / 3.0 * M_PI * std::pow(0.05, 3);
  EXPECT_GT(SignedVolume(cap), 0.93 * round_cap);
  EXPECT_LT(SignedVolume(cap), round_cap);
  const TriangleMesh ell = MakeEllipsoid("e", Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Isometry3d::Identity(), 20, 12);
  EXPECT_GT(SignedVolume(ell), 0.93 * 4.0 / 3.0 * M_PI * 0.006);
  EXPECT_LT(SignedVolume(ell), 4.0 / 3.0 * M_PI * 0.006);
  const TriangleMesh prism = MakePrism("p", {{0, 0}, {1, 0}, {0, 1}}, -0.05, 0.0, Eigen::Isometry3d::Identity());
  EXPECT_NEAR(SignedVolume(prism), 0.5 * 0.05, 1e-12);
}

// The same parts through each format and back: assimp's unit and up-axis
// conventions differ per format; what safecell loads must be what it wrote.
TEST(MeshIo, EveryFormatRoundTripsTheBoundingBox) {
  const TriangleMesh a = MakeBox("a", Eigen::Vector3d(0.1, 0.2, 0.3), Translation(0.5, -0.2, 1.0));
  const TriangleMesh b = MakeCylinder("b", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0.7), 0.05, 0.05, 16);
  MeshSet expected;
  expected.parts = {a, b};
  const Eigen::AlignedBox3d box = expected.BoundingBox();
  for (const char* ext : {".obj", ".stl", ".dae", ".glb"}) {
    const std::string path = (TempDir() / (std::string("roundtrip") + ext)).string();
    WriteMeshes(path, {{a, Eigen::Vector3d(1, 0, 0)}, {b, Eigen::Vector3d(0, 1, 0)}});
    const MeshSet m = LoadMeshSet(path, "a test part");
    EXPECT_TRUE(m.BoundingBox().min().isApprox(box.min(), 1e-5)) << ext << ": " << m.BoundingBox().min().transpose();
    EXPECT_TRUE(m.BoundingBox().max().isApprox(box.max(), 1e-5)) << ext << ": " << m.BoundingBox().max().transpose();
    EXPECT_NEAR(m.Volume(), expected.Volume(), 1e-6) << ext;
    if (std::string(ext) != ".stl") {
      EXPECT_EQ(m.parts.size(), 2u) << ext;  // STL has one solid
    }
  }
}

// ---- Bad meshes: each message names the file and the owner ----

std::string LoadError(const std::string& text, const std::string& name) {
  const std::string path = (TempDir() / name).string();
  if (!text.empty()) std::ofstream(path) << text;
  try {
    LoadMeshSet(path, "link 'forearm'");
  } catch (const MeshError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("link 'forearm'"), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << name << " loaded";
  return "";
}

TEST(BadMesh, MissingFile) { EXPECT_NE(LoadError("", "missing.obj").find("does not exist"), std::string::npos); }

// A shipped .glb with one byte of a chunk's length flipped (the mesh
// fuzzer's find: assimp 5.2 asked for 4 GB) or cut short is an error naming
// the file and the chunk, not an allocation of what the header claims.
TEST(BadMesh, ABinaryGltfWhoseFramingLiesIsAnError) {
  std::ifstream in(std::string(SAFECELL_SOURCE_DIR) + "/assets/meshes/cell/box.glb", std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(good.size(), 20u);
  std::string flipped = good;
  flipped[15] = static_cast<char>(0xfa);  // the JSON chunk's length, its high byte
  EXPECT_NE(LoadError(flipped, "flipped.glb").find("chunk at byte 12 declares"), std::string::npos);
  EXPECT_NE(LoadError(good.substr(0, good.size() - 7), "cut.glb").find("header declares"), std::string::npos);
  // The same bytes under another extension: checked by their magic.
  EXPECT_NE(LoadError(flipped, "flipped.obj").find("chunk at byte 12 declares"), std::string::npos);
  // The read-back of an export and the normals check guard it too (assimp
  // would allocate the 4 GB the flipped length declares).
  const std::string path = ::testing::TempDir() + "/flipped_" + std::to_string(::getpid()) + ".glb";
  {
    std::ofstream out(path, std::ios::binary);
    out << flipped;
  }
  EXPECT_EQ(CountTrianglesInFile(path), -1);
  EXPECT_THROW(CheckFaceNormals(path), MeshError);
  std::remove(path.c_str());
}

TEST(BadMesh, UnreadableFile) {
  EXPECT_NE(LoadError("this is not a mesh\x01\x02", "garbage.stl").find("could not be read"), std::string::npos);
}

TEST(BadMesh, EmptyMesh) {
  const std::string msg = LoadError("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "empty.obj");
  EXPECT_TRUE(msg.find("no triangles") != std::string::npos || msg.find("could not be read") != std::string::npos)
      << msg;
}

TEST(BadMesh, NonFiniteVertex) {
  EXPECT_NE(LoadError("v nan 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n", "nan.obj")
                .find("not finite"),
            std::string::npos);
}

TEST(BadMesh, ZeroVolume) {
  EXPECT_NE(LoadError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "flat.obj").find("no volume"), std::string::npos);
}

// ---- The process's cache of files read ----

std::string Tetrahedron(double a) {
  std::ostringstream os;
  os << "v 0 0 0\nv " << a << " 0 0\nv 0 " << a << " 0\nv 0 0 " << a << "\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  return os.str();
}

TEST(MeshCache, AFileChangedOnDiskIsReadAgainAndAFailureIsNotKept) {
  const std::string path = (TempDir() / "cached_tet.obj").string();
  std::ofstream(path) << Tetrahedron(1.0);
  const MeshSet first = LoadMeshSet(path, "a test");
  const MeshSet again = LoadMeshSet(path, "another owner");
  EXPECT_NEAR(first.Volume(), 1.0 / 6.0, 1e-9);
  EXPECT_EQ(again.num_triangles(), first.num_triangles());
  EXPECT_EQ(again.Volume(), first.Volume());
  // Rewritten (another size): the new content, not the cached one.
  std::ofstream(path) << Tetrahedron(2.25);
  EXPECT_NEAR(LoadMeshSet(path, "a test").Volume(), 2.25 * 2.25 * 2.25 / 6.0, 1e-9);
  // A file that fails, then is fixed under the same name, loads.
  const std::string bad = (TempDir() / "fixed_later.obj").string();
  std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_THROW(LoadMeshSet(bad, "a test"), MeshError);  // no volume
  std::ofstream(bad) << Tetrahedron(1.5);
  EXPECT_NEAR(LoadMeshSet(bad, "a test").Volume(), 1.5 * 1.5 * 1.5 / 6.0, 1e-9);
  // The solid check is the caller's: the same flat file read as a surface loads.
  const std::string flat = (TempDir() / "flat_surface.obj").string();
  std::ofstream(flat) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_THROW(LoadMeshSet(flat, "a test"), MeshError);
  EXPECT_EQ(LoadMeshSet(flat, "a test", MeshRequirements{false}).num_triangles(), 1);
}

}  // namespace
}  // namespace safecell::twin
