#include "twin/mesh.h"

namespace safecell::twin {

size_t MeshSet::num_triangles() const {
  size_t n = 0;
  for (const auto& p : parts) n += p.triangles.size();
  return n;
}

Eigen::AlignedBox3d MeshSet::BoundingBox() const {
  Eigen::AlignedBox3d box;
  for (const auto& p : parts)
    for (const auto& v : p.vertices) box.extend(v);
  return box;
}

double SignedVolume(const TriangleMesh& mesh) {
  double v = 0.0;
  for (const auto& t : mesh.triangles) {
    v += mesh.vertices[static_cast<size_t>(t(0))].dot(
        mesh.vertices[static_cast<size_t>(t(1))].cross(mesh.vertices[static_cast<size_t>(t(2))]));
  }
  return v / 6.0;
}

double MeshSet::Volume() const {
  double v = 0.0;
  for (const auto& p : parts) v += SignedVolume(p);
  return v;
}

MeshSet MeshSet::Transformed(const Eigen::Isometry3d& X) const {
  MeshSet out = *this;
  for (auto& p : out.parts)
    for (auto& v : p.vertices) v = X * v;
  return out;
}

void Append(MeshSet* set, const MeshSet& other) {
  set->parts.insert(set->parts.end(), other.parts.begin(), other.parts.end());
}

}  // namespace safecell::twin
