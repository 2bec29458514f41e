#pragma once
// Signed distances ("clearances") between rigid bodies made of convex
// shapes, behind one interface with two backends: FCL 0.7 (the reference)
// and Bullet's GJK/EPA (the cross-check). Eigen and std only: FCL and Bullet
// stay in clearance_fcl.cc and clearance_bullet.cc.
//
// Sign convention (as Drake's SignedDistancePair):
//   distance > 0  the bodies are apart by that much (m),
//   distance < 0  they overlap; -distance is the penetration depth, the
//                 length of the shortest translation of A that separates them,
//   distance = 0  they touch.
// A query that cannot be answered says so (valid = false, distance NaN); it
// is never turned into a large distance ("no contact" is a claim). Every
// answer of a backend is checked before it is returned (see
// SignedDistancePair): witnesses consistent with the distance and, where the
// direction is defined, on the shapes' supporting planes across it, so that
// the distance is the gap between the shapes along nhat_BA_W. No gap exceeds
// the true signed distance: a backend's error can make a clearance look
// smaller (or unknown), never larger by more than the tolerance.
//
// Not thread-safe: one ClearanceQuery per thread.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "twin/mesh.h"

namespace safecell::twin {

// Tolerances the results are checked against (and documented with).
// |p_WA - p_WB| must equal |distance| within kWitnessAbsTolerance +
// kWitnessRelTolerance * |distance|, or the result is invalid.
inline constexpr double kWitnessAbsTolerance = 1e-6;  // m
inline constexpr double kWitnessRelTolerance = 1e-6;
// Within this distance of touching the direction between the bodies is not
// well defined (the witness points coincide to within the tolerance above).
inline constexpr double kNhatMinDistance = 1e-6;  // m

enum class ShapeKind { kSphere, kBox, kCapsule, kConvexHull };

// One convex shape in its own frame S. Only the fields of `kind` are used.
struct ConvexShape {
  ShapeKind kind = ShapeKind::kSphere;
  double radius = 0.0;                                        // kSphere, kCapsule: m, > 0
  double half_length = 0.0;                                   // kCapsule: half the core segment, along S's z, m, >= 0
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();     // kBox: m, > 0, axes of S
  TriangleMesh hull;  // kConvexHull: closed, convex, counter-clockwise seen from outside

  static ConvexShape Sphere(double radius);
  static ConvexShape Box(const Eigen::Vector3d& half_extents);
  static ConvexShape Capsule(double radius, double half_length);
  static ConvexShape Hull(TriangleMesh mesh);
};

const char* ToString(ShapeKind kind);

// A shape posed in its body's frame B.
struct PosedShape {
  ConvexShape shape;
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
};

// The signed distance between bodies A and B and its witnesses.
//   p_WA - p_WB = distance * nhat_BA_W, within kWitnessAbsTolerance +
//   kWitnessRelTolerance * |distance| (checked on every result), and, when
//   nhat_well_defined, nhat_BA_W . p_WA = min over A of nhat_BA_W . p and
//   nhat_BA_W . p_WB = max over B of nhat_BA_W . p within the same tolerance.
// Separated: p_WA, p_WB are the closest points of A and B. Overlapping: p_WA
// is A's deepest point inside B, p_WB B's deepest point inside A; moving A by
// -distance * nhat_BA_W makes them touch. nhat_BA_W points from B towards A
// (the direction A should move to gain clearance), in both cases.
struct SignedDistancePair {
  int body_a = -1, body_b = -1;  // ids as registered
  double distance = std::numeric_limits<double>::quiet_NaN();  // m, signed (see above)
  Eigen::Vector3d p_WA = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d p_WB = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // Unit length whenever valid. Well defined only when |distance| >
  // kNhatMinDistance; otherwise (touching) it is some unit vector that the
  // backend chose and nhat_well_defined is false.
  Eigen::Vector3d nhat_BA_W = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool nhat_well_defined = false;
  // false: the query failed or involves a body without a finite pose; the
  // answer is unknown and every field above is NaN (ids are kept).
  bool valid = false;
};

enum class ClearanceBackend { kFcl, kBullet };
const char* ToString(ClearanceBackend backend);

// Why a query has no answer (each failure is counted by its reason).
enum class ClearanceFailure {
  kBadPose,          // a body's pose is not finite or not rigid
  kThrew,            // the backend threw
  kNoAnswer,         // the backend said it has none (e.g. touching cores, no direction)
  kNonFinite,        // a distance or witness that is not finite
  kOutOfBounds,      // a distance beyond what the bounding spheres allow (FCL's DBL_MAX for an unsupported pair)
  kWitnessDistance,  // |p_WA - p_WB| is not |distance|
  kWitnessPlane,     // the witnesses are not on the shapes' supporting planes across their direction
};
inline constexpr int kNumClearanceFailures = 7;
const char* ToString(ClearanceFailure reason);  // "bad_pose", "threw", ...

// One failed shape-pair query, with what it answered.
struct ClearanceFailureRecord {
  ClearanceFailure reason = ClearanceFailure::kNoAnswer;
  ClearanceBackend backend = ClearanceBackend::kFcl;
  int body_a = -1, body_b = -1;    // ids as registered (-1: the pose check of a group)
  int shape_a = -1, shape_b = -1;  // shape indices within the bodies
  double distance = std::numeric_limits<double>::quiet_NaN();     // what the backend answered, m
  double witness_gap = std::numeric_limits<double>::quiet_NaN();  // |p_WA - p_WB|, m
  double plane_error = std::numeric_limits<double>::quiet_NaN();  // the witnesses' worst offset from their supporting planes, m
  std::string what;                                               // the exception's message (kThrew)
  // e.g. "FCL: witnesses 0.0123 m apart for a distance of 0.0101 m (wo1/base_link #0 vs ps1 #0)".
  std::string Describe(const std::string& name_a, const std::string& name_b) const;
};

class ClearanceQuery {
 public:
  virtual ~ClearanceQuery() = default;

  virtual ClearanceBackend backend() const = 0;

  // Registers a body made of `shapes` (in its frame B) and returns its id
  // (0, 1, ... in order). Its pose starts as the identity. Throws
  // std::invalid_argument naming the body, the shape and the problem: an
  // empty or duplicate name, no shape, a non-positive size, a non-rigid or
  // non-finite X_BS, a hull that is not closed, not outward or not convex.
  virtual int AddBody(std::string name, std::vector<PosedShape> shapes) = 0;

  virtual int num_bodies() const = 0;
  // Throws std::out_of_range for an unknown id.
  virtual const std::string& name(int body) const = 0;
  // The id of the body called `name`, or -1.
  virtual int FindBody(const std::string& name) const = 0;

  // Poses body B in the world. A non-finite or non-rigid X_WB is accepted
  // and remembered: every query involving the body is then invalid (and
  // counted) until it is posed again. Throws std::out_of_range for an
  // unknown id.
  virtual void SetPose(int body, const Eigen::Isometry3d& X_WB) = 0;

  // The signed distance between two bodies (the minimum over their shape
  // pairs). Throws std::out_of_range for an unknown id and
  // std::invalid_argument for a == b.
  virtual SignedDistancePair ComputePair(int a, int b) = 0;

  // The minimum signed distance over all pairs (a in group_a, b in
  // group_b), found through a broadphase: only pairs that may be the
  // minimum reach the exact query. body_a of the result is in group_a.
  // Invalid when a pair that could have been the minimum failed (its ids
  // are given) or a body of either group has no finite pose (ids -1). Throws std::invalid_argument for an
  // empty group, a repeated id or a body in both groups,
  // std::out_of_range for an unknown id.
  virtual SignedDistancePair ComputeMinimum(const std::vector<int>& group_a, const std::vector<int>& group_b) = 0;

  // A second backend asked for every shape pair this one fails (its own
  // checks apply): the pair is unknown only when both fail. Must be set
  // before the first AddBody (the bodies are registered with both); it is
  // posed lazily, the two bodies of a failed pair at a time.
  virtual void SetFallback(std::unique_ptr<ClearanceQuery> fallback) = 0;
  virtual const ClearanceQuery* fallback() const = 0;

  // Counters since construction.
  // Exact shape-pair queries run (what the broadphase did not prune).
  virtual long pair_queries() const = 0;
  // Failed queries: shape-pair queries that threw, had no answer, or
  // answered a non-finite or implausible distance or witnesses that fail
  // the checks (see SignedDistancePair), and ComputePair/ComputeMinimum
  // calls refused for a non-finite pose.
  virtual long failures() const = 0;
  // Shape-pair queries that went to the backend's overlap path: FCL's
  // separating-axis computation, where GJK found the shapes touching or
  // overlapping or its distance could not be certified (see
  // clearance_fcl.cc); Bullet has none (0).
  virtual long overlap_queries() const = 0;
  // This backend's failures by reason (indexed by ClearanceFailure), the
  // fallback's answers to them, and the failures neither answered.
  virtual long failures(ClearanceFailure reason) const = 0;
  virtual long rescued() const = 0;
  virtual long unanswered() const = 0;
  // The failures neither backend answered since the last ClearFailureLog()
  // (at most 16 kept; this backend's record, then the fallback's, per pair).
  virtual const std::vector<ClearanceFailureRecord>& failure_log() const = 0;
  // This backend's failures the fallback answered since the last ClearFailureLog() (at most 16).
  virtual const std::vector<ClearanceFailureRecord>& rescue_log() const = 0;
  virtual void ClearFailureLog() = 0;
};

// The backend's query (twin/clearance_factory.cc: link safecell_clearance,
// which brings both backends' targets).
std::unique_ptr<ClearanceQuery> MakeClearanceQuery(ClearanceBackend backend);

}  // namespace safecell::twin
