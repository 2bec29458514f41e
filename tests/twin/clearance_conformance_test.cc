// One conformance suite for both ClearanceQuery backends (FCL, Bullet): the
// same analytic cases, each with its closed-form answer, under seeded random
// world poses (a rigid motion of the whole configuration changes neither the
// distance nor, in the moving frame, the witnesses). Every case runs in both
// orders (A, B) and (B, A). Then misuse, the failure semantics, the
// broadphase against brute force, and the two backends on the cell's meshes.
//
// Checked for every answer: valid; the distance and its sign; both witness
// points on their shape's surface (|signed distance function| at the point);
// the unique witnesses where the geometry has them; p_WA - p_WB =
// distance * nhat_BA_W; nhat_BA_W against the closed form where it is
// defined (|distance| > kNhatMinDistance).
//
// Findings on Debian 12 (FCL 0.7.0, libccd 2.1, Bullet 3.24 double), with
// the solvers chosen in twin/clearance_fcl.cc and clearance_bullet.cc: every
// closed-form family below is exact for both backends (worst 2e-15 m in
// distance, witnesses and normals to 1e-12), except Bullet's witnesses for
// a sphere's centre inside a box (2.7e-7 m) and Bullet's EPA on icosahedra
// overlapping face to face (3 of 120 answers wrong, all rejected: unknown).
// (FCL on an exactly touching vertex-edge contact with exact ties was
// unknown in 1 of 60 before its overlap path.) Then faces resting on faces,
// the FCL abort of the paper run (each query in a forked child): FCL exact
// (its overlap path: 1.5e-16 m on the cell's load and station; GJK's
// certified answers within 1e-9 m, 3.5e-10 seen), Bullet within 5.1e-9 m
// (5 of 3986 unknown). The suite prints the table of worst errors per
// family and backend at the end.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <set>
#include <optional>
#include <random>

#include "twin/cell_clearance.h"
#include "twin/clearance_query.h"
#include "twin/clearance_query_base.h"
#include "twin/human_avatar.h"
#include "twin/mesh_io.h"
#include "twin/shape_builder.h"
#include "tests/twin/two_robot_cell.h"

namespace safecell::twin {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

const std::string kRoot = SAFECELL_SOURCE_DIR;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Worst errors per family and backend, printed once at the end ----

struct Worst {
  double distance = 0.0, witness = 0.0, normal = 0.0;
  int cases = 0, unknown = 0;  // answers, and of them reported unknown
};
std::map<std::string, std::map<std::string, Worst>>& WorstTable() {
  static std::map<std::string, std::map<std::string, Worst>> table;
  return table;
}
class PrintWorst : public ::testing::Environment {
 public:
  void TearDown() override {
    if (WorstTable().empty()) return;
    std::printf("\n%-40s %-7s %6s %8s %11s %11s %11s\n", "case family", "backend", "cases", "unknown",
                "distance m", "witness m", "normal");
    for (const auto& [family, per] : WorstTable()) {
      for (const auto& [backend, w] : per) {
        std::printf("%-40s %-7s %6d %8d %11.2e %11.2e %11.2e\n", family.c_str(), backend.c_str(), w.cases, w.unknown,
                    w.distance, w.witness, w.normal);
      }
    }
  }
};
[[maybe_unused]] ::testing::Environment* const kPrintWorst = ::testing::AddGlobalTestEnvironment(new PrintWorst);

// ---- Shapes with their signed distance functions ----

struct TestShape {
  ConvexShape shape;
  std::function<double(const Vector3d& p_S)> sdf;  // < 0 inside, 0 on the surface
};

TestShape Sphere(double r) {
  return {ConvexShape::Sphere(r), [r](const Vector3d& p) { return p.norm() - r; }};
}

double BoxSdf(const Vector3d& h, const Vector3d& p) {
  const Vector3d q = p.cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

TestShape Box(const Vector3d& h) { return {ConvexShape::Box(h), [h](const Vector3d& p) { return BoxSdf(h, p); }}; }

// A polytope's distance to its surface: the largest plane distance is exact
// on and inside the surface, and 0 only on it.
double HullSdf(const TriangleMesh& m, const Vector3d& p) {
  double d = -kInf;
  for (const auto& t : m.triangles) {
    const Vector3d& v0 = m.vertices[static_cast<size_t>(t(0))];
    const Vector3d n =
        (m.vertices[static_cast<size_t>(t(1))] - v0).cross(m.vertices[static_cast<size_t>(t(2))] - v0).normalized();
    d = std::max(d, n.dot(p - v0));
  }
  return d;
}

TestShape Hull(const TriangleMesh& m) {
  return {ConvexShape::Hull(m), [m](const Vector3d& p) { return HullSdf(m, p); }};
}
TestShape BoxHull(const Vector3d& h) { return Hull(MakeBox("box", h, Isometry3d::Identity())); }

TestShape Capsule(double r, double hl) {
  return {ConvexShape::Capsule(r, hl), [r, hl](const Vector3d& p) {
            return (p - Vector3d(0, 0, std::clamp(p.z(), -hl, hl))).norm() - r;
          }};
}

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

// ---- Cases in a canonical frame C ----

struct Case {
  TestShape a, b;
  Isometry3d X_CA = Isometry3d::Identity(), X_CB = Isometry3d::Identity();
  double distance = 0.0;
  Vector3d nhat_C = Vector3d::UnitZ();   // from B to A
  bool nhat_known = true;                // false: only the distance has a closed form (an overlap's SAT depth)
  std::optional<Vector3d> p_CA, p_CB;    // when the witnesses are unique
};

// Acceptance per family, each with its reason at the call site.
struct Tolerance {
  double distance, witness, normal;
};

Isometry3d RandomPose(std::mt19937& rng, double extent) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-extent, extent);
  Isometry3d X = Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  X.translation() = Vector3d(u(rng), u(rng), u(rng));
  return X;
}

Vector3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Vector3d(g(rng), g(rng), g(rng)).normalized();
}

Isometry3d Rotation(double angle, const Vector3d& axis) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return X;
}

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

class Conformance : public ::testing::TestWithParam<ClearanceBackend> {
 protected:
  std::unique_ptr<ClearanceQuery> Make() const { return MakeClearanceQuery(GetParam()); }

  // Runs `c` under the world pose T in both orders and checks everything.
  // With `unknown_allowed` a backend may answer "unknown" (and count it):
  // for cases it is known to get wrong, where the checks must catch it.
  void Check(const std::string& family, const Case& c, const Isometry3d& T, const Tolerance& tol,
             bool unknown_allowed = false) {
    for (int order = 0; order < 2; ++order) {
      const bool swap = order == 1;
      const TestShape& A = swap ? c.b : c.a;
      const TestShape& B = swap ? c.a : c.b;
      const Isometry3d X_WA = T * (swap ? c.X_CB : c.X_CA);
      const Isometry3d X_WB = T * (swap ? c.X_CA : c.X_CB);
      const Vector3d nhat_W = (swap ? -1.0 : 1.0) * (T.linear() * c.nhat_C);
      std::optional<Vector3d> p_WA, p_WB;
      if (c.p_CA) (swap ? p_WB : p_WA) = T * *c.p_CA;
      if (c.p_CB) (swap ? p_WA : p_WB) = T * *c.p_CB;

      auto q = Make();
      q->AddBody("A", {{A.shape, Isometry3d::Identity()}});
      q->AddBody("B", {{B.shape, Isometry3d::Identity()}});
      q->SetPose(0, X_WA);
      q->SetPose(1, X_WB);
      const SignedDistancePair r = q->ComputePair(0, 1);
      const std::string what = family + " (" + ToString(GetParam()) + (swap ? ", swapped" : "") +
                               ", expected distance " + std::to_string(c.distance) + ")";
      Worst& w = WorstTable()[family][ToString(GetParam())];
      ++w.cases;
      if (!r.valid && unknown_allowed) {
        ++w.unknown;
        EXPECT_EQ(q->failures(), 1) << what << ": an unknown answer is counted";
        continue;
      }
      ASSERT_TRUE(r.valid) << what;
      EXPECT_EQ(q->failures(), 0) << what;
      EXPECT_EQ(r.body_a, 0);
      EXPECT_EQ(r.body_b, 1);

      Worst err;
      err.distance = std::abs(r.distance - c.distance);
      err.witness = std::max(std::abs(A.sdf(X_WA.inverse() * r.p_WA)), std::abs(B.sdf(X_WB.inverse() * r.p_WB)));
      if (p_WA) err.witness = std::max(err.witness, (r.p_WA - *p_WA).norm());
      if (p_WB) err.witness = std::max(err.witness, (r.p_WB - *p_WB).norm());
      EXPECT_NEAR(r.nhat_BA_W.norm(), 1.0, 1e-9) << what;
      if (std::abs(c.distance) > 10 * kNhatMinDistance) {
        EXPECT_TRUE(r.nhat_well_defined) << what;
        if (c.nhat_known) err.normal = (r.nhat_BA_W - nhat_W).norm();
        EXPECT_EQ(r.distance > 0, c.distance > 0) << what << ": the sign";
      } else {
        // Touching: no witnesses define a direction, yet the backend's must
        // still be one that A gains clearance along (SignedDistancePair:
        // "the direction A should move"): 1 mm along it, A is apart.
        Isometry3d X_moved = X_WA;
        X_moved.translation() += 1e-3 * r.nhat_BA_W;
        q->SetPose(0, X_moved);
        const SignedDistancePair moved = q->ComputePair(0, 1);
        q->SetPose(0, X_WA);
        ASSERT_TRUE(moved.valid) << what;
        EXPECT_GT(moved.distance, 0.25e-3) << what << ": nhat " << r.nhat_BA_W.transpose();
      }
      EXPECT_LE(err.distance, tol.distance) << what << ": got " << r.distance;
      EXPECT_LE(err.witness, tol.witness) << what << ": p_WA " << r.p_WA.transpose() << ", p_WB "
                                          << r.p_WB.transpose();
      EXPECT_LE(err.normal, tol.normal) << what << ": nhat " << r.nhat_BA_W.transpose() << ", expected "
                                        << nhat_W.transpose();
      w.distance = std::max(w.distance, err.distance);
      w.witness = std::max(w.witness, err.witness);
      w.normal = std::max(w.normal, err.normal);
    }
  }

  // `make(rng)` gives a case; runs it under kPoses random world poses.
  // With `axis_aligned` the world poses are translations only (exact ties
  // between vertices survive, as in an axis-aligned cell).
  void Run(const std::string& family, int seed, const Tolerance& tol, const std::function<Case(std::mt19937&)>& make,
           bool unknown_allowed = false, bool axis_aligned = false) {
    std::mt19937 rng(static_cast<unsigned>(seed));
    for (int i = 0; i < kPoses; ++i) {
      const Case c = make(rng);
      Isometry3d T = RandomPose(rng, 3.0);
      if (axis_aligned) T.linear().setIdentity();
      Check(family, c, T, tol, unknown_allowed);
      if (HasFatalFailure()) return;
    }
  }

  static constexpr int kPoses = 30;
};

double Uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// Gaps of every family: apart 5 cm and 1 mm, touching, overlapping 1 mm
// and 10 cm.
const double kGaps[] = {0.05, 1e-3, 0.0, -1e-3, -0.1};
std::string Gap(double g) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%+g mm", g * 1e3);
  return buf;
}

// Tolerances.
// Exact: both backends solve these in closed form, by GJK (Bullet on the
// shapes' cores, inside their margins) or by EPA on polytopes, to rounding
// (measured worst 7e-16 m, normals 1e-12). 1e-9 m leaves room for the
// rotations of the world poses and the hull recentring.
constexpr Tolerance kExact{1e-9, 1e-9, 1e-8};
// A sphere's centre inside a box: Bullet's GJK on the cores cannot absorb
// the depth in the margin, and its EPA on the whole sphere puts the
// witnesses up to 2.7e-7 m off the surfaces (the distance exact to 4e-13);
// 1e-6 m is the run-time witness tolerance. FCL: EPA on the centre as a
// point, exact.
constexpr Tolerance kCoreInside{1e-9, 1e-6, 1e-8};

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

// ---- Resting face on face: the abort of the paper run ----

// The full paper run with FCL aborted the process (an assert compiled into
// libfcl.so: gjk_libccd-inl.h, ComputeVisiblePatch, isOutsidePolytopeFace)
// while load2 rested on station ps2 and the formation took its weight: the
// load's bottom face on the station's top face, coplanar to 3e-7 rad,
// 1e-8 .. 1e-7 m deep. libccd's EPA was reached through GST_LIBCCD signed
// distance. These cases, each query in a forked child (an abort then fails
// the test instead of killing the suite), reproduced it before the fix
// (FCL: the recorded paper poses and the tilted boxes and meshes aborted).

// Runs `queries` in a forked child, which writes each answer (a few doubles)
// to a pipe as soon as it has it. Returns the answers; `how` says how the
// child ended if not normally, and the answers then stop at the case that
// killed it.
std::vector<std::vector<double>> RunInChild(size_t values_per_answer,
                                            const std::function<void(const std::function<void(std::vector<double>)>&)>& queries,
                                            std::string* how) {
  how->clear();
  int fds[2];
  if (pipe(fds) != 0) {
    *how = "pipe() failed";
    return {};
  }
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    *how = "fork() failed";
    return {};
  }
  if (pid == 0) {
    close(fds[0]);
    const auto send = [&](std::vector<double> v) {
      v.resize(values_per_answer, std::numeric_limits<double>::quiet_NaN());
      const char* p = reinterpret_cast<const char*>(v.data());
      size_t left = v.size() * sizeof(double);
      while (left > 0) {
        const ssize_t n = write(fds[1], p, left);
        if (n <= 0) _exit(3);
        p += n;
        left -= static_cast<size_t>(n);
      }
    };
    try {
      queries(send);
    } catch (...) {
      _exit(4);
    }
    _exit(0);
  }
  close(fds[1]);
  std::vector<char> bytes;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) bytes.insert(bytes.end(), buf, buf + n);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) {
    *how = "the child process was killed by signal " + std::to_string(WTERMSIG(status)) +
           (WTERMSIG(status) == SIGABRT ? " (SIGABRT: an assert in a library)" : "");
  } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    *how = "the child process exited with status " + std::to_string(WEXITSTATUS(status)) +
           (WEXITSTATUS(status) == 4 ? " (an exception)" : "");
  }
  const size_t size = values_per_answer * sizeof(double);
  std::vector<std::vector<double>> answers(bytes.size() / size, std::vector<double>(values_per_answer));
  for (size_t i = 0; i < answers.size(); ++i) std::memcpy(answers[i].data(), bytes.data() + i * size, size);
  return answers;
}

// The brute-force separating-axis gap of two convex meshes (world poses):
// the largest min_A n.p - max_B n.p over every face normal of either and
// every cross product of an edge of each (no pruning): the signed distance
// when they touch or overlap, a lower bound of it when apart.
double SatGap(const TriangleMesh& a, const Isometry3d& X_a, const TriangleMesh& b, const Isometry3d& X_b) {
  std::vector<Vector3d> va, vb, axes, ea, eb;
  for (const auto& v : a.vertices) va.push_back(X_a * v);
  for (const auto& v : b.vertices) vb.push_back(X_b * v);
  const auto faces = [&](const TriangleMesh& m, const std::vector<Vector3d>& v, std::vector<Vector3d>* edges) {
    for (const auto& t : m.triangles) {
      const Vector3d &p0 = v[static_cast<size_t>(t(0))], &p1 = v[static_cast<size_t>(t(1))], &p2 = v[static_cast<size_t>(t(2))];
      axes.push_back((p1 - p0).cross(p2 - p0).normalized());
      edges->insert(edges->end(), {p1 - p0, p2 - p1, p0 - p2});
    }
  };
  faces(a, va, &ea);
  faces(b, vb, &eb);
  for (const Vector3d& x : ea)
    for (const Vector3d& y : eb) {
      const Vector3d c = x.cross(y);
      if (c.norm() > 1e-12 * x.norm() * y.norm()) axes.push_back(c.normalized());
    }
  double best = -kInf;
  for (const Vector3d& axis : axes) {
    for (const Vector3d& n : {axis, Vector3d(-axis)}) {
      double min_a = kInf, max_b = -kInf;
      for (const Vector3d& p : va) min_a = std::min(min_a, n.dot(p));
      for (const Vector3d& p : vb) max_b = std::max(max_b, n.dot(p));
      best = std::max(best, min_a - max_b);
    }
  }
  return best;
}

// One body (its parts, each a hull or a primitive) and its pose, with its
// meshes for the reference.
struct RestingBody {
  std::vector<ConvexShape> shapes;
  std::vector<TriangleMesh> meshes;  // the same solids as meshes
  Isometry3d X_W = Isometry3d::Identity();
};
struct RestingCase {
  std::string what;
  RestingBody top, bottom;
  // The expected signed distance and how close the answer must come to it.
  double distance = 0.0, tolerance = 1e-9;
  std::string family;  // for the table of worst errors
};

Isometry3d Tilt(double angle, const Vector3d& axis) { return Rotation(angle, axis); }

// Checks every case with the backend, in forked children (one per group of
// cases), both orders. The answers must be valid, as expected, with a unit
// normal along the faces' (z of the bottom body) where it is defined.
// Bullet's EPA misjudges some parallel-face overlaps (its answers are then
// rejected, unknown): for Bullet only the absence of an abort and, when
// valid, the distance within the run-time tolerance (kWitnessAbsTolerance).
void CheckResting(ClearanceBackend backend, const std::vector<RestingCase>& cases, size_t group, long* overlap_path) {
  for (size_t first = 0; first < cases.size(); first += group) {
    const size_t last = std::min(cases.size(), first + group);
    std::string how;
    const auto answers = RunInChild(
        9,
        [&](const std::function<void(std::vector<double>)>& send) {
          for (size_t i = first; i < last; ++i) {
            for (int order = 0; order < 2; ++order) {
              const RestingCase& c = cases[i];
              const RestingBody& A = order == 0 ? c.top : c.bottom;
              const RestingBody& B = order == 0 ? c.bottom : c.top;
              auto q = MakeClearanceQuery(backend);
              std::vector<PosedShape> sa, sb;
              for (const auto& s : A.shapes) sa.push_back({s, Isometry3d::Identity()});
              for (const auto& s : B.shapes) sb.push_back({s, Isometry3d::Identity()});
              q->AddBody("A", sa);
              q->AddBody("B", sb);
              q->SetPose(0, A.X_W);
              q->SetPose(1, B.X_W);
              const SignedDistancePair r = q->ComputePair(0, 1);
              send({r.valid ? 1.0 : 0.0, r.distance, r.nhat_BA_W.x(), r.nhat_BA_W.y(), r.nhat_BA_W.z(),
                    r.nhat_well_defined ? 1.0 : 0.0, static_cast<double>(q->overlap_queries()),
                    static_cast<double>(q->failures())});
            }
          }
        },
        &how);
    const size_t done = answers.size() / 2;
    EXPECT_TRUE(how.empty()) << ToString(backend) << ": " << how << ", at case '"
                             << cases[std::min(first + done, last - 1)].what << "'"
                             << (answers.size() % 2 ? " (swapped)" : "");
    for (size_t k = 0; k < answers.size(); ++k) {
      const RestingCase& c = cases[first + k / 2];
      const bool swapped = k % 2 == 1;
      const std::vector<double>& r = answers[k];
      const std::string what = std::string(ToString(backend)) + ", " + c.what + (swapped ? ", swapped" : "");
      *overlap_path += static_cast<long>(r[6]);
      Worst& w = WorstTable()[c.family][ToString(backend)];
      ++w.cases;
      if (r[0] == 0.0) {
        ++w.unknown;
        EXPECT_EQ(r[7], 1.0) << what << ": an unknown answer is counted";
        EXPECT_EQ(backend, ClearanceBackend::kBullet) << what << ": unknown";
        continue;
      }
      const double err = std::abs(r[1] - c.distance);
      w.distance = std::max(w.distance, err);
      // Bullet's GJK/EPA on nearly parallel faces: up to 5e-9 m off (seen);
      // the run-time tolerance applies.
      const double tolerance = backend == ClearanceBackend::kBullet ? std::max(c.tolerance, kWitnessAbsTolerance) : c.tolerance;
      EXPECT_LE(err, tolerance) << what << ": distance " << r[1] << ", expected " << c.distance;
      const Vector3d n(r[2], r[3], r[4]);
      EXPECT_NEAR(n.norm(), 1.0, 1e-9) << what;
      if (r[5] != 0.0) {
        // From B towards A: the bottom body's z for the top body, and back.
        const Vector3d z = c.bottom.X_W.linear().col(2) * (swapped ? -1.0 : 1.0);
        w.normal = std::max(w.normal, (n - z).norm());
        EXPECT_LT((n - z).norm(), 2e-6) << what << ": nhat " << n.transpose();
      }
    }
  }
  // Bullet may give up on a few (its EPA on parallel faces), never on many:
  // at most 1 % of a family's cases unknown (seen: 3 of 1,092), FCL none.
  std::set<std::string> families;
  for (const RestingCase& c : cases) families.insert(c.family);
  for (const auto& [family, per] : WorstTable()) {
    if (!families.count(family)) continue;
    const auto it = per.find(ToString(backend));
    if (it == per.end()) continue;
    if (backend == ClearanceBackend::kFcl) {
      EXPECT_EQ(it->second.unknown, 0) << family;
    } else {
      EXPECT_LE(100 * it->second.unknown, it->second.cases) << family << ": " << it->second.unknown << " unknown of "
                                                              << it->second.cases;
    }
  }
}

TEST_P(Conformance, BoxesRestingFaceOnFaceNeverAbortAndAreExact) {
  // Box A (half extents ha) on box B (hb, top face at z = 0), turned by
  // `yaw` about z and tilted by `tilt` about `axis` through A's centre, then
  // moved by dz along z; the whole under a world pose. A's footprint lies
  // well inside B's top face, so the distance is A's lowest vertex's z
  // (apart or overlapping: the depth along z is the least for these small
  // tilts). "flush": A's footprint is B's top face (edges and corners
  // coincide), no tilt: the distance is dz.
  const Vector3d ha(0.3, 0.2, 0.1), hb(0.5, 0.4, 0.1);
  std::mt19937 rng(70);
  const Isometry3d worlds[] = {Isometry3d::Identity(), Translation(-3.0, -1.8, 0.0), RandomPose(rng, 3.0)};
  const double dzs[] = {0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6};
  const double tilts[] = {0.0, 1e-12, 1e-9, 1e-7, 1e-6};
  const Vector3d axes[] = {Vector3d::UnitX(), Vector3d::UnitY(), Vector3d(1, 1, 0).normalized()};
  const char* reps[] = {"box", "hull(box)", "hull(box) on box"};
  std::vector<RestingCase> cases;
  for (int rep = 0; rep < 3; ++rep) {
    for (int flush = 0; flush < 2; ++flush) {
      const Vector3d h_top = flush ? Vector3d(hb.x(), hb.y(), ha.z()) : ha;
      for (size_t world = 0; world < 3; ++world) {
        for (double yaw : {0.0, 0.3}) {
          for (double tilt : tilts) {
            for (const Vector3d& axis : axes) {
              if (flush && (yaw != 0.0 || tilt != 0.0)) continue;
              if (tilt == 0.0 && axis != axes[0]) continue;
              for (double dz : dzs) {
                const Isometry3d T = worlds[world];
                RestingCase c;
                char buf[200];
                std::snprintf(buf, sizeof buf, "%s%s, world %zu, yaw %g, tilt %g about (%g %g %g), dz %g", reps[rep],
                              flush ? " flush" : "", world, yaw, tilt, axis.x(), axis.y(), axis.z(), dz);
                c.what = buf;
                const Isometry3d X_top = Translation(0, 0, h_top.z() + dz) * Tilt(tilt, axis) * Rotation(yaw, Vector3d::UnitZ());
                c.top.X_W = T * X_top;
                c.bottom.X_W = T * Translation(0, 0, -hb.z());
                c.top.meshes = {MakeBox("top", h_top, Isometry3d::Identity())};
                c.bottom.meshes = {MakeBox("bottom", hb, Isometry3d::Identity())};
                c.top.shapes = {rep == 0 ? ConvexShape::Box(h_top) : ConvexShape::Hull(c.top.meshes[0])};
                c.bottom.shapes = {rep == 1 ? ConvexShape::Hull(c.bottom.meshes[0]) : ConvexShape::Box(hb)};
                c.distance = kInf;
                for (const Vector3d& v : c.top.meshes[0].vertices) c.distance = std::min(c.distance, (X_top * v).z());
                if (flush) c.distance = dz;
                c.family = std::string("resting ") + reps[rep] + (flush ? " flush" : "");
                cases.push_back(c);
              }
            }
          }
        }
      }
    }
  }
  long overlap_path = 0;
  CheckResting(GetParam(), cases, 50, &overlap_path);
  if (GetParam() == ClearanceBackend::kFcl) {
    EXPECT_GT(overlap_path, 100) << "the overlap path should have been taken";
  }
  std::printf("%s: %zu resting box cases, %ld answers by the overlap path\n", ToString(GetParam()), 2 * cases.size(),
              overlap_path);
}

// The cell's meshes: load.obj (a triangular plate, its frame on its top
// face, 5 cm thick) on station.obj (pedestal and a 0.7 x 0.7 m top plate,
// top face at z = 0.8), as scenarios/paper.yaml poses them: ps2 at
// (-3, -1.8, 0), load2 at height 0.85, yaw 0. In float coordinates the
// load's bottom is 1.27e-8 m below the station's top. Then three poses of
// load2 recorded on the paper run at ticks that aborted, and tilts and
// offsets around the resting pose. The reference is the brute-force
// separating-axis gap (exact when they touch or overlap); apart and tilted,
// it bounds the distance from below by less than tilt x size (1e-6 m).
TEST_P(Conformance, TheLoadRestingOnItsStationNeverAbortsAndIsExact) {
  const MeshSet load = LoadMeshSet(kRoot + "/assets/meshes/cell/load.obj", "load");
  const MeshSet station = LoadMeshSet(kRoot + "/assets/meshes/cell/station.obj", "station");
  const Isometry3d X_WS = Translation(-3.0, -1.8, 0.0);
  auto make = [&](const std::string& what, const Isometry3d& X_WL) {
    RestingCase c;
    c.what = what;
    c.top.meshes = load.parts;
    c.bottom.meshes = station.parts;
    for (const auto& p : load.parts) c.top.shapes.push_back(ConvexShape::Hull(p));
    for (const auto& p : station.parts) c.bottom.shapes.push_back(ConvexShape::Hull(p));
    c.top.X_W = X_WL;
    c.bottom.X_W = X_WS;
    c.distance = kInf;
    for (const auto& a : load.parts)
      for (const auto& b : station.parts) c.distance = std::min(c.distance, SatGap(a, X_WL, b, X_WS));
    c.family = "load on station";
    return c;
  };
  std::vector<RestingCase> cases;
  cases.push_back(make("the paper's resting pose", Translation(-3.0, -1.8, 0.85)));
  EXPECT_NEAR(cases.back().distance, 0.85 - 0.0500000007 - 0.800000012, 1e-9) << "the meshes' float coordinates";
  // load2's X_WL at t = 47.246, 47.552 and 47.594 s (each tick aborted).
  const double recorded[3][12] = {
      {0.99999999999989486, 3.1328265355927187e-07, 3.3604967847607978e-07, -2.9999999453387973,
       -3.1328272385285618e-07, 0.99999999999992928, 2.0889441078901169e-07, -1.8000000103233202,
       -3.3604961303302679e-07, -2.0889451606750319e-07, 0.99999999999992173, 0.85000006493406066},
      {0.99999999999989542, 3.1010084783362987e-07, 3.3847285243790545e-07, -2.9999999471996293,
       -3.1010092000580536e-07, 0.99999999999992994, 2.1301923039984444e-07, -1.8000000093895447,
       -3.3847278638038765e-07, -2.1301933536048812e-07, 0.99999999999992006, 0.85000009715973546},
      {0.99999999999989331, 3.1329010479512928e-07, 3.4174193031011221e-07, -2.9999999467942855,
       -3.132901784172366e-07, 0.99999999999992872, 2.1499019006745415e-07, -1.800000009389825,
       -3.4174186295574631e-07, -2.1499029713170159e-07, 0.99999999999991851, 0.85000009681208522}};
  for (int k = 0; k < 3; ++k) {
    Isometry3d X = Isometry3d::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) X.matrix()(i, j) = recorded[k][4 * i + j];
    cases.push_back(make("the paper run's pose " + std::to_string(k), X));
  }
  const double dzs[] = {0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-7, -1e-7, 1e-6, -1e-6};
  const double tilts[] = {0.0, 1e-12, 1e-9, 1e-7, 3e-7, 1e-6};
  const Vector3d axes[] = {Vector3d::UnitX(), Vector3d::UnitY(), Vector3d(1, 1, 0).normalized()};
  for (double yaw : {0.0, 150.0}) {
    for (double tilt : tilts) {
      for (const Vector3d& axis : axes) {
        if (tilt == 0.0 && axis != axes[0]) continue;
        for (double dz : dzs) {
          char buf[160];
          std::snprintf(buf, sizeof buf, "yaw %g deg, tilt %g about (%g %g %g), dz %g", yaw, tilt, axis.x(), axis.y(),
                        axis.z(), dz);
          // Tilted about a point of its bottom face (as when a side is lifted).
          const Isometry3d X_WL = Translation(-3.0, -1.8, 0.85 + dz) * Translation(0.1, 0, -0.05) * Tilt(tilt, axis) *
                                  Translation(-0.1, 0, 0.05) * Rotation(yaw * M_PI / 180, Vector3d::UnitZ());
          RestingCase c = make(buf, X_WL);
          if (c.distance > 0.0 && tilt > 0.0) {  // the reference is a lower bound there
            c.tolerance = 1e-6;
            c.family = "load on station, apart and tilted";
          }
          cases.push_back(c);
        }
      }
    }
  }
  long overlap_path = 0;
  CheckResting(GetParam(), cases, 40, &overlap_path);
  if (GetParam() == ClearanceBackend::kFcl) {
    EXPECT_GT(overlap_path, 50) << "the overlap path should have been taken";
  }
  std::printf("%s: %zu load-on-station cases, %ld answers by the overlap path\n", ToString(GetParam()),
              2 * cases.size(), overlap_path);
}

// ---- Misuse ----

TEST_P(Conformance, NonFinitePoseMakesEveryQueryWithTheBodyUnknownAndIsCounted) {
  auto q = Make();
  const int a = q->AddBody("a", {{ConvexShape::Sphere(0.1), Isometry3d::Identity()}});
  const int b = q->AddBody("b", {{ConvexShape::Box(Vector3d(0.1, 0.2, 0.3)), Isometry3d::Identity()}});
  const int c = q->AddBody("c", {{ConvexShape::Capsule(0.1, 0.2), Isometry3d::Identity()}});
  q->SetPose(b, Translation(1, 0, 0));
  q->SetPose(c, Translation(0, 2, 0));
  ASSERT_TRUE(q->ComputePair(a, b).valid);
  Isometry3d bad = Translation(0, 0, 0);
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  q->SetPose(a, bad);
  const long before = q->failures();
  const SignedDistancePair r = q->ComputePair(a, b);
  EXPECT_FALSE(r.valid);
  EXPECT_TRUE(std::isnan(r.distance));  // never a large number
  EXPECT_TRUE(r.p_WA.array().isNaN().all());
  EXPECT_EQ(r.body_a, a);
  EXPECT_EQ(q->failures(), before + 1);
  EXPECT_FALSE(q->ComputeMinimum({a, c}, {b}).valid) << "a group with an unposed body is unknown";
  EXPECT_EQ(q->failures(), before + 2);
  EXPECT_TRUE(q->ComputePair(c, b).valid) << "bodies without the bad pose still answer";
  // A non-rigid pose is no pose either.
  Isometry3d scaled = Isometry3d::Identity();
  scaled.linear() *= 1.1;
  q->SetPose(a, scaled);
  EXPECT_FALSE(q->ComputePair(a, b).valid);
  q->SetPose(a, Translation(-1, 0, 0));
  const SignedDistancePair ok = q->ComputePair(a, b);
  ASSERT_TRUE(ok.valid) << "a body posed again answers again";
  EXPECT_NEAR(ok.distance, 2.0 - 0.1 - 0.1, 1e-9);
}

TEST_P(Conformance, UnknownIdsAndBadGroupsThrowNamingTheProblem) {
  auto q = Make();
  q->AddBody("a", {{ConvexShape::Sphere(0.1), Isometry3d::Identity()}});
  q->AddBody("b", {{ConvexShape::Sphere(0.1), Isometry3d::Identity()}});
  auto message = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const std::exception& e) {
      return e.what();
    }
    return "(no exception)";
  };
  EXPECT_THROW(q->SetPose(7, Isometry3d::Identity()), std::out_of_range);
  EXPECT_NE(message([&] { q->SetPose(7, Isometry3d::Identity()); }).find("body id 7 is unknown (2 bodies registered, ids 0..1)"),
            std::string::npos);
  EXPECT_THROW(q->ComputePair(0, -1), std::out_of_range);
  EXPECT_THROW(q->name(2), std::out_of_range);
  EXPECT_THROW(q->ComputePair(1, 1), std::invalid_argument);
  EXPECT_NE(message([&] { q->ComputePair(1, 1); }).find("body 1 ('b') given twice"), std::string::npos);
  EXPECT_THROW(q->ComputeMinimum({}, {1}), std::invalid_argument);
  EXPECT_NE(message([&] { q->ComputeMinimum({0}, {}); }).find("group_b is empty"), std::string::npos);
  EXPECT_NE(message([&] { q->ComputeMinimum({0, 1}, {1}); }).find("body 1 ('b') is in both groups"), std::string::npos);
  EXPECT_NE(message([&] { q->ComputeMinimum({0, 0}, {1}); }).find("body 0 ('a') appears twice in group_a"),
            std::string::npos);
  EXPECT_THROW(q->ComputeMinimum({0}, {5}), std::out_of_range);
  EXPECT_EQ(q->FindBody("b"), 1);
  EXPECT_EQ(q->FindBody("nobody"), -1);
  EXPECT_EQ(q->failures(), 0) << "misuse throws; it is not a failed query";
}

TEST_P(Conformance, BadShapesAreRejectedNamingTheBodyAndTheShape) {
  auto q = Make();
  auto message = [&](std::string name, std::vector<PosedShape> shapes) -> std::string {
    try {
      q->AddBody(std::move(name), std::move(shapes));
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(accepted)";
  };
  const Isometry3d I = Isometry3d::Identity();
  EXPECT_NE(message("s", {{ConvexShape::Sphere(-0.1), I}}).find("body 's', shape 0 (sphere): radius -0.1 must be"),
            std::string::npos);
  EXPECT_NE(message("b", {{ConvexShape::Sphere(0.1), I}, {ConvexShape::Box(Vector3d(0.1, 0, 0.1)), I}})
                .find("shape 1 (box): half extents"),
            std::string::npos);
  TriangleMesh open = MakeBox("lid", Vector3d(0.1, 0.1, 0.1), I);
  open.triangles.pop_back();
  EXPECT_NE(message("open", {{ConvexShape::Hull(open), I}}).find("shape 0 (convex hull 'lid'): the mesh it is not closed"),
            std::string::npos);
  TriangleMesh inward = MakeBox("inward", Vector3d(0.1, 0.1, 0.1), I);
  for (auto& t : inward.triangles) std::swap(t(1), t(2));
  EXPECT_NE(message("in", {{ConvexShape::Hull(inward), I}}).find("signed volume"), std::string::npos);
  TriangleMesh dented = MakeBox("dent", Vector3d(0.1, 0.1, 0.1), I);
  dented.vertices[7] *= 0.5;  // a corner pushed in
  EXPECT_NE(message("dent", {{ConvexShape::Hull(dented), I}}).find("not convex"), std::string::npos);
  Isometry3d nan_pose = I;
  nan_pose(0, 3) = std::numeric_limits<double>::infinity();
  EXPECT_NE(message("x", {{ConvexShape::Sphere(0.1), nan_pose}}).find("X_BS is not a finite rigid transform"),
            std::string::npos);
  EXPECT_NE(message("none", {}).find("body 'none' has no shape"), std::string::npos);
  q->AddBody("once", {{ConvexShape::Sphere(0.1), I}});
  EXPECT_NE(message("once", {{ConvexShape::Sphere(0.1), I}}).find("already registered (id 0)"), std::string::npos);
  EXPECT_EQ(q->num_bodies(), 1) << "a rejected body is not registered";
}

// ---- The broadphase against brute force ----

// Random scenes: group A of 4 bodies, group B of 5, each of 1..3 shapes
// (hulls of boxes, cylinders, ellipsoids and capsules from shape_builder,
// and the primitives), scattered in a 1.6 m cube so that some overlap.
// Brute force: every shape its own body in a second query, every pair.
TEST_P(Conformance, ComputeMinimumEqualsBruteForceOnRandomScenes) {
  std::mt19937 rng(70);
  long exact = 0, pairs = 0;
  int overlapping = 0;
  for (int scene = 0; scene < 200; ++scene) {
    auto q = Make();
    auto brute = Make();
    std::vector<int> group_a, group_b;
    std::vector<std::vector<int>> parts_a, parts_b;  // brute's ids per body
    for (int body = 0; body < 9; ++body) {
      std::vector<PosedShape> shapes;
      const int n = 1 + static_cast<int>(Uniform(rng, 0, 3)) % 3;
      for (int s = 0; s < n; ++s) {
        const Isometry3d X_BS = RandomPose(rng, 0.25);
        const double a = Uniform(rng, 0.05, 0.25), b = Uniform(rng, 0.05, 0.25), c = Uniform(rng, 0.05, 0.25);
        switch (static_cast<int>(Uniform(rng, 0, 7)) % 7) {
          case 0:
            shapes.push_back({ConvexShape::Hull(MakeBox("b", Vector3d(a, b, c), Isometry3d::Identity())), X_BS});
            break;
          case 1:
            shapes.push_back(
                {ConvexShape::Hull(MakeCylinder("c", Vector3d(0, 0, -a), Vector3d(0, 0, a), b, c, 12)), X_BS});
            break;
          case 2:
            shapes.push_back({ConvexShape::Hull(MakeEllipsoid("e", Vector3d(a, b, c), Isometry3d::Identity(), 10, 6)),
                              X_BS});
            break;
          case 3:
            shapes.push_back({ConvexShape::Hull(MakeCapsule("k", Vector3d(0, 0, -a), Vector3d(0, 0, a), b, 10, 3)),
                              X_BS});
            break;
          case 4:
            shapes.push_back({ConvexShape::Sphere(a), X_BS});
            break;
          case 5:
            shapes.push_back({ConvexShape::Box(Vector3d(a, b, c)), X_BS});
            break;
          default:
            shapes.push_back({ConvexShape::Capsule(a, b), X_BS});
            break;
        }
      }
      const Isometry3d X_WB = RandomPose(rng, 1.2);
      std::vector<int> parts;
      for (size_t s = 0; s < shapes.size(); ++s) {
        const int id = brute->AddBody(std::to_string(body) + "." + std::to_string(s), {{shapes[s].shape, Isometry3d::Identity()}});
        brute->SetPose(id, X_WB * shapes[s].X_BS);
        parts.push_back(id);
      }
      const int id = q->AddBody(std::to_string(body), std::move(shapes));
      q->SetPose(id, X_WB);
      (body < 4 ? group_a : group_b).push_back(id);
      (body < 4 ? parts_a : parts_b).push_back(parts);
    }
    const long before = q->pair_queries();
    const SignedDistancePair m = q->ComputeMinimum(group_a, group_b);
    exact += q->pair_queries() - before;
    double best = kInf;
    for (size_t i = 0; i < parts_a.size(); ++i)
      for (size_t j = 0; j < parts_b.size(); ++j)
        for (int pa : parts_a[i])
          for (int pb : parts_b[j]) {
            const SignedDistancePair r = brute->ComputePair(pa, pb);
            ASSERT_TRUE(r.valid) << "scene " << scene << ": " << brute->name(pa) << " / " << brute->name(pb);
            ++pairs;
            best = std::min(best, r.distance);
          }
    ASSERT_TRUE(m.valid) << "scene " << scene;
    // The same narrow phase on the same shapes: equal up to the rounding of
    // X_WB * X_BS composed in two ways.
    EXPECT_NEAR(m.distance, best, 1e-9) << "scene " << scene;
    if (std::abs(m.distance - best) < 1e-9) {
      // The pair it names has that distance (ties may name another pair).
      EXPECT_NEAR(q->ComputePair(m.body_a, m.body_b).distance, best, 1e-9) << "scene " << scene;
    }
    EXPECT_NE(std::find(group_a.begin(), group_a.end(), m.body_a), group_a.end());
    EXPECT_NE(std::find(group_b.begin(), group_b.end(), m.body_b), group_b.end());
    overlapping += best < 0 ? 1 : 0;
    EXPECT_EQ(q->failures(), 0);
  }
  EXPECT_GT(overlapping, 20) << "the scenes should include overlaps";
  EXPECT_LT(overlapping, 180) << "and separations";
  // The pruning works: far fewer exact queries than pairs.
  EXPECT_LT(static_cast<double>(exact), 0.35 * static_cast<double>(pairs)) << exact << " exact of " << pairs;
  std::printf("%s: %ld exact shape-pair queries for %ld pairs (%d of 200 scenes overlapping)\n",
              ToString(GetParam()), exact, pairs, overlapping);
}

// Random shapes of every kind (primitives, and the generator's tessellated
// hulls: ellipsoids, capsules, frusta) in random poses, apart or
// overlapping: no closed form, but the two backends must agree (both exact
// on polytopes, on cores and on GJK inside the margins), within 1e-9 m.
TEST(ClearanceBackends, FclAndBulletAgreeOnRandomPairsOfEveryKind) {
  std::mt19937 rng(90);
  auto random_shape = [&](int kind) {
    const double a = Uniform(rng, 0.05, 0.25), b = Uniform(rng, 0.05, 0.25), c = Uniform(rng, 0.05, 0.25);
    switch (kind) {
      case 0:
        return ConvexShape::Sphere(a);
      case 1:
        return ConvexShape::Box(Vector3d(a, b, c));
      case 2:
        return ConvexShape::Capsule(a, b);
      case 3:
        return ConvexShape::Hull(MakeEllipsoid("e", Vector3d(a, b, c), Isometry3d::Identity(), 20, 12));
      case 4:
        return ConvexShape::Hull(MakeCapsule("k", Vector3d(0, 0, -a), Vector3d(0, 0, a), b, 20, 5));
      default:
        return ConvexShape::Hull(MakeCylinder("f", Vector3d(0, 0, -a), Vector3d(0, 0, a), b, c, 24));
    }
  };
  int overlapping = 0, compared = 0;
  double worst = 0.0;
  for (int i = 0; i < 600; ++i) {
    const ConvexShape sa = random_shape(i % 6), sb = random_shape((i / 6) % 6);
    const Isometry3d X_WA = RandomPose(rng, 0.3), X_WB = RandomPose(rng, 0.3);
    SignedDistancePair r[2];
    for (int k = 0; k < 2; ++k) {
      auto q = MakeClearanceQuery(k == 0 ? ClearanceBackend::kFcl : ClearanceBackend::kBullet);
      q->AddBody("a", {{sa, Isometry3d::Identity()}});
      q->AddBody("b", {{sb, Isometry3d::Identity()}});
      q->SetPose(0, X_WA);
      q->SetPose(1, X_WB);
      r[k] = q->ComputePair(0, 1);
    }
    ASSERT_TRUE(r[0].valid) << "fcl, pair " << i << ": " << ToString(sa.kind) << " / " << ToString(sb.kind);
    ASSERT_TRUE(r[1].valid) << "bullet, pair " << i << ": " << ToString(sa.kind) << " / " << ToString(sb.kind);
    EXPECT_NEAR(r[0].distance, r[1].distance, 1e-9)
        << "pair " << i << ": " << ToString(sa.kind) << " / " << ToString(sb.kind);
    worst = std::max(worst, std::abs(r[0].distance - r[1].distance));
    overlapping += r[0].distance < 0 ? 1 : 0;
    ++compared;
  }
  EXPECT_GT(overlapping, 100);
  EXPECT_LT(overlapping, 500);
  std::printf("fcl vs bullet: %d random pairs (%d overlapping), worst difference %.2e m\n", compared, overlapping, worst);
}

INSTANTIATE_TEST_SUITE_P(Backends, Conformance, ::testing::Values(ClearanceBackend::kFcl, ClearanceBackend::kBullet),
                         [](const ::testing::TestParamInfo<ClearanceBackend>& p) {
                           return std::string(ToString(p.param));
                         });

// ---- The failure semantics, with a backend whose answers we choose ----

// Spheres only, exact, except the pairs told to fail (throw, NaN, DBL_MAX,
// witnesses that disagree with the distance).
class ScriptedBackend final : public internal::ClearanceQueryBase {
 public:
  enum class Fault { kNone, kThrow, kNaN, kHuge, kInconsistent, kNoAnswer };
  ClearanceBackend backend() const override { return ClearanceBackend::kFcl; }
  std::map<std::pair<int, int>, Fault> faults;

 private:
  void OnBodyAdded(int) override {}
  void OnPoseChanged(int) override {}
  bool CalcShapeDistance(int a, int sa, int b, int sb, internal::RawDistance* out) override {
    const Shape& A = body(a).shapes[static_cast<size_t>(sa)];
    const Shape& B = body(b).shapes[static_cast<size_t>(sb)];
    const Vector3d cA = A.X_WS.translation(), cB = B.X_WS.translation();
    const Vector3d n = (cA - cB).normalized();
    out->distance = (cA - cB).norm() - A.posed.shape.radius - B.posed.shape.radius;
    out->p_WA = cA - A.posed.shape.radius * n;
    out->p_WB = cB + B.posed.shape.radius * n;
    const auto it = faults.find({a, b});
    switch (it == faults.end() ? Fault::kNone : it->second) {
      case Fault::kNone:
        return true;
      case Fault::kThrow:
        throw std::logic_error("GJK did not converge");
      case Fault::kNaN:
        out->distance = std::numeric_limits<double>::quiet_NaN();
        return true;
      case Fault::kHuge:
        out->distance = std::numeric_limits<double>::max();  // FCL's answer to an unsupported pair
        return true;
      case Fault::kInconsistent:
        out->p_WA += 1e-4 * n;  // the witnesses 0.1 mm farther apart than the distance
        return true;
      case Fault::kNoAnswer:
        return false;
    }
    return false;
  }
};

// Spheres of radius 0.1 on the x axis: A = {0 at x 0, 1 at x 10}, B = {2 at
// x 0.5, 3 at x 20}. The minimum is pair (0, 2), 0.3 m.
std::unique_ptr<ScriptedBackend> Scripted() {
  auto q = std::make_unique<ScriptedBackend>();
  for (double x : {0.0, 10.0, 0.5, 20.0}) {
    const int id = q->AddBody("s" + std::to_string(q->num_bodies()), {{ConvexShape::Sphere(0.1), Isometry3d::Identity()}});
    q->SetPose(id, Translation(x, 0, 0));
  }
  return q;
}

TEST(ClearanceFailures, EveryKindOfBadAnswerIsUnknownAndCountedNeverALargeDistance) {
  using Fault = ScriptedBackend::Fault;
  for (Fault f : {Fault::kThrow, Fault::kNaN, Fault::kHuge, Fault::kInconsistent, Fault::kNoAnswer}) {
    auto q = Scripted();
    q->faults[{0, 2}] = f;
    const SignedDistancePair r = q->ComputePair(0, 2);
    EXPECT_FALSE(r.valid) << static_cast<int>(f);
    EXPECT_TRUE(std::isnan(r.distance)) << static_cast<int>(f);
    EXPECT_EQ(q->failures(), 1) << static_cast<int>(f);
    // The failed pair could have been the minimum of the groups: unknown,
    // not the minimum of the rest (10 - 0.5 - 0.2 = 9.3 m).
    const SignedDistancePair m = q->ComputeMinimum({0, 1}, {2, 3});
    EXPECT_FALSE(m.valid) << static_cast<int>(f);
    EXPECT_EQ(m.body_a, 0);
    EXPECT_EQ(m.body_b, 2);
  }
}

TEST(ClearanceFailures, AFailedPairThatCannotBeTheMinimumDoesNotSpoilIt) {
  auto q = Scripted();
  q->faults[{1, 2}] = ScriptedBackend::Fault::kThrow;  // 9.3 m apart, the minimum is 0.3 m
  SignedDistancePair m = q->ComputeMinimum({0, 1}, {2, 3});
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.distance, 0.3, 1e-12);
  EXPECT_EQ(q->failures(), 0) << "the broadphase never asked for the far pair";
  // Brought within reach (x 0.7: 0.2 - 0.2 = 0.0 m from body 2, bound below
  // the 0.3 m of the best) its failure makes the minimum unknown.
  q->SetPose(1, Translation(0.7, 0, 0));
  m = q->ComputeMinimum({0, 1}, {2, 3});
  EXPECT_FALSE(m.valid);
  EXPECT_EQ(q->failures(), 1);
}

// ---- The cell: both backends on the real meshes ----

class CellClearanceTest : public ::testing::Test, protected testing::TwoRobotCell {
 protected:
  CellClearanceTest() { world->SetHumanPose(far); }
  std::string Pair(const CellClearanceQuery& c, const SignedDistancePair& r) const {
    return c.BodyName(r.body_a) + " / " + c.BodyName(r.body_b);
  }
  // How far p_W is from the surface of world body `id` (its nearest part).
  double SurfaceDistance(int id, const Vector3d& p_W) const {
    const WorldBody& b = world->bodies()[static_cast<size_t>(id)];
    const Vector3d p_B = b.X_WB.inverse() * p_W;
    double d = kInf;
    for (const TriangleMesh& part : b.mesh.parts) d = std::min(d, std::abs(HullSdf(part, p_B)));
    return d;
  }

};

// The hand (a box, half extents 0.045 x 0.015 x 0.0945 m below its frame)
// beside the AGV's side face at x = 0.45 m: 1 cm apart, then 1 cm in. The
// meshes' float coordinates (~1e-7 m) bound the error.
TEST_F(CellClearanceTest, AHandBesideTheBaseAndDrivenIntoIt) {
  for (ClearanceBackend backend : {ClearanceBackend::kFcl, ClearanceBackend::kBullet}) {
    CellClearanceQuery cell(*world, backend);
    EXPECT_EQ(cell.num_robots(), 2);
    EXPECT_EQ(cell.num_loads(), 1);
    EXPECT_EQ(cell.query().num_bodies(), static_cast<int>(world->bodies().size()) - 1) << "all but the floor";
    for (double gap : {0.01, -0.01}) {
      world->SetHumanPose(Only(HumanPart::kHandR, Translation(0.45 + 0.045 + gap, 0.0, 0.31 + 0.0945)));
      cell.Update();
      const CellClearance c = cell.Compute();
      ASSERT_TRUE(c.all_valid()) << ToString(backend);
      ASSERT_EQ(c.robot_human.size(), 2u);
      const SignedDistancePair& r = c.robot_human[0];
      EXPECT_NEAR(r.distance, gap, 1e-6) << ToString(backend) << " " << Pair(cell, r);
      EXPECT_EQ(Pair(cell, r), "wo1/base_link / hand_r") << ToString(backend);
      EXPECT_NEAR(r.nhat_BA_W.x(), -1.0, 1e-6) << "from the hand towards the base";
      EXPECT_EQ(Pair(cell, c.human), Pair(cell, r));
      EXPECT_GT(c.robot_human[1].distance, 5.0);
      EXPECT_GT(c.load_human[0].distance, 5.0);
    }
  }
}

// Two persons (the second one 1.85 m tall, in the yellow vest): each
// robot's clearance per person, and the least of them; the parts carry the
// persons' names; Bullet reports no contact between the two persons.
TEST_F(CellClearanceTest, TwoPersonsEachHaveTheirOwnClearanceAndTheLeastIsTheRobots) {
  WorldSpec two = spec;
  two.persons = {{"ana", 1.75, Vest::kOrange}, {"ben", 1.85, Vest::kYellow}};
  CellWorld w2(model, {"wo1", "wo2"}, two);
  ASSERT_EQ(w2.num_persons(), 2);
  auto pose_robots = [&](CellWorld* w) {
    auto ws = model.MakeWorkspace();
    std::vector<Eigen::Isometry3d> X;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
    model.CalcLinkPoses(q, ws.get(), &X);
    w->SetRobotLinkPoses(0, X);
    q(0) = -6.0;
    model.CalcLinkPoses(q, ws.get(), &X);
    w->SetRobotLinkPoses(1, X);
  };
  pose_robots(&w2);
  for (ClearanceBackend backend : {ClearanceBackend::kFcl, ClearanceBackend::kBullet}) {
    CellClearanceQuery cell(w2, backend);
    ASSERT_EQ(cell.num_persons(), 2);
    // Ana's hand 3 cm from wo1's chassis, Ben's hand 2 cm from wo2's; then
    // both hands at each other (a person-person overlap is no contact kind).
    w2.SetHumanPose(0, Only(HumanPart::kHandR, Translation(0.45 + 0.045 + 0.03, 0.0, 0.31 + 0.0945)));
    const double k = 1.85 / 1.75;  // Ben's parts are scaled to his stature
    w2.SetHumanPose(1, Only(HumanPart::kHandR, Translation(-6.0 + 0.45 + 0.045 * k + 0.02, 0.0, 0.31 + 0.0945 * k)));
    cell.Update();
    const CellClearance c = cell.Compute();
    ASSERT_TRUE(c.all_valid()) << ToString(backend);
    ASSERT_EQ(c.robot_person.size(), 2u);
    ASSERT_EQ(c.robot_person[0].size(), 2u);
    EXPECT_NEAR(c.robot_person[0][0].distance, 0.03, 1e-6) << ToString(backend);
    EXPECT_NEAR(c.robot_person[1][1].distance, 0.02, 1e-6) << ToString(backend);
    EXPECT_GT(c.robot_person[0][1].distance, 4.5);
    EXPECT_GT(c.robot_person[1][0].distance, 4.5);
    EXPECT_EQ(c.robot_human[0].distance, c.robot_person[0][0].distance);
    EXPECT_EQ(c.robot_human[1].distance, c.robot_person[1][1].distance);
    EXPECT_NEAR(c.human.distance, 0.02, 1e-6);
    EXPECT_EQ(Pair(cell, c.robot_person[0][0]), "wo1/base_link / ana/hand_r");
    EXPECT_EQ(Pair(cell, c.human), "wo2/base_link / ben/hand_r");
    ASSERT_EQ(c.load_person[0].size(), 2u);
  }
  HumanPose ana = far, ben = far;
  ana[static_cast<size_t>(HumanPart::kHandR)] = Translation(3, 3, 1);
  ben[static_cast<size_t>(HumanPart::kHandR)] = Translation(3, 3, 1);
  w2.SetHumanPose(0, ana);
  w2.SetHumanPose(1, ben);
  for (const auto& k : w2.DetectContacts()) ADD_FAILURE() << ToString(k.kind);
}

TEST_F(CellClearanceTest, ALoadAndAStationClearance) {
  CellClearanceQuery cell(*world, ClearanceBackend::kFcl);
  // The load plate's top face is its frame's z = 0; the hand 1 cm above it.
  world->SetHumanPose(Only(HumanPart::kHandL, Translation(0, 10, 0.85 + 0.189 + 0.01)));
  // Robot 2's chassis 1 cm into the station's pedestal (as cell_world_test).
  Eigen::VectorXd q2 = Eigen::VectorXd::Zero(8);
  q2(0) = 10.0 - 0.2 - 0.45 + 0.01;
  PoseRobot(1, q2);
  cell.Update();
  const CellClearance c = cell.Compute();
  ASSERT_TRUE(c.all_valid());
  EXPECT_NEAR(c.load_human[0].distance, 0.01, 1e-3);
  EXPECT_EQ(Pair(cell, c.load_human[0]), "load1 / hand_l");
  ASSERT_EQ(c.robot_station.size(), 2u);
  EXPECT_NEAR(c.robot_station[1].distance, -0.01, 1e-6);
  EXPECT_EQ(Pair(cell, c.robot_station[1]), "wo2/base_link / ps1");
  EXPECT_GT(c.robot_station[0].distance, 8.0);
  ASSERT_EQ(c.load_station.size(), 1u);
  EXPECT_GT(c.load_station[0].distance, 9.0);
}

// The load resting on its station, as on the paper run (the pose at which
// FCL aborted there, moved to this cell's station): the clearance between
// them is computed (CellClearance::load_station) and must be valid, about
// 0, every tick. In a forked child: an abort fails the test.
TEST_F(CellClearanceTest, ALoadRestingOnItsStationIsValidAndNeverAborts) {
  WorldSpec resting = spec;
  resting.loads[0].X_WL = Translation(10, 0, 0.85);
  CellWorld cell_world(model, std::vector<std::string>{"wo1", "wo2"}, resting);
  auto ws = model.MakeWorkspace();
  std::vector<Isometry3d> X;
  model.CalcLinkPoses(Eigen::VectorXd::Zero(8), ws.get(), &X);
  cell_world.SetRobotLinkPoses(0, X);
  Eigen::VectorXd q2 = Eigen::VectorXd::Zero(8);
  q2(0) = -6.0;
  model.CalcLinkPoses(q2, ws.get(), &X);
  cell_world.SetRobotLinkPoses(1, X);
  cell_world.SetHumanPose(far);
  // load2 at t = 47.246 s on the paper run, relative to its station.
  Isometry3d X_paper = Isometry3d::Identity();
  X_paper.matrix() << 0.99999999999989486, 3.1328265355927187e-07, 3.3604967847607978e-07, -2.9999999453387973,
      -3.1328272385285618e-07, 0.99999999999992928, 2.0889441078901169e-07, -1.8000000103233202,
      -3.3604961303302679e-07, -2.0889451606750319e-07, 0.99999999999992173, 0.85000006493406066, 0, 0, 0, 1;
  const Isometry3d poses[] = {Translation(10, 0, 0.85), Translation(10, 0, 0) * Translation(3.0, 1.8, 0) * X_paper};
  const MeshSet load = LoadMeshSet(kRoot + "/assets/meshes/cell/load.obj", "load");
  const MeshSet station = LoadMeshSet(kRoot + "/assets/meshes/cell/station.obj", "station");
  for (ClearanceBackend backend : {ClearanceBackend::kFcl, ClearanceBackend::kBullet}) {
    for (const Isometry3d& X_WL : poses) {
      double expected = kInf;
      for (const auto& a : load.parts)
        for (const auto& b : station.parts) expected = std::min(expected, SatGap(a, X_WL, b, Translation(10, 0, 0)));
      std::string how;
      const auto answers = RunInChild(
          3,
          [&](const std::function<void(std::vector<double>)>& send) {
            cell_world.SetLoadPose(0, X_WL);
            CellClearanceQuery cell(cell_world, backend);
            const CellClearance c = cell.Compute();
            send({c.load_station[0].valid ? 1.0 : 0.0, c.load_station[0].distance, c.all_valid() ? 1.0 : 0.0});
          },
          &how);
      ASSERT_TRUE(how.empty()) << ToString(backend) << ": " << how;
      ASSERT_EQ(answers.size(), 1u);
      if (backend == ClearanceBackend::kBullet && answers[0][0] == 0.0) continue;  // its EPA on parallel faces: may be unknown
      EXPECT_EQ(answers[0][0], 1.0) << ToString(backend) << ": load_station is unknown";
      EXPECT_EQ(answers[0][2], 1.0) << ToString(backend) << ": a clearance is unknown";
      EXPECT_NEAR(answers[0][1], expected, backend == ClearanceBackend::kFcl ? 1e-9 : kWitnessAbsTolerance)
          << ToString(backend);
      EXPECT_LT(std::abs(expected), 1e-6) << "resting: touching";
    }
  }
}

// The operator setting off from seeded places around robot 1 (0.3 .. 1.5 m
// from its base's centre, any direction) with seeded arm configurations:
// FCL and Bullet agree on every clearance within 1e-6 m (both exact on
// polytopes: the conformance cases above).
TEST_F(CellClearanceTest, FclAndBulletAgreeOnTheCellsMeshes) {
  CellClearanceQuery fcl(*world, ClearanceBackend::kFcl), bullet(*world, ClearanceBackend::kBullet);
  std::mt19937 rng(5);
  int negative = 0, near = 0;
  for (int i = 0; i < 100; ++i) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
    for (int j = 0; j < model.num_joints(); ++j) {
      const JointInfo& joint = model.joints()[static_cast<size_t>(j)];
      if (j >= model.num_base_joints()) q(j) = Uniform(rng, 0.6 * joint.lower, 0.6 * joint.upper);
    }
    PoseRobot(0, q);
    OperatorScriptConfig script;
    const double bearing = Uniform(rng, -M_PI, M_PI), range = Uniform(rng, 0.3, 1.5);
    script.start = Eigen::Vector2d(range * std::cos(bearing), range * std::sin(bearing));
    script.actions.push_back({OperatorAction::Kind::kWalk, script.start + 2.0 * RandomUnit(rng).head<2>().normalized(),
                              1.0, 0.0, "walk"});
    const HumanAvatar avatar(script, 1.75);
    world->SetHumanPose(avatar.Pose(Uniform(rng, 0.0, 1.0)));
    fcl.Update();
    bullet.Update();
    const CellClearance a = fcl.Compute(), b = bullet.Compute();
    ASSERT_TRUE(a.all_valid()) << i;
    ASSERT_TRUE(b.all_valid()) << i;
    // Equal distances; each backend's witnesses on its pair's surfaces (they
    // may differ where the contact is flat). 1e-6 m: the meshes' float
    // coordinates leave coplanar triangles coplanar to ~1e-7 m.
    auto agree = [&](const SignedDistancePair& x, const SignedDistancePair& y, const char* what) {
      EXPECT_NEAR(x.distance, y.distance, 1e-6) << what << " " << i << ": " << Pair(fcl, x) << " vs " << Pair(bullet, y);
      for (const SignedDistancePair* r : {&x, &y}) {
        EXPECT_LT(SurfaceDistance(r->body_a, r->p_WA), 1e-6) << what << " " << i << " " << Pair(fcl, *r);
        EXPECT_LT(SurfaceDistance(r->body_b, r->p_WB), 1e-6) << what << " " << i << " " << Pair(fcl, *r);
      }
    };
    agree(a.human, b.human, "human");
    for (size_t r = 0; r < a.robot_human.size(); ++r) agree(a.robot_human[r], b.robot_human[r], "robot_human");
    for (size_t r = 0; r < a.robot_station.size(); ++r) agree(a.robot_station[r], b.robot_station[r], "robot_station");
    for (size_t l = 0; l < a.load_human.size(); ++l) agree(a.load_human[l], b.load_human[l], "load_human");
    negative += a.robot_human[0].distance < 0 ? 1 : 0;
    near += a.robot_human[0].distance < 0.3 ? 1 : 0;
  }
  std::printf("cell: %d of 100 poses with the operator inside robot 1, %d within 0.3 m\n", negative, near);
  EXPECT_GT(negative, 10) << "the poses should include overlaps";
  EXPECT_GT(near, 30) << "and near misses";
}

}  // namespace
}  // namespace safecell::twin
