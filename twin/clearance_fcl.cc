// The FCL 0.7 backend of ClearanceQuery (the reference).
//
// Solver choice, from throwaway probes (each batch in a child process), the
// conformance suite (tests/twin/clearance_conformance_test.cc) and the paper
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
#include <cmath>
#include <map>
#include <utility>

#include "twin/clearance_query_base.h"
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

// A convex polytope for the separating-axis computation, in its shape's
// frame S: a box or hull, or a sphere's or capsule's core (a point: one
// vertex; a segment: two vertices and one edge without faces). Each face
// and edge has a bounding sphere, and the polytope a bounding box, for the
// pruning (see SeparatingAxes::Compute).
struct Polytope {
  struct Face {
    Vector3d normal;  // unit, outward
    double offset = 0.0;  // max of normal.p over its triangles' vertices
    Vector3d centre;      // of a sphere around its triangles (all those of this normal)
    double radius = 0.0;
  };
  struct Edge {
    int v0 = 0, v1 = 0;
    Vector3d n0 = Vector3d::Zero(), n1 = Vector3d::Zero();  // the adjacent faces' unit outward normals
    bool has_faces = false;  // false: a segment's edge (or next to a sliver): its Gauss image is a whole great circle
    // Derived (SetDerived): v1 - v0, n1 x n0, the middle, half the length.
    Vector3d d = Vector3d::Zero(), k = Vector3d::Zero(), mid = Vector3d::Zero();
    double half = 0.0;
  };
  std::vector<Vector3d> vertices;
  std::vector<Face> faces;  // one per distinct normal
  std::vector<Edge> edges;  // without the flat ones (between coplanar triangles)
  Vector3d box_centre = Vector3d::Zero(), box_half = Vector3d::Zero();
};

// A sphere around `points`: the centre of their bounding box, and the
// farthest of them.
void BoundingSphere(const std::vector<Vector3d>& points, Vector3d* centre, double* radius) {
  Eigen::AlignedBox3d box;
  for (const Vector3d& p : points) box.extend(p);
  *centre = box.center();
  *radius = 0.0;
  for (const Vector3d& p : points) *radius = std::max(*radius, (p - *centre).norm());
}

// The box, and the edges' derived fields.
void SetDerived(Polytope* p) {
  for (Polytope::Edge& e : p->edges) {
    const Vector3d& v0 = p->vertices[static_cast<size_t>(e.v0)];
    const Vector3d& v1 = p->vertices[static_cast<size_t>(e.v1)];
    e.d = v1 - v0;
    e.k = e.n1.cross(e.n0);
    e.mid = 0.5 * (v0 + v1);
    e.half = 0.5 * e.d.norm();
  }
  Eigen::AlignedBox3d box;
  for (const Vector3d& v : p->vertices) box.extend(v);
  p->box_centre = box.center();
  p->box_half = 0.5 * box.sizes();
}

Polytope PolytopeFromMesh(const TriangleMesh& m) {
  Polytope p;
  p.vertices = m.vertices;
  std::vector<Vector3d> tri_normal(m.triangles.size(), Vector3d::Zero());
  std::vector<std::vector<Vector3d>> face_points;  // [face]: its triangles' vertices
  std::map<std::pair<int, int>, int> directed;     // edge i->j -> its triangle
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = m.triangles[t];
    const Vector3d& v0 = m.vertices[static_cast<size_t>(tri(0))];
    const Vector3d c = (m.vertices[static_cast<size_t>(tri(1))] - v0).cross(m.vertices[static_cast<size_t>(tri(2))] - v0);
    if (c.norm() >= 1e-14) {  // a sliver has no plane (as ClearanceQueryBase's convexity check)
      tri_normal[t] = c.normalized();
      // Normals within 1e-9 of one another are one face's: their gaps differ by
      // under 1e-9 times the shapes' extent.
      size_t f = 0;
      while (f < p.faces.size() && !((p.faces[f].normal - tri_normal[t]).norm() < 1e-9)) ++f;
      if (f == p.faces.size()) {
        p.faces.push_back({tri_normal[t], -std::numeric_limits<double>::infinity(), Vector3d::Zero(), 0.0});
        face_points.emplace_back();
      }
      for (int k = 0; k < 3; ++k) {
        face_points[f].push_back(m.vertices[static_cast<size_t>(tri(k))]);
        p.faces[f].offset = std::max(p.faces[f].offset, p.faces[f].normal.dot(face_points[f].back()));
      }
    }
    for (int k = 0; k < 3; ++k) directed[{tri(k), tri((k + 1) % 3)}] = static_cast<int>(t);
  }
  for (size_t f = 0; f < p.faces.size(); ++f) BoundingSphere(face_points[f], &p.faces[f].centre, &p.faces[f].radius);
  for (const auto& [e, t] : directed) {
    if (e.first > e.second) continue;  // each undirected edge once
    const auto twin = directed.find({e.second, e.first});
    if (twin == directed.end()) continue;  // not closed: the registry rejects such hulls
    Polytope::Edge edge;
    edge.v0 = e.first;
    edge.v1 = e.second;
    edge.n0 = tri_normal[static_cast<size_t>(t)];
    edge.n1 = tri_normal[static_cast<size_t>(twin->second)];
    edge.has_faces = edge.n0.squaredNorm() > 0.0 && edge.n1.squaredNorm() > 0.0;
    if (edge.has_faces && (edge.n0 - edge.n1).norm() < 1e-12) continue;  // flat: not an edge of the polytope
    p.edges.push_back(edge);
  }
  SetDerived(&p);
  return p;
}

Polytope CorePolytope(ShapeKind kind, double half_length) {
  Polytope p;
  if (kind == ShapeKind::kCapsule && half_length > 0.0) {
    p.vertices = {Vector3d(0, 0, -half_length), Vector3d(0, 0, half_length)};
    p.edges.push_back({});
    p.edges.back().v1 = 1;
  } else {
    p.vertices = {Vector3d::Zero()};
  }
  SetDerived(&p);
  return p;
}

// The separating-axis computation of the overlap path (see the header),
// and the gap along a given direction (to certify GJK's answers). The
// arithmetic is done in the frame of P, the one of A and B with more edges
// (none of its features need posing), Q the other; gap' is the gap of P
// over Q: gap'(n') = min over P of n'.p - max over Q of n'.q, which is
// gap(n) for n = n' (P = A) or n = -n' (P = B).
class SeparatingAxes {
 public:
  void Set(const Polytope& A, const Isometry3d& X_WA, const Polytope& B, const Isometry3d& X_WB) {
    swapped_ = B.edges.size() > A.edges.size();
    P_ = swapped_ ? &B : &A;
    Q_ = swapped_ ? &A : &B;
    const Isometry3d& X_WP = swapped_ ? X_WB : X_WA;
    R_WP_ = X_WP.linear();
    X_PQ_ = X_WP.inverse(Eigen::Isometry) * (swapped_ ? X_WA : X_WB);
    X_QP_ = X_PQ_.inverse(Eigen::Isometry);
  }
  // min over A of n.p - max over B of n.p (n unit, world, from B towards
  // A): never above the signed distance; equal to it along the direction
  // of least depth or, apart, along the closest points'.
  double Gap(const Vector3d& n) const { return GapP(R_WP_.transpose() * (swapped_ ? Vector3d(-n) : n)); }
  // The largest gap over the candidate directions and that direction n
  // (world). Exact when A and B touch or overlap (and when apart with a
  // face, or two crossing edges, nearest); otherwise a lower bound of their
  // distance. `upper`: an upper bound of the distance if known (GJK's,
  // apart), else 0; `hint`: a direction (world) to start from, or NaN.
  // NaN if no candidate.
  double Compute(double upper, const Vector3d& hint, Vector3d* n) {
    double best = -std::numeric_limits<double>::infinity();
    Vector3d best_n = Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());  // n', in P's frame
    const auto consider = [&](const Vector3d& dir) {
      const double g = GapP(dir);
      if (g > best) {
        best = g;
        best_n = dir;
      }
    };
    // The candidates by decreasing bound, each's exact gap while its bound
    // exceeds the best so far.
    const auto verify = [&]() {
      std::sort(candidates_.begin(), candidates_.end(),
                [](const Candidate& x, const Candidate& y) { return x.bound > y.bound; });
      for (const Candidate& cand : candidates_) {
        if (cand.bound <= best) break;  // none left can beat the best exact gap
        consider(cand.n);
      }
      candidates_.clear();
    };
    // A first lower bound: along the boxes' centres (from Q to P), and the hint.
    const Vector3d c = P_->box_centre - X_PQ_ * Q_->box_centre;
    if (c.norm() > 0.0) consider(c.normalized());
    if (hint.allFinite()) consider(R_WP_.transpose() * (swapped_ ? Vector3d(-hint) : hint));
    // Pruning, for the touching or overlapping pairs this path is for: the
    // face of least depth d of P - Q holds the point of P - Q nearest to
    // the origin, p - q with |p - q| = |d| (p, q on the two features that
    // make the face). So only features within |d| of the other shape can
    // make it, and |d| <= |best| while best <= 0 (<= upper while apart).
    const auto reach = [&]() {
      const double r = best <= 0.0 ? std::max(-best, upper) : (upper > 0.0 ? upper : std::numeric_limits<double>::infinity());
      return r + kPruneSlack;
    };
    // Faces: the gap along a face normal of P is bounded from above by its
    // face's offset and Q's support (and conversely), without P's support:
    // each candidate's exact gap is computed only while its bound exceeds
    // the best exact gap so far (as for the edge pairs below).
    candidates_.clear();
    for (const Polytope::Face& f : P_->faces) {
      if (ObbDistance(X_QP_ * f.centre, *Q_) - f.radius > reach()) continue;
      const double bound = MinAlongQ(f.normal) - f.offset;  // Q towards P is against P's normals
      if (bound > best) candidates_.push_back({bound, -f.normal});
    }
    for (const Polytope::Face& f : Q_->faces) {
      if (ObbDistance(X_PQ_ * f.centre, *P_) - f.radius > reach()) continue;
      const Vector3d m = X_PQ_.linear() * f.normal;
      const double bound = MinAlongP(m) - (f.offset + m.dot(X_PQ_.translation()));
      if (bound > best) candidates_.push_back({bound, m});
    }
    verify();
    // Edge pairs: the faces of P - Q are those whose Gauss arcs (P's, and
    // -Q's: Q's normals negated) cross; the face through p - q with
    // outward normal m bounds the gap along -m by -m.(p - q).
    const double r = reach();
    PoseQEdges(r);
    for (const Polytope::Edge& ep : P_->edges) {
      if (ObbDistance(X_QP_ * ep.mid, *Q_) - ep.half > r) continue;
      const Vector3d& p0 = P_->vertices[static_cast<size_t>(ep.v0)];
      for (const PosedEdge& eq : q_edges_) {
        if (ep.has_faces && eq.has_faces) {
          // Arcs a-b (ep's n0-n1) and c-d (eq's -n0, -n1), the shorter
          // great-circle arcs, cross: c and d on either side of a-b's plane
          // (normal b x a = ep.k), a and b on either side of c-d's (d x c =
          // eq.k), in the same hemisphere (D. Gregorius, "The separating
          // axis test between convex polyhedra", GDC 2013).
          const double cba = -eq.n0.dot(ep.k), dba = -eq.n1.dot(ep.k);
          if (!(cba * dba < 0.0)) continue;
          const double adc = ep.n0.dot(eq.k), bdc = ep.n1.dot(eq.k);
          if (!(adc * bdc < 0.0 && cba * bdc > 0.0)) continue;
        } else if (ep.has_faces) {  // Q's a segment: its image is the great circle normal to it
          if (!(ep.n0.dot(eq.d) * ep.n1.dot(eq.d) < 0.0)) continue;
        } else if (eq.has_faces) {
          if (!(eq.n0.dot(ep.d) * eq.n1.dot(ep.d) < 0.0)) continue;
        } else {
          continue;  // two segments: never asked (their closed form is used)
        }
        const double reach_pq = r + ep.half + eq.half;
        if ((ep.mid - eq.mid).squaredNorm() > reach_pq * reach_pq) continue;  // the edges farther apart than |d|
        Vector3d m = ep.d.cross(eq.d);
        const double len = m.norm();
        if (!(len > 1e-12 * ep.d.norm() * eq.d.norm())) continue;  // parallel: the faces' normals cover them
        m /= len;
        // Outward of P - Q: along P's normals there (or against Q's).
        if (ep.has_faces ? m.dot(ep.n0 + ep.n1) < 0.0 : m.dot(eq.n0 + eq.n1) > 0.0) m = -m;
        const double bound = -m.dot(p0 - eq.p);
        if (bound > best) candidates_.push_back({bound, -m});
      }
    }
    verify();
    *n = R_WP_ * (swapped_ ? Vector3d(-best_n) : best_n);
    return best;
  }

 private:
  // Bounding spheres are conservative; this covers the rounding (m).
  static constexpr double kPruneSlack = 1e-6;

  struct PosedEdge {  // one of Q's, in P's frame
    Vector3d d, n0, n1, k, p, mid;  // as Polytope::Edge, p its end v0
    double half;
    bool has_faces;
  };
  struct Candidate {
    double bound;
    Vector3d n;  // in P's frame
  };

  double MinAlongP(const Vector3d& n) const {
    double m = std::numeric_limits<double>::infinity();
    for (const Vector3d& v : P_->vertices) m = std::min(m, n.dot(v));
    return m;
  }
  // min over Q of n.q, n in P's frame, without posing Q's vertices.
  double MinAlongQ(const Vector3d& n) const {
    const Vector3d n_Q = X_PQ_.linear().transpose() * n;
    double m = std::numeric_limits<double>::infinity();
    for (const Vector3d& v : Q_->vertices) m = std::min(m, n_Q.dot(v));
    return m + n.dot(X_PQ_.translation());
  }
  double GapP(const Vector3d& n) const { return MinAlongP(n) + MinAlongQ(-n); }  // max over Q of n.q = -min of -n.q
  // The distance from p (in S's frame) to S's bounding box; 0 inside.
  static double ObbDistance(const Vector3d& p, const Polytope& S) {
    return ((p - S.box_centre).cwiseAbs() - S.box_half).cwiseMax(0.0).norm();
  }
  // Q's edges within `reach` of P's bounding box, posed in P's frame.
  void PoseQEdges(double reach) {
    q_edges_.clear();
    const Eigen::Matrix3d& R = X_PQ_.linear();
    for (const Polytope::Edge& e : Q_->edges) {
      const Vector3d mid = X_PQ_ * e.mid;
      if (ObbDistance(mid, *P_) - e.half > reach) continue;
      q_edges_.push_back({R * e.d, R * e.n0, R * e.n1, R * e.k, X_PQ_ * Q_->vertices[static_cast<size_t>(e.v0)], mid,
                          e.half, e.has_faces});
    }
  }

  bool swapped_ = false;
  const Polytope* P_ = nullptr;
  const Polytope* Q_ = nullptr;
  Eigen::Matrix3d R_WP_ = Eigen::Matrix3d::Identity();
  Isometry3d X_PQ_ = Isometry3d::Identity(), X_QP_ = Isometry3d::Identity();
  std::vector<PosedEdge> q_edges_;
  std::vector<Candidate> candidates_;
};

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
  }
  // GJK's uncertified answers, within the checks' tolerance (kWitnessAbsTolerance).
  for (int i = 0; i < num_apart; ++i) {
    if (accept(apart[i])) return true;
  }
  return false;
}

bool FclClearanceQuery::CalcOverlap(const Side& A, const Side& B, double upper, const Vector3d& hint,
                                     RawDistance* out) {
  Vector3d n;
  const double d = sat_.Compute(upper, hint, &n);
  if (!std::isfinite(d) || !n.allFinite()) return false;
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
    if (!Query(*A.core, *B.core, false, &d, &p_WC, &p_WQ) || !(d > 0.0)) return false;  // the cores touch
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
