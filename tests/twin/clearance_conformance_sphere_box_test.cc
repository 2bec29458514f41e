// The clearance conformance suite (clearance_conformance.h), spheres and
// boxes, each family with its closed form, for both backends: sphere-sphere;
// a sphere in the face, edge and vertex regions of a box (the primitive and
// its hull) and a sphere's centre inside a box; box-box face-face, edge-edge
// and vertex-face contacts (primitives, hulls, a hull and a primitive); a
// cube's vertex against a box's edge, with exact ties. The Conformance suite
// is instantiated here, once, for the tests of every file.

#include <cmath>
#include <string>
#include <vector>

#include "tests/twin/clearance_conformance.h"

namespace safecell::twin::conformance {
namespace {

// A sphere's centre inside a box: Bullet's GJK on the cores cannot absorb
// the depth in the margin, and its EPA on the whole sphere puts the
// witnesses up to 2.7e-7 m off the surfaces (the distance exact to 4e-13);
// 1e-6 m is the run-time witness tolerance. FCL: EPA on the centre as a
// point, exact.
constexpr Tolerance kCoreInside{1e-9, 1e-6, 1e-8};

// The penetration depth of two overlapping boxes by the separating-axis
// theorem: the minimum translation of convex polyhedra is along a face
// normal of one or an edge-edge cross product, for boxes the 15 SAT axes.
// Used to confirm the closed forms of the overlapping box-box cases.
double BoxBoxDepth(const Vector3d& hA, const Isometry3d& X_A, const Vector3d& hB, const Isometry3d& X_B) {
  std::vector<Vector3d> axes;
  for (int i = 0; i < 3; ++i) {
    axes.push_back(X_A.linear().col(i));
    axes.push_back(X_B.linear().col(i));
    for (int j = 0; j < 3; ++j) {
      const Vector3d c = X_A.linear().col(i).cross(X_B.linear().col(j));
      if (c.norm() > 1e-9) axes.push_back(c.normalized());
    }
  }
  const Vector3d T = X_B.translation() - X_A.translation();
  double depth = kInf;
  for (const Vector3d& L : axes) {
    double rA = 0, rB = 0;
    for (int i = 0; i < 3; ++i) {
      rA += hA(i) * std::abs(L.dot(X_A.linear().col(i)));
      rB += hB(i) * std::abs(L.dot(X_B.linear().col(i)));
    }
    depth = std::min(depth, rA + rB - std::abs(T.dot(L)));
  }
  return depth;
}

// ---- Sphere-sphere ----

TEST_P(Conformance, SphereSphere) {
  for (double g : kGaps) {
    Run("sphere-sphere " + Gap(g), 1, kExact, [g](std::mt19937& rng) {
      Case c;
      const double ra = Uniform(rng, 0.15, 0.3), rb = Uniform(rng, 0.15, 0.3);
      const Vector3d u = RandomUnit(rng);
      c.a = Sphere(ra);
      c.b = Sphere(rb);
      c.X_CA.translation() = (ra + rb + g) * u;
      c.distance = g;
      c.nhat_C = u;
      c.p_CA = (rb + g) * u;
      c.p_CB = rb * u;
      return c;
    });
  }
}

// ---- Sphere-box: the sphere in the face, edge and vertex regions ----

// Sphere A in a Voronoi region of box B (half extents h): the box's nearest
// point q and the outward direction n (in the region's normal cone), then
// the centre at q + (r + g) n. The nearest point of B to the centre is q, so
// distance = g; for g > -r the centre is outside and the depth is r - |c - q|
// (a sphere is separated by moving its centre r away from the box).
Case SphereBoxCase(std::mt19937& rng, int region, double g, bool box_as_hull) {
  const Vector3d h(Uniform(rng, 0.15, 0.4), Uniform(rng, 0.15, 0.4), Uniform(rng, 0.15, 0.4));
  const double r = Uniform(rng, 0.12, 0.25);
  Vector3d s;  // signs of the region
  for (int i = 0; i < 3; ++i) s(i) = Uniform(rng, -1, 1) < 0 ? -1.0 : 1.0;
  Vector3d q, n;
  const int k = static_cast<int>(Uniform(rng, 0, 3)) % 3;  // the face's axis, or the edge's free axis
  if (region == 0) {  // face k
    for (int i = 0; i < 3; ++i) q(i) = Uniform(rng, -0.8, 0.8) * h(i);
    q(k) = s(k) * h(k);
    n = s(k) * Vector3d::Unit(k);
  } else if (region == 1) {  // the edge along axis k
    n.setZero();
    for (int i = 0; i < 3; ++i) {
      q(i) = s(i) * h(i);
      if (i != k) n(i) = s(i) * Uniform(rng, 0.2, 1.0);
    }
    q(k) = Uniform(rng, -0.8, 0.8) * h(k);
    n.normalize();
  } else {  // a vertex
    for (int i = 0; i < 3; ++i) {
      q(i) = s(i) * h(i);
      n(i) = s(i) * Uniform(rng, 0.2, 1.0);
    }
    n.normalize();
  }
  Case c;
  c.a = Sphere(r);
  c.b = box_as_hull ? BoxHull(h) : Box(h);
  c.X_CA.translation() = q + (r + g) * n;
  c.distance = g;
  c.nhat_C = n;
  c.p_CB = q;
  c.p_CA = q + g * n;
  return c;
}

TEST_P(Conformance, SphereBoxFaceEdgeVertex) {
  const char* regions[] = {"face", "edge", "vertex"};
  for (int box_as_hull = 0; box_as_hull < 2; ++box_as_hull) {
    for (int region = 0; region < 3; ++region) {
      for (double g : kGaps) {
        const std::string family = std::string(box_as_hull ? "sphere-hull(box) " : "sphere-box ") + regions[region] +
                                   " " + Gap(g);
        Run(family, 10 + region, kExact,
            [&](std::mt19937& rng) { return SphereBoxCase(rng, region, g, box_as_hull != 0); });
      }
    }
  }
}

// The sphere's centre inside the box, e below face k: the depth is r + e
// (the centre must leave through the nearest face and then r beyond it).
TEST_P(Conformance, SphereCentreInsideBox) {
  for (int box_as_hull = 0; box_as_hull < 2; ++box_as_hull) {
    Run(box_as_hull ? "sphere-hull(box) centre inside" : "sphere-box centre inside", 13, kCoreInside,
        [&](std::mt19937& rng) {
          const Vector3d h(Uniform(rng, 0.2, 0.4), Uniform(rng, 0.2, 0.4), Uniform(rng, 0.2, 0.4));
          const double r = Uniform(rng, 0.05, 0.2), e = Uniform(rng, 0.01, 0.05);
          const int k = static_cast<int>(Uniform(rng, 0, 3)) % 3;
          Vector3d q;
          for (int i = 0; i < 3; ++i) q(i) = Uniform(rng, -0.3, 0.3) * h(i);  // far from the other faces
          q(k) = h(k);
          Case c;
          c.a = Sphere(r);
          c.b = box_as_hull ? BoxHull(h) : Box(h);
          const Vector3d n = Vector3d::Unit(k);
          c.X_CA.translation() = q - e * n;
          c.distance = -(r + e);
          c.nhat_C = n;
          c.p_CB = q;
          c.p_CA = q - (e + r) * n;
          return c;
        });
  }
}

// ---- Box-box ----

// Three contacts between box A and box B (half extents ha, hb), each with
// its closed form; representations: primitives, hulls, or a hull and a
// primitive. Overlaps are confirmed by the separating-axis depth.
enum class BoxRep { kPrimitive, kHull, kHullVsPrimitive };
TestShape MakeBoxRep(const Vector3d& h, BoxRep rep, bool is_a) {
  if (rep == BoxRep::kPrimitive) return Box(h);
  if (rep == BoxRep::kHull) return BoxHull(h);
  return is_a ? BoxHull(h) : Box(h);
}

Case BoxBoxCase(std::mt19937& rng, int contact, double g, BoxRep rep) {
  Case c;
  Vector3d ha, hb;
  if (contact == 0) {
    // Face-face: A beside B's +x face, axis-aligned, offset in y and z by at
    // most 0.2 of the smaller half extent (the faces overlap in projection;
    // for an overlap the x axis is the one of least depth).
    ha = Vector3d(Uniform(rng, 0.15, 0.4), Uniform(rng, 0.15, 0.4), Uniform(rng, 0.15, 0.4));
    hb = Vector3d(Uniform(rng, 0.15, 0.4), Uniform(rng, 0.15, 0.4), Uniform(rng, 0.15, 0.4));
    const double y = Uniform(rng, -0.2, 0.2) * std::min(ha.y(), hb.y());
    const double z = Uniform(rng, -0.2, 0.2) * std::min(ha.z(), hb.z());
    c.X_CA.translation() = Vector3d(ha.x() + hb.x() + g, y, z);
    c.nhat_C = Vector3d::UnitX();  // witnesses: any pair across the common face patch
  } else if (contact == 1) {
    // Edge-edge, skew: A turned 45 deg about x (its lowest edge along x),
    // B turned 45 deg about y (its top edge along y); square cross-sections
    // a and b, so the edges lie a sqrt(2) below A's centre and b sqrt(2)
    // above B's. Shifts along the edges keep the crossing point on both.
    const double a = Uniform(rng, 0.15, 0.3), b = Uniform(rng, 0.15, 0.3);
    ha = Vector3d(Uniform(rng, 0.35, 0.5), a, a);
    hb = Vector3d(b, Uniform(rng, 0.35, 0.5), b);
    const double xa = Uniform(rng, -0.5, 0.5) * ha.x(), yb = Uniform(rng, -0.5, 0.5) * hb.y();
    c.X_CA = Rotation(M_PI / 4, Vector3d::UnitX());
    c.X_CA.translation() = Vector3d(xa, 0, std::sqrt(2.0) * (a + b) + g);
    c.X_CB = Rotation(M_PI / 4, Vector3d::UnitY());
    c.X_CB.translation() = Vector3d(0, yb, 0);
    c.nhat_C = Vector3d::UnitZ();
    c.p_CA = Vector3d(0, 0, std::sqrt(2.0) * b + g);
    c.p_CB = Vector3d(0, 0, std::sqrt(2.0) * b);
  } else {
    // Vertex-face: cube A (half a) turned so that its vertex (a, a, a)
    // points down (-z), a sqrt(3) below its centre, over B's top face,
    // within 0.1 of B's half extents of the centre (the vertex's cone stays
    // inside the face for a 10 cm overlap).
    const double a = Uniform(rng, 0.15, 0.3);
    ha = Vector3d::Constant(a);
    hb = Vector3d(Uniform(rng, 0.35, 0.5), Uniform(rng, 0.35, 0.5), Uniform(rng, 0.15, 0.4));
    const double x = Uniform(rng, -0.1, 0.1) * hb.x(), y = Uniform(rng, -0.1, 0.1) * hb.y();
    c.X_CA.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d(1, 1, 1).normalized(), -Vector3d::UnitZ())
                          .toRotationMatrix();
    c.X_CA.translation() = Vector3d(x, y, hb.z() + std::sqrt(3.0) * a + g);
    c.nhat_C = Vector3d::UnitZ();
    c.p_CA = Vector3d(x, y, hb.z() + g);
    c.p_CB = Vector3d(x, y, hb.z());
  }
  c.a = MakeBoxRep(ha, rep, true);
  c.b = MakeBoxRep(hb, rep, false);
  c.distance = g;
  if (g < 0) {
    const double sat = BoxBoxDepth(ha, c.X_CA, hb, c.X_CB);
    EXPECT_NEAR(-sat, g, 1e-12) << "the closed form of box-box contact " << contact << " is not the SAT depth";
  }
  return c;
}

// A cube's vertex against a box's edge, the nearest point of the edge its
// midpoint or anywhere along it. The edge along x at (y, z) = (hb.y, hb.z),
// the direction n = (0, cos t, sin t) in its normal cone; cube A (half a)
// turned so that its vertex (a, a, a) points along -n, a sqrt(3) from its
// centre. Found on the cell (load1's corner vs hand_r's edge, 1.06 m
// apart): libccd's GJK stopped at an end of the edge, whose support ties
// with the other end along n, 0.95 mm long; GJK_indep and Bullet are exact.
// Overlapping, the depth is the separating-axis one (and the normal not
// n: the vertex leaves through a face), so only the distance is checked.
Case VertexEdgeCase(std::mt19937& rng, double g, bool midpoint, bool hull) {
  const Vector3d hb(Uniform(rng, 0.05, 0.4), Uniform(rng, 0.05, 0.4), Uniform(rng, 0.05, 0.4));
  const double a = Uniform(rng, 0.05, 0.3), t = Uniform(rng, 20, 70) * M_PI / 180;
  const Vector3d q(midpoint ? 0.0 : Uniform(rng, -0.8, 0.8) * hb.x(), hb.y(), hb.z());
  const Vector3d n(0, std::cos(t), std::sin(t));
  Case c;
  c.X_CA.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d(1, 1, 1).normalized(), -n).toRotationMatrix();
  c.X_CA.translation() = q + (g + std::sqrt(3.0) * a) * n;
  c.a = hull ? BoxHull(Vector3d::Constant(a)) : Box(Vector3d::Constant(a));
  c.b = hull ? BoxHull(hb) : Box(hb);
  c.nhat_C = n;
  if (g >= 0) {
    c.distance = g;
    c.p_CA = q + g * n;
    c.p_CB = q;
  } else {
    c.distance = -BoxBoxDepth(Vector3d::Constant(a), c.X_CA, hb, c.X_CB);
    c.nhat_known = false;
  }
  return c;
}

TEST_P(Conformance, BoxVertexVsBoxEdgeWithTies) {
  for (int hull = 0; hull < 2; ++hull) {
    for (int midpoint = 0; midpoint < 2; ++midpoint) {
      for (int aligned = 0; aligned < 2; ++aligned) {
        for (double g : kGaps) {
          const std::string family = std::string(hull ? "hull(box)" : "box") + " vertex-edge " +
                                     (midpoint ? "midpoint " : "") + (aligned ? "aligned " : "") + Gap(g);
          // Exactly touching with exact ties (axis-aligned): FCL's libccd
          // returns NaN and GST_INDEP no distance in some poses; these were
          // unknown (1 of 60) until FCL's overlap path, which answers them
          // (exactly), so no unknown is allowed any more.
          Run(family, 25 + midpoint, kExact, [&](std::mt19937& rng) { return VertexEdgeCase(rng, g, midpoint, hull); },
              false, aligned != 0);
        }
      }
    }
  }
}

TEST_P(Conformance, BoxBoxFaceEdgeVertex) {
  const char* contacts[] = {"face-face", "edge-edge", "vertex-face"};
  const char* reps[] = {"box-box ", "hull(box)-hull(box) ", "hull(box)-box "};
  for (int rep = 0; rep < 3; ++rep) {
    for (int contact = 0; contact < 3; ++contact) {
      for (double g : kGaps) {
        Run(std::string(reps[rep]) + contacts[contact] + " " + Gap(g), 20 + contact, kExact,
            [&](std::mt19937& rng) { return BoxBoxCase(rng, contact, g, static_cast<BoxRep>(rep)); });
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, Conformance, ::testing::Values(ClearanceBackend::kFcl, ClearanceBackend::kBullet),
                         [](const ::testing::TestParamInfo<ClearanceBackend>& p) {
                           return std::string(ToString(p.param));
                         });

}  // namespace
}  // namespace safecell::twin::conformance
