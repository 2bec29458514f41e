#pragma once
// What the two ClearanceQuery backends share (internal to twin/, not part of
// the public interface): the body registry and its checks, the poses, the
// bounding spheres, the check every narrow-phase answer goes through, and a
// broadphase by bounding-sphere lower bounds. A backend supplies the narrow
// phase of one shape pair and may replace the broadphase of ComputeMinimum.

#include <limits>
#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "twin/clearance_query.h"

namespace safecell::twin::internal {

// A box (along the axes of its frame F) and a sphere around the same
// centre, both enclosing a shape or a body, and where they are in the world.
struct BoundingVolume {
  Eigen::Vector3d center_F = Eigen::Vector3d::Zero();  // in F
  Eigen::Vector3d half_F = Eigen::Vector3d::Zero();    // the box's half extents along F's axes
  double radius = 0.0;                                 // the sphere's
  // Set by SetPose:
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WF = Eigen::Matrix3d::Identity();
  Eigen::Vector3d aabb_half_W = Eigen::Vector3d::Zero();  // the box's world AABB, about center_W

  void Pose(const Eigen::Isometry3d& X_WF);
};

// Lower bounds of the signed distance between what two volumes enclose
// (valid apart and overlapping): the spheres' (cheap), and the tight one:
// the largest of the spheres', the world AABBs' (their distance, or their
// largest gap along an axis when they overlap) and the boxes' gap along the
// centres' line.
// max over the shape S of u_S . p_S (its support function), in S.
inline double SupportS(const ConvexShape& s, const Eigen::Vector3d& u_S) {
  switch (s.kind) {
    case ShapeKind::kSphere:
      return s.radius * u_S.norm();
    case ShapeKind::kBox:
      return s.half_extents.dot(u_S.cwiseAbs());
    case ShapeKind::kCapsule:
      return s.half_length * std::abs(u_S.z()) + s.radius * u_S.norm();
    case ShapeKind::kConvexHull: {
      double h = -std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& v : s.hull.vertices) h = std::max(h, u_S.dot(v));
      return h;
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double SphereLowerBound(const BoundingVolume& a, const BoundingVolume& b);
double TightLowerBound(const BoundingVolume& a, const BoundingVolume& b);

// What a backend's narrow phase answers for one shape pair, before checks.
struct RawDistance {
  double distance = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d p_WA = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d p_WB = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // The backend's own direction from B to A, if it has one (NaN otherwise):
  // used only where the witnesses do not define it (|distance| small).
  Eigen::Vector3d nhat_BA_W = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

class ClearanceQueryBase : public ClearanceQuery {
 public:
  int AddBody(std::string name, std::vector<PosedShape> shapes) final;
  int num_bodies() const final { return static_cast<int>(bodies_.size()); }
  const std::string& name(int body) const final;
  int FindBody(const std::string& name) const final;
  void SetPose(int body, const Eigen::Isometry3d& X_WB) final;
  SignedDistancePair ComputePair(int a, int b) final;
  // The broadphase: body pairs, then their shape pairs, in increasing
  // order of their lower bounds (a heap). A pair enters with its spheres'
  // bound; when it comes up, its bound is tightened (the boxes', then for a
  // shape pair the gap between the shapes themselves along the centres'
  // line) and the pair put back. The exact query runs only on a pair whose
  // tightest bound is still below the best distance found.
  SignedDistancePair ComputeMinimum(const std::vector<int>& group_a, const std::vector<int>& group_b) final;
  long pair_queries() const final { return pair_queries_; }
  long failures() const final { return failures_; }
  long overlap_queries() const final { return overlap_queries_; }
  void SetFallback(std::unique_ptr<ClearanceQuery> fallback) final;
  const ClearanceQuery* fallback() const final { return fallback_.get(); }
  long failures(ClearanceFailure reason) const final { return failures_by_[static_cast<size_t>(reason)]; }
  long rescued() const final { return rescued_; }
  long unanswered() const final { return unanswered_; }
  const std::vector<ClearanceFailureRecord>& failure_log() const final { return failure_log_; }
  const std::vector<ClearanceFailureRecord>& rescue_log() const final { return rescue_log_; }
  void ClearFailureLog() final {
    failure_log_.clear();
    rescue_log_.clear();
  }

 protected:
  struct Shape {
    // As registered, except a hull: its vertices are moved so that S's
    // origin is the centre of their bounding box (X_BS compensates), which
    // keeps the GJK arithmetic near the origin.
    PosedShape posed;
    BoundingVolume bounds;  // in S, centred at S's origin
    Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  };
  struct Body {
    std::string name;
    std::vector<Shape> shapes;
    BoundingVolume bounds;  // in B, enclosing every shape's box and sphere
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    bool pose_ok = true;  // finite and rigid
  };

  // Backend hooks. OnBodyAdded builds the backend's shapes of bodies_[id]
  // (every shape already checked); OnPoseChanged follows a change to a
  // valid pose (Shape::X_WS updated).
  virtual void OnBodyAdded(int id) = 0;
  virtual void OnPoseChanged(int id) = 0;
  // The narrow phase of shape sa of body a and shape sb of body b, both
  // posed validly. Returns false when it has no answer; may throw.
  virtual bool CalcShapeDistance(int a, int sa, int b, int sb, RawDistance* out) = 0;

  // The checks every narrow-phase answer must pass: finite, within the
  // bounding spheres' bounds, witnesses as far apart as the distance says
  // and (unless touching) on the shapes' supporting planes across their
  // direction. A backend may use it to choose between solvers.
  bool IsConsistent(int a, int sa, int b, int sb, const RawDistance& raw, ClearanceFailureRecord* why = nullptr) const;
  // The narrow phase through IsConsistent (and the counters): unknown
  // (ids kept, NaN) unless it passes or the fallback answers.
  SignedDistancePair CalcCheckedShapeDistance(int a, int sa, int b, int sb);
  // This backend's own answer, without the fallback; `why` says why not.
  SignedDistancePair CalcOwnShapeDistance(int a, int sa, int b, int sb, ClearanceFailureRecord* why);

  // Why CalcShapeDistance just returned false, in words (for the failure record).
  void SetNoAnswerDetail(std::string detail) { no_answer_detail_ = std::move(detail); }
  // Counts one shape-pair query that went to the backend's overlap path.
  void CountOverlapQuery() { ++overlap_queries_; }

  // Throws for unknown ids, empty groups, repeats and overlaps.
  void CheckGroups(const char* function, const std::vector<int>& group_a, const std::vector<int>& group_b) const;
  // True if every body of both groups has a valid pose; otherwise counts
  // one failure and returns false.
  bool CheckPoses(const std::vector<int>& group_a, const std::vector<int>& group_b);
  // Counts a failure that no backend can answer (a bad pose) and logs it.
  void CountBadPose(int a, int b);
  // The answer when a query cannot be answered (ids kept, the rest NaN).
  static SignedDistancePair Unknown(int a, int b);
  const Body& body(int id) const { return bodies_[static_cast<size_t>(id)]; }
  // A key for the ordered shape pair (shape sa of body a, shape sb of body
  // b), unique within this query: for the backends' warm starts.
  uint64_t PairKey(int a, int sa, int b, int sb) const {
    return (static_cast<uint64_t>(first_shape_[static_cast<size_t>(a)] + sa) << 32) |
           static_cast<uint64_t>(first_shape_[static_cast<size_t>(b)] + sb);
  }

 private:
  void CheckId(const char* function, int id) const;
  static double SupportLowerBound(const Shape& a, const Shape& b);
  // The result of a minimum search given the best valid pair found and
  // the smallest lower bound of a failed pair (+inf if none): unknown if
  // the failed pair could have been the minimum.
  static SignedDistancePair ResolveMinimum(const SignedDistancePair& best, double failed_bound, int failed_a,
                                           int failed_b);
  // The broadphase on checked groups with valid poses.
  SignedDistancePair ComputeMinimumUnchecked(const int* group_a, size_t na, const int* group_b, size_t nb);

  std::vector<Body> bodies_;
  std::vector<int> first_shape_;  // [body]: index of its first shape among all bodies' shapes
  int num_shapes_ = 0;
  std::unordered_map<std::string, int> by_name_;
  mutable std::vector<int> group_mark_;  // CheckGroups' scratch: [body] -> stamp * 2 + group
  mutable int group_stamp_ = 0;
  long pair_queries_ = 0;
  long failures_ = 0;
  long overlap_queries_ = 0;
  std::array<long, kNumClearanceFailures> failures_by_{};
  long rescued_ = 0, unanswered_ = 0;
  std::vector<ClearanceFailureRecord> failure_log_, rescue_log_;
  std::unique_ptr<ClearanceQuery> fallback_;
  std::string no_answer_detail_;
  static constexpr size_t kFailureLogSize = 16;

  // Scratch buffers of the default broadphase (kept to avoid allocations).
  struct Candidate {
    double lower_bound;
    int a, b;   // bodies, or shapes within a body pair
    int level;  // of lower_bound: 0 the spheres', 1 the boxes' (tight), 2 the shapes' own support gap
  };
  std::vector<Candidate> body_pairs_, shape_pairs_;
};

// The backends (clearance_fcl.cc, clearance_bullet.cc).
std::unique_ptr<ClearanceQuery> MakeFclClearanceQuery();
std::unique_ptr<ClearanceQuery> MakeBulletClearanceQuery();

}  // namespace safecell::twin::internal
