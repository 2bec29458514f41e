#pragma once
// Reading and writing meshes with assimp (kept out of this header).
// Formats by file extension: .obj, .stl, .dae (COLLADA), .glb/.gltf for
// export. Each mesh of the file becomes one part of the MeshSet; node
// transforms (where COLLADA puts its unit and up-axis conventions) are
// applied to the vertices.

#include <string>

#include "twin/mesh.h"

namespace safecell::twin {

struct MeshRequirements {
  bool solid = true;  // closed with a positive volume (collision geometry)
};

// Loads `path` for `owner` (a link or body part name, for messages). Throws
// MeshError for a missing file, an unreadable or empty mesh, a non-finite
// vertex, or (when `solid`) a part with no volume.
MeshSet LoadMeshSet(const std::string& path, const std::string& owner, const MeshRequirements& req = {});

// A coloured part for export.
struct ColoredMesh {
  TriangleMesh mesh;
  Eigen::Vector3d rgb = Eigen::Vector3d::Constant(0.7);
};

// Writes the parts, one mesh and material each, in the format the
// extension names (.obj, .stl, .glb, .gltf, .dae). Throws MeshError.
void WriteMeshes(const std::string& path, const std::vector<ColoredMesh>& parts);
// A body of an animated scene: its parts in its own frame, and its pose
// over time (keyframes at times t, seconds) or fixed (X_WB when t is empty).
// `visible`, when not empty, switches the body on and off at the same
// times (a marker shown only around its moment: scale 1 or 0).
struct AnimatedBody {
  std::string name;
  std::vector<ColoredMesh> parts;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p_WB;
  std::vector<Eigen::Quaterniond> q_WB;
  std::vector<bool> visible;
};
// Writes the bodies as one scene with one animation `animation` (node
// animation: a channel per moving body) to a .glb or .gltf (glTF 2.0,
// assimp's exporter). The world's z-up frame is turned to glTF's y-up by
// the root node. Throws MeshError.
void WriteAnimatedScene(const std::string& path, const std::vector<AnimatedBody>& bodies, const std::string& animation);

// Reads `path` back (assimp) and counts its triangles: a truncated or empty
// export (a full disk, which assimp's exporter does not report) reads as
// fewer or none. -1 when the file cannot be read at all (a binary glTF
// whose framing lies is not given to assimp).
long CountTrianglesInFile(const std::string& path);

// The file's vertex normals against its faces' winding: a face disagrees
// when a corner's normal is more than 10 degrees from the face's
// (b - a) x (c - a). Faces without normals are counted apart. Throws
// MeshError when assimp cannot read it or a binary glTF's framing lies.
struct FaceNormalCheck {
  long faces = 0, disagreeing = 0, without_normals = 0;
};
FaceNormalCheck CheckFaceNormals(const std::string& path);

}  // namespace safecell::twin
