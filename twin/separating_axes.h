#pragma once
// The exact signed gap of two convex polytopes by separating axes (face
// normals and the edge pairs whose Gauss arcs cross), with pruning: the
// FCL backend's overlap path (clearance_fcl.cc, its only user; internal).
// Eigen only; nothing iterates to a tolerance, so nothing can fail to
// converge or abort. Every value it computes is a true lower bound of the
// signed distance, exact when the polytopes touch or overlap.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "twin/clearance_query.h"

namespace safecell::twin::internal {

using Eigen::Isometry3d;
using Eigen::Vector3d;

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
inline void BoundingSphere(const std::vector<Vector3d>& points, Vector3d* centre, double* radius) {
  Eigen::AlignedBox3d box;
  for (const Vector3d& p : points) box.extend(p);
  *centre = box.center();
  *radius = 0.0;
  for (const Vector3d& p : points) *radius = std::max(*radius, (p - *centre).norm());
}

// The box, and the edges' derived fields.
inline void SetDerived(Polytope* p) {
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

inline Polytope PolytopeFromMesh(const TriangleMesh& m) {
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

inline Polytope CorePolytope(ShapeKind kind, double half_length) {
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

}  // namespace safecell::twin::internal
