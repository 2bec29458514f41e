// The clearance queries against brute force and against each other: for
// both backends, ComputeMinimum's broadphase on random scenes of many-shape
// bodies equals every shape pair's exact query (Conformance); and FCL and
// Bullet agree on random pairs of every kind of shape (ClearanceBackends).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tests/twin/clearance_conformance.h"

namespace safecell::twin::conformance {
namespace {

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

}  // namespace
}  // namespace safecell::twin::conformance
