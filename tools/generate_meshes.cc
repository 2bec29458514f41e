// Writes the project's meshes from parametric solids, sized to the real link
// dimensions (the DH data of the Smart5 SiX in assets/worker/*.urdf) and to
// 50th-percentile anthropometry (twin/human_body.h). The generated files
// are committed under assets/meshes/; tests check they are up to date.
//
//   build/tools/generate_meshes OUT_DIR      (OUT_DIR = assets/meshes)
//
// Every link is a set of closed convex parts (one glTF mesh each): the
// collision world makes one convex hull per part.

#include <filesystem>
#include <iostream>

#include "twin/human_body.h"
#include "twin/mesh_io.h"
#include "twin/shape_builder.h"

namespace {

using namespace safecell::twin;
using V = Eigen::Vector3d;

Eigen::Isometry3d T(double x, double y, double z) { return Translation(x, y, z); }

std::vector<ColoredMesh> Colored(const std::vector<TriangleMesh>& parts, const V& rgb) {
  std::vector<ColoredMesh> out;
  for (const auto& p : parts) out.push_back({p, rgb});
  return out;
}

void Write(const std::filesystem::path& path, const std::vector<TriangleMesh>& parts, const V& rgb) {
  std::filesystem::create_directories(path.parent_path());
  WriteMeshes(path.string(), Colored(parts, rgb));
  size_t tris = 0;
  for (const auto& p : parts) tris += p.triangles.size();
  std::cout << path.string() << ": " << parts.size() << " parts, " << tris << " triangles\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: generate_meshes OUT_DIR\n";
    return 2;
  }
  const std::filesystem::path out(argv[1]);
  const V comau_white(0.92, 0.92, 0.90), agv_grey(0.35, 0.37, 0.40), steel(0.6, 0.6, 0.62);
  try {
    // ---- The worker, in its URDF link frames ----
    const auto w = out / "worker";
    Write(w / "base_link.glb",
          {MakeBox("chassis", V(0.45, 0.35, 0.19), T(0, 0, 0.31)),
           MakeCylinder("wheel_fl", V(0.30, 0.22, 0.08), V(0.30, 0.32, 0.08), 0.08, 0.08, 20),
           MakeCylinder("wheel_fr", V(0.30, -0.32, 0.08), V(0.30, -0.22, 0.08), 0.08, 0.08, 20),
           MakeCylinder("wheel_rl", V(-0.30, 0.22, 0.08), V(-0.30, 0.32, 0.08), 0.08, 0.08, 20),
           MakeCylinder("wheel_rr", V(-0.30, -0.32, 0.08), V(-0.30, -0.22, 0.08), 0.08, 0.08, 20)},
          agv_grey);
    // Base/column: below the axis of joint 1 (DH frame 0 on the base's top plate).
    Write(w / "arm_base.glb", {MakeCylinder("column_foot", V(0, 0, 0), V(0, 0, 0.20), 0.22, 0.20)}, comau_white);
    // Shoulder (link 1): the turret and the joint-2 motor at (a1, 0, d1) = (0.15, 0, 0.45), axis along y.
    Write(w / "shoulder.glb",
          {MakeCylinder("turret", V(0, 0, 0.20), V(0, 0, 0.34), 0.19, 0.17),
           MakeBox("housing", V(0.15, 0.13, 0.08), T(0.07, 0, 0.40)),
           MakeCylinder("j2_motor", V(0.15, -0.19, 0.45), V(0.15, 0.19, 0.45), 0.13, 0.13)},
          comau_white);
    // Upper arm (link 2): from the joint-2 axis to the joint-3 axis, a2 = 0.59 m along -y of its frame.
    Write(w / "upper_arm.glb",
          {MakeBox("beam", V(0.07, 0.25, 0.08), T(0, -0.295, 0)),
           MakeCylinder("j2_hub", V(0, 0, -0.12), V(0, 0, 0.12), 0.12, 0.12),
           MakeCylinder("j3_hub", V(0, -0.59, -0.11), V(0, -0.59, 0.11), 0.10, 0.10)},
          comau_white);
    // Elbow housing (link 3): from the joint-3 axis to the forearm's root, a3 = 0.13 m along -y, forearm along +x.
    Write(w / "elbow.glb",
          {MakeCylinder("j3_housing", V(0, 0, -0.115), V(0, 0, 0.115), 0.105, 0.105),
           MakeBox("housing", V(0.13, 0.09, 0.09), T(0.05, -0.08, 0))},
          comau_white);
    // Forearm (link 4): along its z axis towards the wrist centre, d4 = 0.6471 m.
    Write(w / "forearm.glb", {MakeCylinder("tube", V(0, 0, 0.17), V(0, 0, 0.55), 0.075, 0.06)}, comau_white);
    // Wrist (link 5): the joint-5 axis (z) through the wrist centre; the flange side is +y.
    Write(w / "wrist.glb",
          {MakeCylinder("j5_housing", V(0, 0, -0.07), V(0, 0, 0.07), 0.06, 0.06),
           MakeCylinder("fork", V(0, -0.09, 0), V(0, 0.0, 0), 0.055, 0.055)},
          comau_white);
    // Flange (link 6): the mounting disc, d6 = 0.095 m from the wrist centre along z.
    Write(w / "flange_link.glb", {MakeCylinder("flange_disc", V(0, 0, 0.06), V(0, 0, 0.095), 0.063, 0.063)}, steel);
    // Gripper on the tool frame (TCP at the pads, +z back towards the flange at 0.15 m).
    Write(w / "gripper.glb",
          {MakeCylinder("body", V(0, 0, 0.05), V(0, 0, 0.15), 0.055, 0.05),
           MakeBox("finger_a", V(0.012, 0.015, 0.025), T(0, 0.03, 0.025)),
           MakeBox("finger_b", V(0.012, 0.015, 0.025), T(0, -0.03, 0.025))},
          V(0.2, 0.2, 0.22));

    // ---- The cell ----
    const auto c = out / "cell";
    // The load: a triangular plate through the grasp points (0.45 m from its centre), frame on its top face.
    std::vector<Eigen::Vector2d> tri;
    for (double deg : {90.0, 210.0, 330.0}) tri.emplace_back(0.55 * std::cos(deg * M_PI / 180), 0.55 * std::sin(deg * M_PI / 180));
    Write(c / "load.glb", {MakePrism("plate", tri, -0.05, 0.0, Eigen::Isometry3d::Identity())}, V(0.15, 0.45, 0.75));
    // A station: pedestal and a 0.7 x 0.7 m top at 0.80 m (the load rests on it: its centre at 0.85 m),
    // small enough to pass between the robots' bases as the formation arrives.
    Write(c / "station.glb",
          {MakeBox("pedestal", V(0.2, 0.2, 0.38), T(0, 0, 0.38)), MakeBox("top", V(0.35, 0.35, 0.02), T(0, 0, 0.78))},
          V(0.55, 0.55, 0.5));
    // An occluder: a 1 m cube standing on the floor, centred on its footprint (scaled to its size).
    Write(c / "box.glb", {MakeBox("box", V(0.5, 0.5, 0.5), T(0, 0, 0.5))}, V(0.45, 0.42, 0.40));
    // A floor tile of 1 x 1 m, top at z = 0 (scaled to the cell's floor size).
    Write(c / "floor.glb", {MakeBox("floor", V(0.5, 0.5, 0.01), T(0, 0, -0.01))}, V(0.75, 0.75, 0.72));

    // ---- The operator, stature 1.75 m, in the part frames ----
    const auto h = out / "human";
    const HumanBodyDims dims = HumanBodyDims::FromStature(1.75);
    for (int i = 0; i < kNumHumanParts; ++i) {
      const auto part = static_cast<HumanPart>(i);
      Write(h / (std::string(ToString(part)) + ".glb"), MakeHumanPartMesh(part, dims).parts, HumanPartColor(part));
    }
  } catch (const std::exception& e) {
    std::cerr << "generate_meshes: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
