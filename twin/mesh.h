#pragma once
// Triangle meshes as safecell holds them: a MeshSet is one file, made of one
// or more parts; each part is a closed, convex piece (the generator authors
// them so), which is what the collision world builds its hulls from.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>
#include <vector>

namespace safecell::twin {

// Thrown for a mesh that cannot be used; the message names the file, the
// link (or body part) it belongs to, and what is wrong.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TriangleMesh {
  std::string name;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
};

struct MeshSet {
  std::string source;  // file it was read from, if any
  std::vector<TriangleMesh> parts;

  size_t num_triangles() const;
  Eigen::AlignedBox3d BoundingBox() const;
  // Sum of the parts' signed volumes (divergence theorem), m^3.
  double Volume() const;
  // Every vertex transformed by X (for posing and exporting).
  MeshSet Transformed(const Eigen::Isometry3d& X) const;
};

double SignedVolume(const TriangleMesh& mesh);

// Appends `other`'s parts.
void Append(MeshSet* set, const MeshSet& other);

}  // namespace safecell::twin
