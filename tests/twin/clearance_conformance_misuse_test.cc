// The clearance queries' bad input and failures: for both backends
// (Conformance), a non-finite or non-rigid pose, unknown ids and bad groups,
// and bad shapes, each rejected naming the problem; then the failure
// semantics, with a scripted backend whose answers we choose
// (ClearanceFailures): every kind of bad answer is unknown and counted, and
// a failed pair that cannot be the minimum does not spoil it.

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tests/twin/clearance_conformance.h"
#include "twin/clearance_query_base.h"

namespace safecell::twin::conformance {
namespace {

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

}  // namespace
}  // namespace safecell::twin::conformance
