// The FCL 0.7 backend of ClearanceQuery (the reference).
//
// Solver choice, from throwaway probes (each batch in a child process), the
// conformance suite (tests/twin/clearance_conformance*_test.cc) and the paper
// run, on Debian 12's FCL 0.7.0 / libccd 2.1. FCL's asserts are compiled
// into libfcl.so (our NDEBUG does not remove them): a solver that can reach
// one would abort the whole process, so none of those is ever called.
//  - Never a signed FCL query. GST_INDEP signed falls back to collide() on
//    an overlap, whose negative depth trips an assert in distance-inl.h.
//    GST_LIBCCD signed runs libccd's EPA, which aborts (gjk_libccd-inl.h,
//    ComputeVisiblePatch: isOutsidePolytopeFace) for a sphere touching a
//    capsule, for most overlaps with a sphere or capsule at tolerance 1e-9,
//    and, although 48,000 random polytope probes never did, for polytopes
//    on the paper run: load2 resting on station ps2 while the formation
//    takes its weight (faces coplanar to 3e-7 rad, 1e-8 .. 1e-7 m deep; 85
//    of 1600 ticks from t = 47.2 s aborted), and boxes face on face tilted
//    by 1e-7 rad (the regression cases in the suite).
//  - Unsigned queries run GJK only (libccd: its intersection test, then its
//    distance loop, the same code as the signed query's when apart; no
//    EPA, no collide()): they never aborted; -1 on an overlap. libccd at
//    1e-9 is exact but for two flaws: its GJK can stop at an end of an edge
//    whose two ends tie along the normal (load1's corner vs hand_r's edge:
//    0.95 mm too far), and on nearly parallel faces it stops up to tilt x
//    size too far (3.5e-7 m for boxes tilted 1e-6 rad, at any distance;
//    within the checks' 1e-6 m, and reporting a 3e-8 m overlap as touching).
//    At 1e-6 its GJK stops early on tessellated hulls (1.4e-6 m off on the
//    generator's ellipsoids, 1.5e-4 m on the cell's tool vs pelvis).
//    GST_INDEP is exact on points and segments (closed forms or GJK); on
//    hulls mostly exact, but 3e-6 m too far on some tessellated pairs,
//    2.5e-6 m for a sphere vs a hull.
// Per shape pair (every answer through ClearanceQueryBase::IsConsistent):
//  - Box or hull vs box or hull: libccd unsigned (1e-9), taken if it finds
//    them apart and its distance is certified: the gap along its direction
//    (a lower bound of the distance, over all vertices) within 1e-9 m of it
//    (an upper bound: its witnesses are points of the shapes). Otherwise
//    GST_INDEP likewise (skipped when libccd found no separation). Then the
//    overlap path (below): if GJK found them apart (uncertified), its gap
//    (a lower bound) must come within kWitnessAbsTolerance of GJK's
//    distance. Last, GJK's uncertified answer if it passes the checks
//    (1e-6 m); none: unknown. On the paper run (100 s, ideal perception,
//    303,599 shape-pair queries): 90.7 % libccd certified, 10 GST_INDEP,
//    9.3 % the overlap path (nearly all the loads resting on their
//    stations; 1 for an uncertified GJK answer), 0 unknown.
//  - A sphere or capsule A is its core C (centre or segment) grown by its
//    radius r, and for convex sets, apart or overlapping, sd(A, B) =
//    sd(C, B) - r: B a polytope, the core vs B as above (the core as a
//    zero-extent box for libccd, a zero-radius sphere or capsule for
//    GST_INDEP, a point or a segment for the overlap path); B smooth too,
//    the cores' distance (GST_INDEP's closed forms) minus both radii
//    (points and segments never overlap in volume). When those cores touch
//    exactly, no direction is defined: no answer (unknown) rather than a
//    guess.
// The overlap path (ours, no FCL solver; SeparatingAxes): the signed
// distance of two convex polytopes is the largest gap min_A n.p - max_B n.p
// over the directions n; when they touch or overlap it is attained at a
// face normal of their Minkowski difference A - B: a face normal of A or of
// B, or the cross product of an edge of each whose arcs on the Gauss map
// cross (the separating-axis theorem: exact, no iteration, nothing to
// abort). Every gap computed is a true lower bound (the supports over all
// vertices). Candidates are first bounded from above cheaply (a face: its
// offset and the other's support; an edge pair: its edges), and features
// farther than the depth from the other shape are pruned; the exact gap is
// computed only while a bound exceeds the best so far. Witnesses: A moved
// by (s - d) n, s = 1 mm, is exactly s from B along n when d and n are
// exact; GJK (unsigned, libccd then GST_INDEP) on that pair must answer s
// (within -1e-9 .. +1e-6 m: the meshes' float coordinates) and gives B's
// witness p_WB; p_WA = p_WB + d n; nhat_BA_W = n. Anything else: unknown.
// So a touching pair (a load resting on a station) is valid, distance ~0,
// with the contact's normal. Cost (this machine): 2.4 us for the load
// resting on its station (1.3 us lifted 1 cm: GJK), 30 us for the forearm
// hull (130 vertices) about 9 cm deep in a box, 48 us for the chest (222).
// Broadphase: ClearanceQueryBase's (sphere, box, then support-gap bounds,
// nearest first), as for Bullet. FCL's DynamicAABBTreeCollisionManager (one
// per group, manager A's distance() against manager B with a callback
// keeping the running minimum, even with tighter AABBs and a box-bound
// filter in the callback) ran 1.4x (operator inside the arm) to 2.7x
// (operator 3 m away) as many exact queries on the paper cell: its
// traversal is depth first, not nearest first, and its bound only the
// AABBs' (bench_clearance, FCL: 175 vs 58 us a tick with the far operator).

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <map>
#include <utility>

#include "twin/clearance_query_base.h"
#include "twin/separating_axes.h"
#include "twin/shape_builder.h"

namespace safecell::twin::internal {

namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using FclObject = fcl::CollisionObject<double>;
using FclGeometry = std::shared_ptr<fcl::CollisionGeometry<double>>;

// libccd's GJK tolerance on polytopes (see above); GJK_indep's (FCL's
// default: a smaller one changed nothing in the probes).
constexpr double kLibccdTolerance = 1e-9;
constexpr double kIndepTolerance = 1e-6;
// The overlap path's witness search: A moved this far apart (m), and how
// far GJK's distance of the moved pair may fall short of it (GJK's
// tolerance) or exceed it (m). The excess: the separating-axis gap is
// exact for a convex mesh, but the cell's meshes have float coordinates, a
// hull is convex to 1e-6 m (ClearanceQueryBase's check), and GJK works on
// the hull of the vertices: its faces can lean a little off the triangles'
// (2.8e-9 m seen on the cell's links; the gap is then that much too deep).
constexpr double kOverlapShift = 1e-3;
constexpr double kShiftShortfall = 1e-9;
constexpr double kShiftExcess = kWitnessAbsTolerance;
// GJK's distance is certified when the gap along its direction is this
// close to it (m); otherwise the overlap path is tried too.
constexpr double kCertifyTolerance = 1e-9;

class FclClearanceQuery final : public ClearanceQueryBase {
 public:
  ClearanceBackend backend() const override { return ClearanceBackend::kFcl; }

 private:
  struct FclShape {
    FclGeometry geometry;
    std::unique_ptr<FclObject> object;
    ShapeKind kind = ShapeKind::kSphere;
    // A sphere's or capsule's core (centre or segment) and radius: as a
    // zero-radius sphere or capsule (for GST_INDEP) and as a zero-extent
    // box (for libccd).
    double radius = 0.0;
    FclGeometry core_geometry, core_box_geometry;
    std::unique_ptr<FclObject> core, core_box;
    // The box or hull, or the core, for the overlap path.
    Polytope polytope;
  };
  // One side of a polytope query: a box or hull, or a core.
  struct Side {
    const FclGeometry* libccd_geometry;  // what libccd's GJK gets
    const FclObject* libccd;
    const FclGeometry* indep_geometry;  // and GST_INDEP's
    const FclObject* indep;
    const Polytope* polytope;
    Isometry3d X_WS;
  };
  static Side Whole(const FclShape& s, const Isometry3d& X_WS) {
    return {&s.geometry, s.object.get(), &s.geometry, s.object.get(), &s.polytope, X_WS};
  }
  static Side Core(const FclShape& s, const Isometry3d& X_WS) {
    return {&s.core_box_geometry, s.core_box.get(), &s.core_geometry, s.core.get(), &s.polytope, X_WS};
  }

  void OnBodyAdded(int id) override;
  void OnPoseChanged(int id) override;
  std::string overlap_detail_;  // why the overlap path had no answer (for the failure record)
  bool CalcShapeDistance(int a, int sa, int b, int sb, RawDistance* out) override;
  // The signed distance of two polytopes (A possibly a core): GJK (libccd,
  // then GST_INDEP) if certified, then the overlap path, then GJK's
  // uncertified answers (see the header). Each answer goes to `accept`
  // (A's and B's witnesses, and the direction from B to A where known),
  // which returns true to take it.
  template <typename Accept>
  bool CalcPolytopes(const Side& A, const Side& B, const Accept& accept);
  // The overlap path (`upper`, `hint`: see SeparatingAxes::Compute): false
  // if it has no answer that checks out.
  bool CalcOverlap(const Side& A, const Side& B, double upper, const Vector3d& hint, RawDistance* out);

  std::vector<std::vector<FclShape>> shapes_;  // [body][shape]
  SeparatingAxes sat_;
};

void FclClearanceQuery::OnBodyAdded(int id) {
  std::vector<FclShape> out;
  const Body& b = body(id);
  for (size_t i = 0; i < b.shapes.size(); ++i) {
    const ConvexShape& s = b.shapes[i].posed.shape;
    FclShape f;
    f.kind = s.kind;
    switch (s.kind) {
      case ShapeKind::kSphere:
        f.geometry = std::make_shared<fcl::Sphere<double>>(s.radius);
        f.radius = s.radius;
        f.core_geometry = std::make_shared<fcl::Sphere<double>>(0.0);
        f.core_box_geometry = std::make_shared<fcl::Box<double>>(0.0, 0.0, 0.0);
        f.polytope = CorePolytope(s.kind, 0.0);
        break;
      case ShapeKind::kBox:
        f.geometry = std::make_shared<fcl::Box<double>>(2.0 * s.half_extents);  // FCL takes side lengths
        f.polytope = PolytopeFromMesh(MakeBox("box", s.half_extents, Isometry3d::Identity()));
        break;
      case ShapeKind::kCapsule:
        f.geometry = std::make_shared<fcl::Capsule<double>>(s.radius, 2.0 * s.half_length);  // length of the core
        f.radius = s.radius;
        f.core_geometry = std::make_shared<fcl::Capsule<double>>(0.0, 2.0 * s.half_length);
        f.core_box_geometry = std::make_shared<fcl::Box<double>>(0.0, 0.0, 2.0 * s.half_length);
        f.polytope = CorePolytope(s.kind, s.half_length);
        break;
      case ShapeKind::kConvexHull: {
        auto vertices = std::make_shared<std::vector<fcl::Vector3<double>>>(s.hull.vertices.begin(), s.hull.vertices.end());
        auto faces = std::make_shared<std::vector<int>>();
        faces->reserve(4 * s.hull.triangles.size());
        for (const Eigen::Vector3i& t : s.hull.triangles) faces->insert(faces->end(), {3, t(0), t(1), t(2)});
        // throw_if_invalid: FCL checks the topology it walks for support
        // points (every edge shared by two faces).
        f.geometry = std::make_shared<fcl::Convex<double>>(vertices, static_cast<int>(s.hull.triangles.size()), faces,
                                                           /*throw_if_invalid=*/true);
        f.polytope = PolytopeFromMesh(s.hull);
        break;
      }
    }
    f.object = std::make_unique<FclObject>(f.geometry, b.shapes[i].X_WS);
    if (f.core_geometry) {
      f.core = std::make_unique<FclObject>(f.core_geometry, b.shapes[i].X_WS);
      f.core_box = std::make_unique<FclObject>(f.core_box_geometry, b.shapes[i].X_WS);
    }
    out.push_back(std::move(f));
  }
  shapes_.push_back(std::move(out));
}

void FclClearanceQuery::OnPoseChanged(int id) {
  const Body& b = body(id);
  auto& fs = shapes_[static_cast<size_t>(id)];
  for (size_t i = 0; i < fs.size(); ++i) {
    fs[i].object->setTransform(b.shapes[i].X_WS);
    if (fs[i].core) {
      fs[i].core->setTransform(b.shapes[i].X_WS);
      fs[i].core_box->setTransform(b.shapes[i].X_WS);
    }
  }
}

// One unsigned FCL distance query (GJK only, never an EPA), libccd's or
// GST_INDEP's; false if FCL reports no finite distance. An overlap: -1.
bool Query(const FclObject& a, const FclObject& b, bool libccd, double* distance, Vector3d* p_Wa, Vector3d* p_Wb) {
  const fcl::DistanceRequest<double> request(/*enable_nearest_points=*/true, /*enable_signed_distance=*/false, 0.0,
                                             0.0, libccd ? kLibccdTolerance : kIndepTolerance,
                                             libccd ? fcl::GST_LIBCCD : fcl::GST_INDEP);
  fcl::DistanceResult<double> result;
  fcl::distance(&a, &b, request, result);
  *distance = result.min_distance;
  *p_Wa = result.nearest_points[0];  // world frame (FCL >= 0.6)
  *p_Wb = result.nearest_points[1];
  return std::isfinite(result.min_distance);
}

template <typename Accept>
bool FclClearanceQuery::CalcPolytopes(const Side& A, const Side& B, const Accept& accept) {
  sat_.Set(*A.polytope, A.X_WS, *B.polytope, B.X_WS);
  // GJK's answers that found the two apart, uncertified (see below).
  RawDistance apart[2];
  int num_apart = 0;
  for (const bool libccd : {true, false}) {
    RawDistance r;
    if (!Query(libccd ? *A.libccd : *A.indep, libccd ? *B.libccd : *B.indep, libccd, &r.distance, &r.p_WA, &r.p_WB)) {
      continue;  // no answer: the other solver
    }
    if (!(r.distance > 0.0)) break;  // not apart (touching, or -1: overlapping): the overlap path
    // Certified: the gap along GJK's direction (a lower bound of the
    // distance) within kCertifyTolerance of its distance (an upper bound:
    // the witnesses are points of the shapes).
    const Vector3d n = (r.p_WA - r.p_WB) / r.distance;
    if (r.distance - sat_.Gap(n) <= kCertifyTolerance && accept(r)) return true;
    apart[num_apart++] = r;
  }
  CountOverlapQuery();
  overlap_detail_.clear();
  RawDistance r;
  double upper = 0.0;  // the least of GJK's distances, if apart
  Vector3d hint = Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  for (int i = 0; i < num_apart; ++i) {
    if (i == 0 || apart[i].distance < upper) {
      upper = apart[i].distance;
      hint = (apart[i].p_WA - apart[i].p_WB) / upper;
    }
  }
  if (CalcOverlap(A, B, upper, hint, &r)) {
    // Apart by GJK's account: the gap is a lower bound; taken if GJK's
    // distance (an upper bound) confirms it within the tolerance.
    bool confirmed = true;
    for (int i = 0; i < num_apart; ++i) confirmed = confirmed && r.distance >= apart[i].distance - kWitnessAbsTolerance;
    if (confirmed && accept(r)) return true;
    char buf[120];
    std::snprintf(buf, sizeof(buf), confirmed ? "gap %.6g m, its witnesses failing the checks"
                                              : "gap %.6g m, not confirmed by GJK's distance", r.distance);
    overlap_detail_ = buf;
  }
  // GJK's uncertified answers, within the checks' tolerance (kWitnessAbsTolerance).
  for (int i = 0; i < num_apart; ++i) {
    if (accept(apart[i])) return true;
  }
  char buf[200];
  std::snprintf(buf, sizeof(buf),
                "GJK found them %s (%d uncertified answers, least %.6g m, none passing the checks); the "
                "separating-axis path: %s",
                num_apart > 0 ? "apart" : "touching or overlapping", num_apart, upper, overlap_detail_.c_str());
  SetNoAnswerDetail(buf);
  return false;
}

bool FclClearanceQuery::CalcOverlap(const Side& A, const Side& B, double upper, const Vector3d& hint,
                                     RawDistance* out) {
  Vector3d n;
  const double d = sat_.Compute(upper, hint, &n);
  if (!std::isfinite(d) || !n.allFinite()) {
    overlap_detail_ = "no finite depth or direction";
    return false;
  }
  // A moved by (s - d) n is exactly s from B, along n, if d and n are
  // exact: every other direction m gains (s - d) m.n <= s - d on a gap <= d.
  Isometry3d X_moved = A.X_WS;
  X_moved.translation() += (kOverlapShift - d) * n;
  for (const bool libccd : {true, false}) {
    const FclObject moved(*(libccd ? A.libccd_geometry : A.indep_geometry), X_moved);
    double s = 0.0;
    Vector3d p_Wa, p_Wb;
    if (!Query(moved, libccd ? *B.libccd : *B.indep, libccd, &s, &p_Wa, &p_Wb) ||
        !(s >= kOverlapShift - kShiftShortfall && s <= kOverlapShift + kShiftExcess)) {
      continue;  // GJK missed, or n is not the direction of least depth
    }
    out->distance = d;
    out->p_WB = p_Wb;  // on B's supporting plane across n
    out->p_WA = p_Wb + d * n;
    out->nhat_BA_W = n;
    return true;
  }
  char buf[120];
  std::snprintf(buf, sizeof(buf), "gap %.6g m, but GJK on the pair moved %.3g m apart does not confirm it", d,
                kOverlapShift);
  overlap_detail_ = buf;
  return false;
}

bool FclClearanceQuery::CalcShapeDistance(int a, int sa, int b, int sb, RawDistance* out) {
  const FclShape& A = shapes_[static_cast<size_t>(a)][static_cast<size_t>(sa)];
  const FclShape& B = shapes_[static_cast<size_t>(b)][static_cast<size_t>(sb)];
  const Isometry3d& X_WA = body(a).shapes[static_cast<size_t>(sa)].X_WS;
  const Isometry3d& X_WB = body(b).shapes[static_cast<size_t>(sb)].X_WS;
  const auto check = [&](const RawDistance& r) {
    if (!IsConsistent(a, sa, b, sb, r)) return false;
    *out = r;
    return true;
  };
  if (!A.core && !B.core) return CalcPolytopes(Whole(A, X_WA), Whole(B, X_WB), check);
  if (A.core && B.core) {
    // Both smooth: the cores (points or segments) never overlap in volume.
    double d = 0.0;
    Vector3d p_WC, p_WQ;
    if (!Query(*A.core, *B.core, false, &d, &p_WC, &p_WQ) || !(d > 0.0)) {
      SetNoAnswerDetail("the two smooth shapes' cores touch: no direction between them");
      return false;
    }
    const Vector3d n = (p_WC - p_WQ) / d;
    RawDistance r;
    r.distance = d - A.radius - B.radius;
    r.p_WA = p_WC - A.radius * n;
    r.p_WB = p_WQ + B.radius * n;
    return check(r);
  }
  // One smooth shape S, one polytope P: S's core C vs P, then S's radius.
  const bool a_smooth = A.core != nullptr;
  const FclShape& S = a_smooth ? A : B;
  const FclShape& P = a_smooth ? B : A;
  return CalcPolytopes(Core(S, a_smooth ? X_WA : X_WB), Whole(P, a_smooth ? X_WB : X_WA), [&](const RawDistance& c) {
    // p_WC - p_WQ = d n, n from P towards S (for d <= 0: the core's way out of P).
    Vector3d n = c.nhat_BA_W;
    if (!n.allFinite()) {
      if (!(c.distance > 0.0)) return false;
      n = (c.p_WA - c.p_WB) / c.distance;
    }
    RawDistance r;
    r.distance = c.distance - S.radius;
    const Vector3d p_WS = c.p_WA - S.radius * n;
    r.p_WA = a_smooth ? p_WS : c.p_WB;
    r.p_WB = a_smooth ? c.p_WB : p_WS;
    r.nhat_BA_W = c.nhat_BA_W.allFinite() ? Vector3d(a_smooth ? n : -n) : c.nhat_BA_W;
    return check(r);
  });
}

}  // namespace

std::unique_ptr<ClearanceQuery> MakeFclClearanceQuery() { return std::make_unique<FclClearanceQuery>(); }

}  // namespace safecell::twin::internal
