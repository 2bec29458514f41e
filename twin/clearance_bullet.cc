// The Bullet backend of ClearanceQuery (the cross-check of FCL).
//
// Narrow phase: btGjkPairDetector (GJK on the shapes' cores, then the
// margins) with btGjkEpaPenetrationDepthSolver (EPA) when the cores overlap
// and btVoronoiSimplexSolver. Boxes and hulls get margin 0 (Bullet's default
// 0.04 m would round and inflate them by 4 cm). A sphere or a capsule keeps
// its radius as its margin: that is how Bullet represents them (the core is
// the centre or the segment; setMargin is ignored for capsules), not an
// inflation. The pair detector reports B's witness point, the normal from B
// to A and the signed distance: p_WA = p_WB + distance * nhat_BA_W.
// Found by the conformance suite: Bullet's EPA misjudges some overlaps of
// exactly parallel faces (icosahedra face to face: up to 2.7 cm too shallow,
// the normal 0.6 rad off; 1 pose in 5 in a probe, 3 of 120 in the suite;
// btMinkowskiPenetrationDepthSolver is worse); ClearanceQueryBase's
// support-plane check rejects those answers (unknown, counted). Two
// polytopes touching need the re-query below. GJK starts from the pair's
// last separating axis (warm start: the poses move little between ticks).
// Broadphase: ClearanceQueryBase's (sphere, box, support-gap bounds).

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <cmath>
#include <unordered_map>

#include "twin/clearance_query_base.h"

namespace safecell::twin::internal {

namespace {

// How far a touching pair is moved apart to find its witnesses (m).
constexpr double kTouchShift = 1e-3;

btVector3 ToBullet(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d FromBullet(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

btTransform ToBullet(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  return btTransform(btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                     ToBullet(Eigen::Vector3d(X.translation())));
}

class BulletClearanceQuery final : public ClearanceQueryBase {
 public:
  ClearanceBackend backend() const override { return ClearanceBackend::kBullet; }

 private:
  struct BulletShape {
    std::unique_ptr<btConvexShape> shape;
    btTransform X_WS;
  };

  void OnBodyAdded(int id) override;
  void OnPoseChanged(int id) override;
  bool CalcShapeDistance(int a, int sa, int b, int sb, RawDistance* out) override;
  // btGjkPairDetector on A posed at X_WA and B at its pose, starting from
  // `axis` (world) if given and leaving its last separating axis there.
  bool Gjk(const BulletShape& A, const btTransform& X_WA, const BulletShape& B, btPointCollector* result,
           btVector3* axis = nullptr);

  std::vector<std::vector<BulletShape>> shapes_;  // [body][shape]
  std::unordered_map<uint64_t, btVector3> axes_;   // GJK's last separating axis per shape pair (warm start)
  btVoronoiSimplexSolver simplex_;
  btGjkEpaPenetrationDepthSolver epa_;
};

void BulletClearanceQuery::OnBodyAdded(int id) {
  std::vector<BulletShape> out;
  for (const Shape& s : body(id).shapes) {
    const ConvexShape& c = s.posed.shape;
    BulletShape b;
    switch (c.kind) {
      case ShapeKind::kSphere:
        b.shape = std::make_unique<btSphereShape>(c.radius);  // margin = radius, by design
        break;
      case ShapeKind::kBox: {
        auto box = std::make_unique<btBoxShape>(ToBullet(c.half_extents));
        box->setMargin(0.0);  // keeps the half extents (btBoxShape moves its core by the margin change)
        b.shape = std::move(box);
        break;
      }
      case ShapeKind::kCapsule:
        // Along z; Bullet's height is the core segment's length, the
        // margin its radius.
        b.shape = std::make_unique<btCapsuleShapeZ>(c.radius, 2.0 * c.half_length);
        break;
      case ShapeKind::kConvexHull: {
        auto hull = std::make_unique<btConvexHullShape>();
        for (const auto& v : c.hull.vertices) hull->addPoint(ToBullet(v), false);
        hull->recalcLocalAabb();
        hull->setMargin(0.0);
        b.shape = std::move(hull);
        break;
      }
    }
    b.X_WS = ToBullet(s.X_WS);
    out.push_back(std::move(b));
  }
  shapes_.push_back(std::move(out));
}

void BulletClearanceQuery::OnPoseChanged(int id) {
  const Body& b = body(id);
  auto& bs = shapes_[static_cast<size_t>(id)];
  for (size_t i = 0; i < bs.size(); ++i) bs[i].X_WS = ToBullet(b.shapes[i].X_WS);
}

bool BulletClearanceQuery::Gjk(const BulletShape& A, const btTransform& X_WA, const BulletShape& B,
                               btPointCollector* result, btVector3* axis) {
  simplex_.reset();
  btGjkPairDetector gjk(A.shape.get(), B.shape.get(), &simplex_, &epa_);
  if (axis) gjk.setCachedSeparatingAxis(*axis);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = X_WA;
  input.m_transformB = B.X_WS;
  input.m_maximumDistanceSquared = BT_LARGE_FLOAT;  // always report, however far
  gjk.getClosestPoints(input, *result, nullptr);
  if (axis) {
    const btVector3& next = gjk.getCachedSeparatingAxis();
    if (std::isfinite(next.x()) && std::isfinite(next.y()) && std::isfinite(next.z()) && next.length2() > 0.0) {
      *axis = next;
    }
  }
  return result->m_hasResult;
}

bool BulletClearanceQuery::CalcShapeDistance(int a, int sa, int b, int sb, RawDistance* out) {
  const BulletShape& A = shapes_[static_cast<size_t>(a)][static_cast<size_t>(sa)];
  const BulletShape& B = shapes_[static_cast<size_t>(b)][static_cast<size_t>(sb)];
  btPointCollector result;
  auto [it, fresh] = axes_.try_emplace(PairKey(a, sa, b, sb), btVector3(0, 1, 0));  // Bullet's default start
  (void)fresh;
  if (!Gjk(A, A.X_WS, B, &result, &it->second)) return false;
  const double d = result.m_distance;
  if (std::abs(d) > kNhatMinDistance || A.shape->getMargin() > 0.0 || B.shape->getMargin() > 0.0) {
    const Eigen::Vector3d n = FromBullet(result.m_normalOnBInWorld);
    out->distance = d;
    out->nhat_BA_W = n;
    out->p_WB = FromBullet(result.m_pointInWorld);
    out->p_WA = out->p_WB + d * n;
    return true;
  }
  // Two polytopes (margins 0) touching: Bullet's distance is right, but its
  // normal is then its initial search axis (world x, whatever the poses:
  // measured) and its witness can be off the contact (0.13 m for boxes face
  // to face). (A sphere or capsule has its radius as margin: its core is
  // apart, and Bullet's answer is exact.) Moved
  // kTouchShift apart, the pair is an ordinary separated one: first along
  // the shapes' centres, then along the normal that gives; moved back, its
  // witnesses are on the contact and its normal is the contact's.
  Eigen::Vector3d u = FromBullet(A.X_WS.getOrigin() - B.X_WS.getOrigin());
  u = u.norm() > 0.0 ? Eigen::Vector3d(u.normalized()) : Eigen::Vector3d::UnitZ();
  btPointCollector apart;
  for (int pass = 0; pass < 2; ++pass) {
    btTransform X_WA = A.X_WS;
    X_WA.setOrigin(X_WA.getOrigin() + ToBullet(Eigen::Vector3d(kTouchShift * u)));
    apart = btPointCollector();
    if (!Gjk(A, X_WA, B, &apart) || !(apart.m_distance > 0.0)) return false;  // no separating direction found
    if (pass == 0) u = FromBullet(apart.m_normalOnBInWorld);
  }
  const Eigen::Vector3d n = FromBullet(apart.m_normalOnBInWorld);
  out->distance = apart.m_distance - kTouchShift;
  if (std::abs(out->distance - d) > kWitnessAbsTolerance) return false;  // u was not the contact's normal
  out->nhat_BA_W = n;
  out->p_WB = FromBullet(apart.m_pointInWorld);
  out->p_WA = out->p_WB + apart.m_distance * n - kTouchShift * u;
  return true;
}

}  // namespace

std::unique_ptr<ClearanceQuery> MakeBulletClearanceQuery() { return std::make_unique<BulletClearanceQuery>(); }

}  // namespace safecell::twin::internal
