// The clearance conformance suite (clearance_conformance.h), capsules and
// convex hulls, each family with its closed form, for both backends:
// capsule-capsule parallel and skew, a capsule over a box's face and across
// its edge (the primitive and its hull), a regular icosahedron against a
// sphere (vertex and face) and against another icosahedron, and a sphere
// against a facet of a tessellated 24-sided prism.

#include <cmath>
#include <string>

#include "tests/twin/clearance_conformance.h"

namespace safecell::twin::conformance {
namespace {

// A regular icosahedron of circumradius R, triangles outward.
TriangleMesh Icosahedron(double R) {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  m.name = "icosahedron";
  for (double s : {-1.0, 1.0}) {
    for (double t : {-1.0, 1.0}) {
      m.vertices.emplace_back(0, s, t * phi);
      m.vertices.emplace_back(s, t * phi, 0);
      m.vertices.emplace_back(t * phi, 0, s);
    }
  }
  for (auto& v : m.vertices) v = R * v.normalized();
  const int n = static_cast<int>(m.vertices.size());
  double e2 = kInf;  // squared edge length: the shortest vertex distance
  auto v = [&](int i) -> const Vector3d& { return m.vertices[static_cast<size_t>(i)]; };
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) e2 = std::min(e2, (v(i) - v(j)).squaredNorm());
  auto adjacent = [&](int i, int j) { return std::abs((v(i) - v(j)).squaredNorm() - e2) < 1e-9; };
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        if (!adjacent(i, j) || !adjacent(j, k) || !adjacent(i, k)) continue;
        const Vector3d c = v(i) + v(j) + v(k);
        const Vector3d nrm = (v(j) - v(i)).cross(v(k) - v(i));
        m.triangles.push_back(nrm.dot(c) > 0 ? Eigen::Vector3i(i, j, k) : Eigen::Vector3i(i, k, j));
      }
  return m;
}

// ---- Capsule-capsule ----

TEST_P(Conformance, CapsuleCapsuleParallelAndSkew) {
  for (int skew = 0; skew < 2; ++skew) {
    for (double g : kGaps) {
      Run(std::string(skew ? "capsule-capsule skew " : "capsule-capsule parallel ") + Gap(g), 30 + skew,
          kExact, [&](std::mt19937& rng) {
            const double ra = Uniform(rng, 0.08, 0.2), rb = Uniform(rng, 0.08, 0.2);
            const double la = Uniform(rng, 0.1, 0.4), lb = Uniform(rng, 0.1, 0.4);
            Case c;
            c.a = Capsule(ra, la);
            c.b = Capsule(rb, lb);
            if (!skew) {
              // Both along z, the segments' z ranges overlapping by half the
              // shorter: the distance is the axes' distance minus the radii
              // (any witness pair across the common stretch).
              const double z = Uniform(rng, -0.5, 0.5) * std::min(la, lb);
              c.X_CA.translation() = Vector3d(ra + rb + g, 0, z);
              c.nhat_C = Vector3d::UnitX();
            } else {
              // A along x at height h over B along y: the segments' closest
              // points are the origin and (0, 0, h) when both contain them.
              const double h = ra + rb + g;
              c.X_CA = Rotation(M_PI / 2, Vector3d::UnitY());  // z -> x
              c.X_CA.translation() = Vector3d(Uniform(rng, -0.5, 0.5) * la, 0, h);
              c.X_CB = Rotation(M_PI / 2, Vector3d::UnitX());  // z -> -y
              c.X_CB.translation() = Vector3d(0, Uniform(rng, -0.5, 0.5) * lb, 0);
              c.nhat_C = Vector3d::UnitZ();
              c.p_CA = Vector3d(0, 0, h - ra);
              c.p_CB = Vector3d(0, 0, rb);
            }
            // The segments stay apart (h > 0): depth = radii - segment distance.
            c.distance = g;
            return c;
          });
    }
  }
}

// ---- Capsule-box ----

TEST_P(Conformance, CapsuleBoxFaceAndEdge) {
  const double gaps[] = {0.05, 1e-3, 0.0, -1e-3, -0.05};  // the capsules' radii are 0.08 .. 0.2
  for (int edge = 0; edge < 2; ++edge) {
    for (int hull = 0; hull < 2; ++hull) {
      for (double g : gaps) {
        const std::string family = std::string(hull ? "capsule-hull(box) " : "capsule-box ") +
                                   (edge ? "edge " : "face ") + Gap(g);
        Run(family, 40 + edge, kExact, [&](std::mt19937& rng) {
          const Vector3d hb(Uniform(rng, 0.3, 0.5), Uniform(rng, 0.3, 0.5), Uniform(rng, 0.15, 0.4));
          const double r = Uniform(rng, 0.08, 0.2), l = Uniform(rng, 0.1, 0.3);
          Case c;
          c.a = Capsule(r, l);
          c.b = hull ? BoxHull(hb) : Box(hb);
          if (!edge) {
            // Tilted 20..70 deg from vertical over B's top face: its lower
            // end e (over the face) is the nearest, e - r z over e's foot.
            const double tilt = Uniform(rng, 20, 70) * M_PI / 180;
            const Vector3d axis(std::sin(tilt), 0, std::cos(tilt));
            const Vector3d e(Uniform(rng, -0.3, 0.3) * hb.x(), Uniform(rng, -0.3, 0.3) * hb.y(), hb.z() + r + g);
            c.X_CA.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
            c.X_CA.translation() = e + l * axis;
            c.nhat_C = Vector3d::UnitZ();
            c.p_CA = Vector3d(e.x(), e.y(), hb.z() + g);
            c.p_CB = Vector3d(e.x(), e.y(), hb.z());
          } else {
            // Across B's edge along y at (hb.x, y, hb.z): the capsule's axis
            // along (1, 0, -1)/sqrt(2) passes at s = r + g from the edge
            // along the bisector b = (1, 0, 1)/sqrt(2); along the axis the
            // distance to the box grows (sqrt(s^2 + t^2) in the edge's
            // region, (s + t)/sqrt(2) beyond), so the foot is the nearest.
            const Vector3d b = Vector3d(1, 0, 1).normalized();
            const Vector3d axis = Vector3d(1, 0, -1).normalized();
            const Vector3d q(hb.x(), Uniform(rng, -0.5, 0.5) * hb.y(), hb.z());
            const Vector3d foot = q + (r + g) * b;
            c.X_CA.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
            c.X_CA.translation() = foot + Uniform(rng, -0.5, 0.5) * l * axis;
            c.nhat_C = b;
            c.p_CA = q + g * b;
            c.p_CB = q;
          }
          c.distance = g;
          return c;
        });
      }
    }
  }
}

// ---- Convex hulls: an icosahedron vs a sphere, and vs another ----

// A regular icosahedron's vertex v and a face's centre f with its normal n
// (f = inradius n). A point along v from v is nearest to v (v's normal cone
// holds v's direction); along n from f nearest to f.
struct IcosaFeatures {
  TriangleMesh mesh;
  Vector3d vertex, face_centre, face_normal;
};
IcosaFeatures Icosa(std::mt19937& rng) {
  IcosaFeatures f;
  f.mesh = Icosahedron(Uniform(rng, 0.2, 0.4));
  const size_t vi = static_cast<size_t>(Uniform(rng, 0, 12)) % 12, ti = static_cast<size_t>(Uniform(rng, 0, 20)) % 20;
  f.vertex = f.mesh.vertices[vi];
  const auto& t = f.mesh.triangles[ti];
  f.face_centre = (f.mesh.vertices[static_cast<size_t>(t(0))] + f.mesh.vertices[static_cast<size_t>(t(1))] +
                   f.mesh.vertices[static_cast<size_t>(t(2))]) /
                  3.0;
  f.face_normal = f.face_centre.normalized();
  return f;
}

TEST_P(Conformance, HullVsSphere) {
  for (int face = 0; face < 2; ++face) {
    for (double g : kGaps) {
      Run(std::string("icosahedron-sphere ") + (face ? "face " : "vertex ") + Gap(g), 50 + face,
          kExact, [&](std::mt19937& rng) {
            const IcosaFeatures ico = Icosa(rng);
            const double r = Uniform(rng, 0.12, 0.25);
            const Vector3d q = face ? ico.face_centre : ico.vertex;
            const Vector3d n = face ? ico.face_normal : ico.vertex.normalized();
            Case c;
            c.a = Sphere(r);
            c.b = Hull(ico.mesh);
            c.X_CA.translation() = q + (r + g) * n;
            c.distance = g;
            c.nhat_C = n;
            c.p_CA = q + g * n;
            c.p_CB = q;
            return c;
          });
    }
  }
}

// A sphere against a lateral facet of a 24-sided prism (a tessellated hull
// of 48 vertices, as the generator's parts): facet k spans the angles
// 2 pi k/24 .. 2 pi (k+1)/24 at the apothem R cos(pi/24); the centre at
// apothem + r + g along the facet's normal, at mid-height, is nearest the
// facet's centre.
TEST_P(Conformance, SphereVsTessellatedPrismFacet) {
  for (double g : kGaps) {
    Run("sphere-prism24 facet " + Gap(g), 55, kExact, [&](std::mt19937& rng) {
      const double R = Uniform(rng, 0.1, 0.3), h = Uniform(rng, 0.1, 0.3), r = Uniform(rng, 0.12, 0.25);
      const int k = static_cast<int>(Uniform(rng, 0, 24)) % 24;
      const double phi = 2.0 * M_PI * (k + 0.5) / 24.0;
      const Vector3d n(std::cos(phi), std::sin(phi), 0.0);
      const Vector3d q = R * std::cos(M_PI / 24.0) * n;
      Case c;
      c.a = Sphere(r);
      c.b = Hull(MakeCylinder("prism", Vector3d(0, 0, -h), Vector3d(0, 0, h), R, R, 24));
      c.X_CA.translation() = q + (r + g) * n;
      c.distance = g;
      c.nhat_C = n;
      c.p_CA = q + g * n;
      c.p_CB = q;
      return c;
    });
  }
}

// Two equal icosahedra, same orientation (it is centrally symmetric, so A
// shows B's features mirrored): face to face along a face normal n (the
// faces are parallel and overlap in projection), vertex to vertex along v.
// Overlapping face to face by d: the Minkowski difference is the
// icosahedron doubled, the centres' offset lies d inside its face n and
// 2 r_in (1 - sqrt(5)/3) + d sqrt(5)/3 > d inside the neighbouring faces,
// so the depth is d along n. (Vertex to vertex the depth would be shared by
// the five faces around the vertex: no unique normal, not tested.)
TEST_P(Conformance, HullVsHull) {
  for (int vertex = 0; vertex < 2; ++vertex) {
    for (double g : kGaps) {
      if (vertex && g < 0) continue;
      // Bullet's EPA misjudges some of these overlaps (exactly parallel
      // faces: up to 2.7 cm too shallow, the normal 0.6 rad off, in about
      // one pose in five; btMinkowskiPenetrationDepthSolver and
      // btGjkEpaSolver2::SignedDistance do no better). The support-plane
      // check rejects every such answer: unknown (counted), never a wrong
      // clearance. FCL's EPA (libccd) is exact here.
      const bool bullet_epa_fails = GetParam() == ClearanceBackend::kBullet && !vertex && g < 0;
      Run(std::string("icosahedron-icosahedron ") + (vertex ? "vertex-vertex " : "face-face ") + Gap(g), 60 + vertex,
          kExact, [&](std::mt19937& rng) {
            const IcosaFeatures ico = Icosa(rng);
            Case c;
            c.a = Hull(ico.mesh);
            c.b = Hull(ico.mesh);
            if (vertex) {
              const Vector3d n = ico.vertex.normalized();
              c.X_CA.translation() = (2 * ico.vertex.norm() + g) * n;
              c.nhat_C = n;
              c.p_CA = ico.vertex + g * n;
              c.p_CB = ico.vertex;
            } else {
              const double inradius = ico.face_centre.norm();
              c.X_CA.translation() = (2 * inradius + g) * ico.face_normal;
              c.nhat_C = ico.face_normal;
            }
            c.distance = g;
            return c;
          },
          bullet_epa_fails);
    }
  }
}

}  // namespace
}  // namespace safecell::twin::conformance
