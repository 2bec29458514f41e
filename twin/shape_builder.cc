#include "twin/shape_builder.h"

#include <cmath>

namespace safecell::twin {
namespace {

// Unit vectors u, w orthogonal to axis a (right-handed u x w = a).
void Basis(const Eigen::Vector3d& a, Eigen::Vector3d* u, Eigen::Vector3d* w) {
  const Eigen::Vector3d ref = std::abs(a.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  *u = ref.cross(a).normalized();
  *w = a.cross(*u);
}

// Triangles of a surface of revolution around the axis from p0 to p1: rings
// of (axial position t in [0, 1] of |p1 - p0|, radius), poles closed.
TriangleMesh Revolve(const std::string& name, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                     const std::vector<std::pair<double, double>>& rings, int segments) {
  TriangleMesh m;
  m.name = name;
  const Eigen::Vector3d axis = p1 - p0;
  const double len = axis.norm();
  const Eigen::Vector3d a = axis / len;
  Eigen::Vector3d u, w;
  Basis(a, &u, &w);
  // Bottom pole, rings, top pole.
  m.vertices.push_back(p0 + a * (rings.front().first * len));
  for (const auto& [t, r] : rings) {
    for (int k = 0; k < segments; ++k) {
      const double phi = 2.0 * M_PI * k / segments;
      m.vertices.push_back(p0 + a * (t * len) + r * (std::cos(phi) * u + std::sin(phi) * w));
    }
  }
  m.vertices.push_back(p0 + a * (rings.back().first * len));
  const int bottom = 0, top = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [&](int i, int k) { return 1 + i * segments + (k % segments); };
  for (int k = 0; k < segments; ++k) m.triangles.emplace_back(bottom, ring(0, k + 1), ring(0, k));
  for (size_t i = 0; i + 1 < rings.size(); ++i) {
    const int ii = static_cast<int>(i);
    for (int k = 0; k < segments; ++k) {
      m.triangles.emplace_back(ring(ii, k), ring(ii, k + 1), ring(ii + 1, k + 1));
      m.triangles.emplace_back(ring(ii, k), ring(ii + 1, k + 1), ring(ii + 1, k));
    }
  }
  const int last = static_cast<int>(rings.size()) - 1;
  for (int k = 0; k < segments; ++k) m.triangles.emplace_back(top, ring(last, k), ring(last, k + 1));
  return m;
}

}  // namespace

Eigen::Isometry3d Translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << x, y, z;
  return X;
}

TriangleMesh MakeBox(const std::string& name, const Eigen::Vector3d& h, const Eigen::Isometry3d& X) {
  TriangleMesh m;
  m.name = name;
  for (int i = 0; i < 8; ++i) {
    m.vertices.push_back(X * Eigen::Vector3d((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
  }
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

TriangleMesh MakeCylinder(const std::string& name, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r0,
                          double r1, int segments) {
  return Revolve(name, p0, p1, {{0.0, r0}, {1.0, r1}}, segments);
}

TriangleMesh MakeCapsule(const std::string& name, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r,
                         int segments, int cap_rings) {
  const double len = (p1 - p0).norm();
  const Eigen::Vector3d a = (p1 - p0) / len;
  // Rings along the extended axis from p0 - r a to p1 + r a.
  const double total = len + 2.0 * r;
  std::vector<std::pair<double, double>> rings;
  for (int i = 1; i <= cap_rings; ++i) {
    const double th = M_PI / 2.0 * (1.0 - static_cast<double>(i) / cap_rings);  // from the pole to the equator
    rings.emplace_back((r - r * std::sin(th)) / total, r * std::cos(th));
  }
  for (int i = 0; i < cap_rings; ++i) {
    const double th = M_PI / 2.0 * static_cast<double>(i) / cap_rings;
    rings.emplace_back((r + len + r * std::sin(th)) / total, r * std::cos(th));
  }
  TriangleMesh m = Revolve(name, p0 - r * a, p1 + r * a, rings, segments);
  m.vertices.front() = p0 - r * a;
  m.vertices.back() = p1 + r * a;
  return m;
}

TriangleMesh MakeEllipsoid(const std::string& name, const Eigen::Vector3d& radii, const Eigen::Isometry3d& X,
                           int segments, int rings) {
  std::vector<std::pair<double, double>> rr;
  for (int i = 1; i < rings; ++i) {
    const double th = M_PI * static_cast<double>(i) / rings;  // polar angle from the bottom pole
    rr.emplace_back((1.0 - std::cos(th)) / 2.0, std::sin(th));
  }
  // A unit sphere along z, then scaled and posed.
  TriangleMesh m = Revolve(name, Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 1), rr, segments);
  m.vertices.front() = Eigen::Vector3d(0, 0, -1);
  m.vertices.back() = Eigen::Vector3d(0, 0, 1);
  for (auto& v : m.vertices) v = X * radii.cwiseProduct(v);
  return m;
}

TriangleMesh MakePrism(const std::string& name, const std::vector<Eigen::Vector2d>& xy, double z0, double z1,
                       const Eigen::Isometry3d& X) {
  TriangleMesh m;
  m.name = name;
  const int n = static_cast<int>(xy.size());
  for (const auto& p : xy) m.vertices.push_back(X * Eigen::Vector3d(p.x(), p.y(), z0));
  for (const auto& p : xy) m.vertices.push_back(X * Eigen::Vector3d(p.x(), p.y(), z1));
  for (int k = 1; k + 1 < n; ++k) {
    m.triangles.emplace_back(0, k + 1, k);          // bottom, facing -z
    m.triangles.emplace_back(n, n + k, n + k + 1);  // top, facing +z
  }
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    m.triangles.emplace_back(k, k1, n + k1);
    m.triangles.emplace_back(k, n + k1, n + k);
  }
  return m;
}

}  // namespace safecell::twin
