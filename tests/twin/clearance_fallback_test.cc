// A shape pair the first backend fails is asked of the second; a clearance
// is unknown only when both fail, and every failure is counted by its
// reason and named with its pair and numbers.
#include <gtest/gtest.h>

#include "twin/clearance_query.h"
#include "twin/clearance_query_base.h"

namespace safecell::twin {
namespace {

// A backend whose narrow phase fails as told (no answer, or an answer whose
// witnesses disagree with its distance), for the fallback's tests.
class FailingQuery final : public internal::ClearanceQueryBase {
 public:
  enum class Mode { kNoAnswer, kBadWitnesses, kThrow };
  explicit FailingQuery(Mode mode) : mode_(mode) {}
  ClearanceBackend backend() const override { return ClearanceBackend::kFcl; }

 private:
  void OnBodyAdded(int) override {}
  void OnPoseChanged(int) override {}
  bool CalcShapeDistance(int, int, int, int, internal::RawDistance* out) override {
    switch (mode_) {
      case Mode::kNoAnswer:
        SetNoAnswerDetail("told to fail");
        return false;
      case Mode::kBadWitnesses:
        out->distance = 1.0;  // right, but its witnesses are 1.5 m apart
        out->p_WA = Eigen::Vector3d(2.5, 0, 0);
        out->p_WB = Eigen::Vector3d(1.0, 0, 0);
        return true;
      case Mode::kThrow:
        throw std::runtime_error("solver exploded");
    }
    return false;
  }
  Mode mode_;
};

// Two unit spheres 3 m apart: the distance is 1 m.
void AddSpheres(ClearanceQuery* q) {
  q->AddBody("a", {{ConvexShape::Sphere(1.0), Eigen::Isometry3d::Identity()}});
  q->AddBody("b", {{ConvexShape::Sphere(1.0), Eigen::Isometry3d::Identity()}});
  q->SetPose(1, Eigen::Isometry3d(Eigen::Translation3d(3.0, 0.0, 0.0)));
}

TEST(ClearanceFallback, APairTheFirstBackendFailsIsAnsweredByTheSecond) {
  for (const auto mode : {FailingQuery::Mode::kNoAnswer, FailingQuery::Mode::kBadWitnesses, FailingQuery::Mode::kThrow}) {
    FailingQuery q(mode);
    q.SetFallback(MakeClearanceQuery(ClearanceBackend::kBullet));
    AddSpheres(&q);
    ASSERT_EQ(q.fallback()->num_bodies(), 2);
    const SignedDistancePair r = q.ComputePair(0, 1);
    ASSERT_TRUE(r.valid);
    EXPECT_NEAR(r.distance, 1.0, 1e-6);
    EXPECT_EQ(q.failures(), 1);
    EXPECT_EQ(q.rescued(), 1);
    EXPECT_EQ(q.unanswered(), 0);
    const ClearanceFailure expected = mode == FailingQuery::Mode::kNoAnswer   ? ClearanceFailure::kNoAnswer
                                      : mode == FailingQuery::Mode::kThrow     ? ClearanceFailure::kThrew
                                                                                : ClearanceFailure::kWitnessDistance;
    EXPECT_EQ(q.failures(expected), 1) << ToString(expected);
    ASSERT_EQ(q.rescue_log().size(), 1u);
    EXPECT_EQ(q.rescue_log()[0].reason, expected);
    EXPECT_TRUE(q.failure_log().empty());
    // The fallback was posed for the pair: moving b moves its answer too.
    q.SetPose(1, Eigen::Isometry3d(Eigen::Translation3d(0.0, 5.0, 0.0)));
    EXPECT_NEAR(q.ComputePair(0, 1).distance, 3.0, 1e-6);
  }
}

TEST(ClearanceFallback, WithoutOneOrWhenBothFailThePairIsUnknownAndNamed) {
  FailingQuery q(FailingQuery::Mode::kBadWitnesses);
  AddSpheres(&q);
  const SignedDistancePair r = q.ComputePair(0, 1);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(q.unanswered(), 1);
  ASSERT_EQ(q.failure_log().size(), 1u);
  const ClearanceFailureRecord& f = q.failure_log()[0];
  EXPECT_EQ(f.reason, ClearanceFailure::kWitnessDistance);
  EXPECT_DOUBLE_EQ(f.distance, 1.0);
  EXPECT_DOUBLE_EQ(f.witness_gap, 1.5);
  const std::string text = f.Describe("a", "b");
  EXPECT_NE(text.find("witnesses 1.5 m apart for a distance of 1 m"), std::string::npos) << text;
  EXPECT_NE(text.find("a #0 vs b #0"), std::string::npos) << text;
  q.ClearFailureLog();
  EXPECT_TRUE(q.failure_log().empty());

  // Both fail: the second's record follows the first's.
  FailingQuery both(FailingQuery::Mode::kNoAnswer);
  auto second = std::make_unique<FailingQuery>(FailingQuery::Mode::kThrow);
  both.SetFallback(std::move(second));
  AddSpheres(&both);
  EXPECT_FALSE(both.ComputePair(0, 1).valid);
  ASSERT_EQ(both.failure_log().size(), 2u);
  EXPECT_EQ(both.failure_log()[0].reason, ClearanceFailure::kNoAnswer);
  EXPECT_EQ(both.failure_log()[0].what, "told to fail");
  EXPECT_EQ(both.failure_log()[1].reason, ClearanceFailure::kThrew);
  EXPECT_EQ(both.failure_log()[1].what, "solver exploded");
  EXPECT_EQ(both.fallback()->failures(ClearanceFailure::kThrew), 1);
}

TEST(ClearanceFallback, ABadPoseIsUnknownForBothAndSaysSo) {
  auto q = MakeClearanceQuery(ClearanceBackend::kFcl);
  q->SetFallback(MakeClearanceQuery(ClearanceBackend::kBullet));
  AddSpheres(q.get());
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  q->SetPose(0, bad);
  EXPECT_FALSE(q->ComputeMinimum({0}, {1}).valid);
  EXPECT_EQ(q->failures(ClearanceFailure::kBadPose), 1);
  EXPECT_EQ(q->unanswered(), 1);
  ASSERT_EQ(q->failure_log().size(), 1u);
  EXPECT_EQ(q->failure_log()[0].reason, ClearanceFailure::kBadPose);
}

TEST(ClearanceFallback, IsSetBeforeTheBodies) {
  auto q = MakeClearanceQuery(ClearanceBackend::kFcl);
  AddSpheres(q.get());
  EXPECT_THROW(q->SetFallback(MakeClearanceQuery(ClearanceBackend::kBullet)), std::logic_error);
}

}  // namespace
}  // namespace safecell::twin
