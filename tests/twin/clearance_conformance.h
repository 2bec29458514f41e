#pragma once
// The shared parts of the clearance conformance suite
// (clearance_conformance_*_test.cc, clearance_cell_test.cc): the test shapes
// with their signed distance functions, the cases in a canonical frame, the
// Conformance fixture (TEST_P over both backends, instantiated once, in
// clearance_conformance_sphere_box_test.cc), the forked-child runner and the
// brute-force separating-axis gap, and the table of worst errors printed at
// the end of the run (one table for every file).
//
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
// closed-form family of the suite is exact for both backends (worst 2e-15 m in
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

#include <algorithm>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "twin/clearance_query.h"
#include "twin/shape_builder.h"

namespace safecell::twin::conformance {

using Eigen::Isometry3d;
using Eigen::Vector3d;

inline const std::string kRoot = SAFECELL_SOURCE_DIR;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Worst errors per family and backend, printed once at the end ----

struct Worst {
  double distance = 0.0, witness = 0.0, normal = 0.0;
  int cases = 0, unknown = 0;  // answers, and of them reported unknown
};
inline std::map<std::string, std::map<std::string, Worst>>& WorstTable() {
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
// One environment for the whole executable (an inline variable: one instance).
[[maybe_unused]] inline ::testing::Environment* const kPrintWorst = ::testing::AddGlobalTestEnvironment(new PrintWorst);

// ---- Shapes with their signed distance functions ----

struct TestShape {
  ConvexShape shape;
  std::function<double(const Vector3d& p_S)> sdf;  // < 0 inside, 0 on the surface
};

inline TestShape Sphere(double r) {
  return {ConvexShape::Sphere(r), [r](const Vector3d& p) { return p.norm() - r; }};
}

inline double BoxSdf(const Vector3d& h, const Vector3d& p) {
  const Vector3d q = p.cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

inline TestShape Box(const Vector3d& h) { return {ConvexShape::Box(h), [h](const Vector3d& p) { return BoxSdf(h, p); }}; }

// A polytope's distance to its surface: the largest plane distance is exact
// on and inside the surface, and 0 only on it.
inline double HullSdf(const TriangleMesh& m, const Vector3d& p) {
  double d = -kInf;
  for (const auto& t : m.triangles) {
    const Vector3d& v0 = m.vertices[static_cast<size_t>(t(0))];
    const Vector3d n =
        (m.vertices[static_cast<size_t>(t(1))] - v0).cross(m.vertices[static_cast<size_t>(t(2))] - v0).normalized();
    d = std::max(d, n.dot(p - v0));
  }
  return d;
}

inline TestShape Hull(const TriangleMesh& m) {
  return {ConvexShape::Hull(m), [m](const Vector3d& p) { return HullSdf(m, p); }};
}
inline TestShape BoxHull(const Vector3d& h) { return Hull(MakeBox("box", h, Isometry3d::Identity())); }

inline TestShape Capsule(double r, double hl) {
  return {ConvexShape::Capsule(r, hl), [r, hl](const Vector3d& p) {
            return (p - Vector3d(0, 0, std::clamp(p.z(), -hl, hl))).norm() - r;
          }};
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

inline Isometry3d RandomPose(std::mt19937& rng, double extent) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-extent, extent);
  Isometry3d X = Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  X.translation() = Vector3d(u(rng), u(rng), u(rng));
  return X;
}

inline Vector3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Vector3d(g(rng), g(rng), g(rng)).normalized();
}

inline Isometry3d Rotation(double angle, const Vector3d& axis) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return X;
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

inline double Uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// Gaps of every family: apart 5 cm and 1 mm, touching, overlapping 1 mm
// and 10 cm.
inline constexpr double kGaps[] = {0.05, 1e-3, 0.0, -1e-3, -0.1};
inline std::string Gap(double g) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%+g mm", g * 1e3);
  return buf;
}

// Tolerances.
// Exact: both backends solve these in closed form, by GJK (Bullet on the
// shapes' cores, inside their margins) or by EPA on polytopes, to rounding
// (measured worst 7e-16 m, normals 1e-12). 1e-9 m leaves room for the
// rotations of the world poses and the hull recentring.
inline constexpr Tolerance kExact{1e-9, 1e-9, 1e-8};

// ---- Queries in a forked child, and the brute-force separating-axis gap ----

// (Used by the resting bodies and the cell: each query in a forked child, so
// that an abort in a library fails the test instead of killing the suite.)

// Runs `queries` in a forked child, which writes each answer (a few doubles)
// to a pipe as soon as it has it. Returns the answers; `how` says how the
// child ended if not normally, and the answers then stop at the case that
// killed it.
inline std::vector<std::vector<double>> RunInChild(
    size_t values_per_answer, const std::function<void(const std::function<void(std::vector<double>)>&)>& queries,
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
inline double SatGap(const TriangleMesh& a, const Isometry3d& X_a, const TriangleMesh& b, const Isometry3d& X_b) {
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

}  // namespace safecell::twin::conformance
