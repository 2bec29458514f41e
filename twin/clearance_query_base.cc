// The backends' shared base: the body registry with its input checks, the
// checks every answer passes (with the failure records and the fallback
// backend for a pair this one fails), and the broadphase. Over 450 lines
// for a reason: they work on the same private state (bodies, shapes,
// bounding volumes, counters); split, each would need all of it. Issue 27
// plans the split along shape checks / answer checks / broadphase.

#include "twin/clearance_query_base.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace safecell::twin::internal {

namespace {

// Finite, with an orthonormal right-handed rotation (1e-6: poses composed in
// double precision are orthonormal to ~1e-15; a rotation off by 1e-6 moves
// a point 1 m away by 1 µm, the witness tolerance).
bool IsRigid(const Eigen::Isometry3d& X) {
  if (!X.matrix().allFinite()) return false;
  if (X.matrix().row(3) != Eigen::RowVector4d(0, 0, 0, 1)) return false;
  const Eigen::Matrix3d& R = X.linear();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 && R.determinant() > 0.0;
}

std::string Num(double x) {
  std::ostringstream os;
  os.precision(9);
  os << x;
  return os.str();
}

// What is wrong with a hull that should be closed, outward and convex, or "".
std::string HullProblem(const TriangleMesh& m) {
  const int nv = static_cast<int>(m.vertices.size());
  if (nv < 4) return "has " + std::to_string(nv) + " vertices (a closed hull needs at least 4)";
  for (int i = 0; i < nv; ++i) {
    if (!m.vertices[static_cast<size_t>(i)].allFinite()) return "vertex " + std::to_string(i) + " is not finite";
  }
  if (m.triangles.size() < 4) return "has " + std::to_string(m.triangles.size()) + " triangles (a closed hull needs at least 4)";
  std::vector<std::pair<int, int>> edges;  // directed
  std::vector<char> used(static_cast<size_t>(nv), 0);
  edges.reserve(3 * m.triangles.size());
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = m.triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri(k) < 0 || tri(k) >= nv) {
        return "triangle " + std::to_string(t) + " refers to vertex " + std::to_string(tri(k)) + " (the mesh has " +
               std::to_string(nv) + ")";
      }
    }
    if (tri(0) == tri(1) || tri(1) == tri(2) || tri(0) == tri(2)) {
      return "triangle " + std::to_string(t) + " repeats a vertex";
    }
    for (int k = 0; k < 3; ++k) {
      edges.emplace_back(tri(k), tri((k + 1) % 3));
      used[static_cast<size_t>(tri(k))] = 1;
    }
  }
  for (int i = 0; i < nv; ++i) {
    if (!used[static_cast<size_t>(i)]) return "vertex " + std::to_string(i) + " is not used by any triangle";
  }
  std::sort(edges.begin(), edges.end());
  for (size_t e = 0; e < edges.size(); ++e) {
    if (e + 1 < edges.size() && edges[e] == edges[e + 1]) {
      return "edge " + std::to_string(edges[e].first) + "->" + std::to_string(edges[e].second) +
             " is used twice in the same direction (triangles not consistently oriented, or not manifold)";
    }
    if (!std::binary_search(edges.begin(), edges.end(), std::make_pair(edges[e].second, edges[e].first))) {
      return "it is not closed: edge " + std::to_string(edges[e].first) + "->" + std::to_string(edges[e].second) +
             " has no opposite edge";
    }
  }
  const double volume = SignedVolume(m);
  if (!(volume > 0.0)) {
    return "its signed volume is " + Num(volume) +
           " m^3: the triangles must be counter-clockwise seen from outside and enclose a volume";
  }
  // Convex: every vertex on or behind every triangle's plane. 1e-6 m: the
  // meshes come from OBJ files with float coordinates, so coplanar faces are
  // coplanar to ~1e-7 m; a non-convexity under 1 µm changes no distance by
  // more than the witness tolerance.
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = m.triangles[t];
    const Eigen::Vector3d& v0 = m.vertices[static_cast<size_t>(tri(0))];
    const Eigen::Vector3d n = (m.vertices[static_cast<size_t>(tri(1))] - v0).cross(m.vertices[static_cast<size_t>(tri(2))] - v0);
    const double area2 = n.norm();
    if (area2 < 1e-14) continue;  // a sliver: its plane is not defined
    for (int i = 0; i < nv; ++i) {
      const double h = n.dot(m.vertices[static_cast<size_t>(i)] - v0) / area2;
      if (h > 1e-6) {
        return "it is not convex: vertex " + std::to_string(i) + " is " + Num(h) + " m outside the plane of triangle " +
               std::to_string(t);
      }
    }
  }
  return "";
}

// max over the shape S of u_S . p_S (its support function), in S.
double SupportS(const ConvexShape& s, const Eigen::Vector3d& u_S) {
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

}  // namespace

void BoundingVolume::Pose(const Eigen::Isometry3d& X_WF) {
  center_W = X_WF * center_F;
  R_WF = X_WF.linear();
  aabb_half_W = R_WF.cwiseAbs() * half_F;
}

double SphereLowerBound(const BoundingVolume& a, const BoundingVolume& b) {
  return (a.center_W - b.center_W).norm() - a.radius - b.radius;
}

double TightLowerBound(const BoundingVolume& a, const BoundingVolume& b) {
  const Eigen::Vector3d c = b.center_W - a.center_W;
  const double D = c.norm();
  double lb = D - a.radius - b.radius;
  // The world AABBs: their distance when apart; when they overlap, their
  // largest (negative) gap along an axis, which no overlap of what they
  // enclose can undercut (the signed distance is the largest gap over all
  // directions, and the boxes' gap along an axis is below the shapes').
  const Eigen::Vector3d gaps = c.cwiseAbs() - a.aabb_half_W - b.aabb_half_W;
  lb = std::max(lb, gaps.maxCoeff() > 0.0 ? gaps.cwiseMax(0.0).norm() : gaps.maxCoeff());
  // The boxes' gap along the centres' line u: D less the boxes' extents along u.
  if (D > 0.0) {
    const Eigen::Vector3d u = c / D;
    lb = std::max(lb, D - a.half_F.dot((a.R_WF.transpose() * u).cwiseAbs()) -
                          b.half_F.dot((b.R_WF.transpose() * u).cwiseAbs()));
  }
  return lb;
}

int ClearanceQueryBase::AddBody(std::string name, std::vector<PosedShape> shapes) {
  if (name.empty()) throw std::invalid_argument("ClearanceQuery::AddBody: the body has no name (give each body a unique name)");
  const std::string who = "ClearanceQuery::AddBody: body '" + name + "'";
  if (const auto it = by_name_.find(name); it != by_name_.end()) {
    throw std::invalid_argument(who + " is already registered (id " + std::to_string(it->second) +
                                "); body names must be unique");
  }
  if (shapes.empty()) throw std::invalid_argument(who + " has no shape");
  std::vector<PosedShape> for_fallback;
  if (fallback_) for_fallback = shapes;

  Body b;
  b.name = name;
  Eigen::AlignedBox3d box;  // of the shapes' boxes, in B
  for (size_t i = 0; i < shapes.size(); ++i) {
    PosedShape& ps = shapes[i];
    ConvexShape& s = ps.shape;
    std::string what = who + ", shape " + std::to_string(i) + " (" + ToString(s.kind);
    if (s.kind == ShapeKind::kConvexHull && !s.hull.name.empty()) what += " '" + s.hull.name + "'";
    what += ")";
    if (!IsRigid(ps.X_BS)) throw std::invalid_argument(what + ": X_BS is not a finite rigid transform");
    Shape shape;
    BoundingVolume& bv = shape.bounds;
    switch (s.kind) {
      case ShapeKind::kSphere:
        if (!(std::isfinite(s.radius) && s.radius > 0.0)) {
          throw std::invalid_argument(what + ": radius " + Num(s.radius) + " must be finite and > 0");
        }
        bv.half_F = Eigen::Vector3d::Constant(s.radius);
        bv.radius = s.radius;
        break;
      case ShapeKind::kBox:
        if (!(s.half_extents.allFinite() && s.half_extents.minCoeff() > 0.0)) {
          std::ostringstream os;
          os << what << ": half extents (" << s.half_extents.transpose() << ") must be finite and > 0";
          throw std::invalid_argument(os.str());
        }
        bv.half_F = s.half_extents;
        bv.radius = s.half_extents.norm();
        break;
      case ShapeKind::kCapsule:
        if (!(std::isfinite(s.radius) && s.radius > 0.0)) {
          throw std::invalid_argument(what + ": radius " + Num(s.radius) + " must be finite and > 0");
        }
        if (!(std::isfinite(s.half_length) && s.half_length >= 0.0)) {
          throw std::invalid_argument(what + ": half length " + Num(s.half_length) + " must be finite and >= 0");
        }
        bv.half_F = Eigen::Vector3d(s.radius, s.radius, s.radius + s.half_length);
        bv.radius = s.radius + s.half_length;
        break;
      case ShapeKind::kConvexHull: {
        const std::string problem = HullProblem(s.hull);
        if (!problem.empty()) throw std::invalid_argument(what + ": the mesh " + problem);
        Eigen::AlignedBox3d vbox;
        for (const auto& v : s.hull.vertices) vbox.extend(v);
        const Eigen::Vector3d c = vbox.center();
        for (auto& v : s.hull.vertices) {
          v -= c;
          bv.radius = std::max(bv.radius, v.norm());
        }
        bv.half_F = 0.5 * vbox.sizes();
        ps.X_BS = ps.X_BS * Eigen::Translation3d(c);
        break;
      }
      default:
        throw std::invalid_argument(what + ": unknown shape kind " + std::to_string(static_cast<int>(s.kind)));
    }
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner((k & 1) ? bv.half_F.x() : -bv.half_F.x(), (k & 2) ? bv.half_F.y() : -bv.half_F.y(),
                                   (k & 4) ? bv.half_F.z() : -bv.half_F.z());
      box.extend(ps.X_BS * corner);
    }
    shape.X_WS = ps.X_BS;
    bv.Pose(shape.X_WS);
    shape.posed = std::move(ps);
    b.shapes.push_back(std::move(shape));
  }
  b.bounds.center_F = box.center();
  b.bounds.half_F = 0.5 * box.sizes();
  for (const Shape& s : b.shapes) {
    b.bounds.radius =
        std::max(b.bounds.radius, (s.posed.X_BS.translation() - b.bounds.center_F).norm() + s.bounds.radius);
  }
  b.bounds.Pose(Eigen::Isometry3d::Identity());

  const int id = static_cast<int>(bodies_.size());
  const int n_shapes = static_cast<int>(b.shapes.size());
  bodies_.push_back(std::move(b));
  first_shape_.push_back(num_shapes_);
  try {
    OnBodyAdded(id);
  } catch (const std::exception& e) {
    bodies_.pop_back();
    first_shape_.pop_back();
    throw std::invalid_argument(who + ": the " + ToString(backend()) + " backend rejects it: " + e.what());
  }
  if (fallback_) {
    // The same body under the same id in the fallback (its own checks).
    int fid = -1;
    try {
      fid = fallback_->AddBody(name, std::move(for_fallback));
    } catch (const std::exception& e) {
      bodies_.pop_back();
      first_shape_.pop_back();
      throw std::invalid_argument(who + ": the fallback (" + ToString(fallback_->backend()) + ") rejects it: " + e.what());
    }
    if (fid != id) throw std::logic_error(who + ": the fallback's id " + std::to_string(fid) + " differs from " + std::to_string(id));
  }
  num_shapes_ += n_shapes;
  by_name_.emplace(std::move(name), id);
  return id;
}

void ClearanceQueryBase::CheckId(const char* function, int id) const {
  if (id < 0 || id >= num_bodies()) {
    throw std::out_of_range(std::string(function) + ": body id " + std::to_string(id) + " is unknown (" +
                            std::to_string(num_bodies()) + " bodies registered" +
                            (bodies_.empty() ? std::string() : ", ids 0.." + std::to_string(num_bodies() - 1)) + ")");
  }
}

const std::string& ClearanceQueryBase::name(int body) const {
  CheckId("ClearanceQuery::name", body);
  return bodies_[static_cast<size_t>(body)].name;
}

int ClearanceQueryBase::FindBody(const std::string& name) const {
  const auto it = by_name_.find(name);
  return it == by_name_.end() ? -1 : it->second;
}

void ClearanceQueryBase::SetPose(int id, const Eigen::Isometry3d& X_WB) {
  CheckId("ClearanceQuery::SetPose", id);
  Body& b = bodies_[static_cast<size_t>(id)];
  const bool ok = IsRigid(X_WB);
  if (ok && b.pose_ok && X_WB.matrix() == b.X_WB.matrix()) return;  // unchanged (a static body)
  b.X_WB = X_WB;
  b.pose_ok = ok;
  if (!ok) return;  // remembered; queries with this body are refused until it is posed again
  for (Shape& s : b.shapes) {
    s.X_WS = X_WB * s.posed.X_BS;
    s.bounds.Pose(s.X_WS);
  }
  b.bounds.Pose(X_WB);
  OnPoseChanged(id);
}

SignedDistancePair ClearanceQueryBase::Unknown(int a, int b) {
  SignedDistancePair r;
  r.body_a = a;
  r.body_b = b;
  return r;
}

void ClearanceQueryBase::CheckGroups(const char* function, const std::vector<int>& group_a,
                                     const std::vector<int>& group_b) const {
  if (group_a.empty() || group_b.empty()) {
    throw std::invalid_argument(std::string(function) + ": " + (group_a.empty() ? "group_a" : "group_b") +
                                " is empty (a minimum over no pair is not a distance)");
  }
  // Marks: stamp * 2 + 0 in A, + 1 in B (a fresh stamp per call, no clearing).
  group_mark_.resize(bodies_.size(), -1);
  ++group_stamp_;
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<int>& group = pass == 0 ? group_a : group_b;
    const char* group_name = pass == 0 ? "group_a" : "group_b";
    for (int id : group) {
      CheckId(function, id);
      int& mark = group_mark_[static_cast<size_t>(id)];
      if (mark / 2 == group_stamp_) {
        throw std::invalid_argument(std::string(function) + ": body " + std::to_string(id) + " ('" + body(id).name +
                                    "') " +
                                    (mark % 2 == pass ? std::string("appears twice in ") + group_name
                                                      : std::string("is in both groups")));
      }
      mark = group_stamp_ * 2 + pass;
    }
  }
}

void ClearanceQueryBase::SetFallback(std::unique_ptr<ClearanceQuery> fallback) {
  if (!bodies_.empty() || (fallback && fallback->num_bodies() > 0)) {
    throw std::logic_error("ClearanceQuery::SetFallback: set the fallback before the first AddBody, on an empty query");
  }
  if (fallback && !dynamic_cast<ClearanceQueryBase*>(fallback.get())) {
    throw std::invalid_argument("ClearanceQuery::SetFallback: the fallback must be made by MakeClearanceQuery");
  }
  fallback_ = std::move(fallback);
}

void ClearanceQueryBase::CountBadPose(int a, int b) {
  ++failures_;
  ++failures_by_[static_cast<size_t>(ClearanceFailure::kBadPose)];
  ++unanswered_;  // no backend answers for a body without a pose
  if (failure_log_.size() < kFailureLogSize) {
    ClearanceFailureRecord r;
    r.reason = ClearanceFailure::kBadPose;
    r.backend = backend();
    r.body_a = a;
    r.body_b = b;
    failure_log_.push_back(r);
  }
}

bool ClearanceQueryBase::CheckPoses(const std::vector<int>& group_a, const std::vector<int>& group_b) {
  for (const std::vector<int>* group : {&group_a, &group_b}) {
    for (int id : *group) {
      if (!body(id).pose_ok) return CountBadPose(group == &group_a ? id : -1, group == &group_b ? id : -1), false;
    }
  }
  return true;
}

bool ClearanceQueryBase::IsConsistent(int a, int sa, int b, int sb, const RawDistance& raw,
                                      ClearanceFailureRecord* why) const {
  const Shape& A = body(a).shapes[static_cast<size_t>(sa)];
  const Shape& B = body(b).shapes[static_cast<size_t>(sb)];
  const Eigen::Vector3d& c_WA = A.bounds.center_W;
  const Eigen::Vector3d& c_WB = B.bounds.center_W;
  const double D = (c_WA - c_WB).norm();
  const double d = raw.distance;
  const double tol = kWitnessAbsTolerance + kWitnessRelTolerance * std::abs(d);
  // Bounds from the bounding spheres: the distance is at most D + rA + rB
  // (no two points are farther apart), and at least D - rA - rB (moving A
  // that far along the centres' line separates the spheres). FCL answers an
  // unsupported pair with DBL_MAX: caught here.
  auto fail = [&](ClearanceFailure reason) {
    if (why) {
      why->reason = reason;
      why->distance = d;
      why->witness_gap = (raw.p_WA - raw.p_WB).norm();
    }
    return false;
  };
  if (!(std::isfinite(d) && raw.p_WA.allFinite() && raw.p_WB.allFinite())) return fail(ClearanceFailure::kNonFinite);
  if (!(d <= D + A.bounds.radius + B.bounds.radius + tol && d >= D - A.bounds.radius - B.bounds.radius - tol)) {
    return fail(ClearanceFailure::kOutOfBounds);
  }
  if (std::abs((raw.p_WA - raw.p_WB).norm() - std::abs(d)) > tol) return fail(ClearanceFailure::kWitnessDistance);
  if (std::abs(d) <= kNhatMinDistance) return true;  // touching: no direction to check against
  // The witnesses on the shapes' supporting planes across n: p_WA the point
  // of A least far along n, p_WB the point of B farthest along n. Then d is
  // the gap between A and B along n, which is never above the true signed
  // distance (that is the largest gap over all directions): an accepted
  // answer can be too small, never too large.
  const Eigen::Vector3d n = (raw.p_WA - raw.p_WB) / d;
  const double min_A = n.dot(c_WA) - SupportS(A.posed.shape, A.X_WS.linear().transpose() * -n);
  const double max_B = n.dot(c_WB) + SupportS(B.posed.shape, B.X_WS.linear().transpose() * n);
  const double plane_error = std::max(std::abs(n.dot(raw.p_WA) - min_A), std::abs(n.dot(raw.p_WB) - max_B));
  if (plane_error <= tol) return true;
  fail(ClearanceFailure::kWitnessPlane);
  if (why) why->plane_error = plane_error;
  return false;
}

SignedDistancePair ClearanceQueryBase::CalcCheckedShapeDistance(int a, int sa, int b, int sb) {
  ClearanceFailureRecord why;
  SignedDistancePair own = CalcOwnShapeDistance(a, sa, b, sb, &why);
  if (own.valid) return own;
  ++failures_;
  ++failures_by_[static_cast<size_t>(why.reason)];
  ClearanceFailureRecord fallback_why;
  if (fallback_) {
    // The fallback poses the two bodies as here (lazily: only for the pairs this backend fails).
    auto* fb = static_cast<ClearanceQueryBase*>(fallback_.get());
    fb->SetPose(a, body(a).X_WB);
    fb->SetPose(b, body(b).X_WB);
    const SignedDistancePair r = fb->CalcOwnShapeDistance(a, sa, b, sb, &fallback_why);
    if (r.valid) {
      ++rescued_;
      if (rescue_log_.size() < kFailureLogSize) rescue_log_.push_back(why);
      return r;
    }
    ++fb->failures_;
    ++fb->failures_by_[static_cast<size_t>(fallback_why.reason)];
  }
  ++unanswered_;
  if (failure_log_.size() < kFailureLogSize) failure_log_.push_back(why);
  if (fallback_ && failure_log_.size() < kFailureLogSize) failure_log_.push_back(fallback_why);
  return own;
}

SignedDistancePair ClearanceQueryBase::CalcOwnShapeDistance(int a, int sa, int b, int sb, ClearanceFailureRecord* why) {
  ++pair_queries_;
  *why = ClearanceFailureRecord{};
  why->backend = backend();
  why->body_a = a;
  why->body_b = b;
  why->shape_a = sa;
  why->shape_b = sb;
  RawDistance raw;
  bool ok = false;
  try {
    no_answer_detail_.clear();
    ok = CalcShapeDistance(a, sa, b, sb, &raw);
    if (!ok) {
      why->reason = ClearanceFailure::kNoAnswer;
      why->what = no_answer_detail_;
    }
    ok = ok && IsConsistent(a, sa, b, sb, raw, why);
  } catch (const std::exception& e) {
    ok = false;  // a backend's exception is a failed query, never a distance
    why->reason = ClearanceFailure::kThrew;
    why->what = e.what();
  } catch (...) {
    ok = false;
    why->reason = ClearanceFailure::kThrew;
    why->what = "an exception not derived from std::exception";
  }
  if (!ok) return Unknown(a, b);
  SignedDistancePair out = Unknown(a, b);
  out.distance = raw.distance;
  out.p_WA = raw.p_WA;
  out.p_WB = raw.p_WB;
  const Eigen::Vector3d c = body(a).shapes[static_cast<size_t>(sa)].bounds.center_W -
                            body(b).shapes[static_cast<size_t>(sb)].bounds.center_W;
  if (std::abs(raw.distance) > kNhatMinDistance) {
    out.nhat_BA_W = (raw.p_WA - raw.p_WB) / raw.distance;
    out.nhat_well_defined = true;
  } else if (raw.nhat_BA_W.allFinite() && std::abs(raw.nhat_BA_W.norm() - 1.0) < 1e-6) {
    out.nhat_BA_W = raw.nhat_BA_W.normalized();
  } else if (c.norm() > 0.0) {
    out.nhat_BA_W = c.normalized();
  } else {
    out.nhat_BA_W = Eigen::Vector3d::UnitZ();
  }
  out.valid = true;
  return out;
}

SignedDistancePair ClearanceQueryBase::ComputePair(int a, int b) {
  CheckId("ClearanceQuery::ComputePair", a);
  CheckId("ClearanceQuery::ComputePair", b);
  if (a == b) {
    throw std::invalid_argument("ClearanceQuery::ComputePair: body " + std::to_string(a) + " ('" + body(a).name +
                                "') given twice (a body's distance to itself is not defined)");
  }
  if (!body(a).pose_ok || !body(b).pose_ok) {
    CountBadPose(a, b);
    return Unknown(a, b);
  }
  // One body pair: its shape pairs by increasing lower bound.
  return ComputeMinimumUnchecked(&a, 1, &b, 1);
}

SignedDistancePair ClearanceQueryBase::ComputeMinimum(const std::vector<int>& group_a, const std::vector<int>& group_b) {
  CheckGroups("ClearanceQuery::ComputeMinimum", group_a, group_b);
  if (!CheckPoses(group_a, group_b)) return Unknown(-1, -1);
  return ComputeMinimumUnchecked(group_a.data(), group_a.size(), group_b.data(), group_b.size());
}

double ClearanceQueryBase::SupportLowerBound(const Shape& a, const Shape& b) {
  // The gap between the shapes along the line from a's centre to b's: no
  // two points of them are closer than that.
  const Eigen::Vector3d c = b.bounds.center_W - a.bounds.center_W;
  const double D = c.norm();
  if (!(D > 0.0)) return -std::numeric_limits<double>::infinity();
  const Eigen::Vector3d u = c / D;
  return D - SupportS(a.posed.shape, a.X_WS.linear().transpose() * u) -
         SupportS(b.posed.shape, b.X_WS.linear().transpose() * -u);
}

SignedDistancePair ClearanceQueryBase::ComputeMinimumUnchecked(const int* group_a, size_t na, const int* group_b,
                                                               size_t nb) {
  const auto by_bound = [](const Candidate& x, const Candidate& y) { return x.lower_bound > y.lower_bound; };
  SignedDistancePair best = Unknown(-1, -1);
  double best_d = std::numeric_limits<double>::infinity();
  double failed_bound = std::numeric_limits<double>::infinity();  // smallest lower bound of a failed pair
  int failed_a = -1, failed_b = -1;
  // Pops the candidate of least bound from `heap` while that bound is below
  // the best distance; a bound below `max_level` is first tightened
  // (`tighten(c, level)`) and the candidate put back. Returns false when the
  // heap has nothing nearer.
  const auto next = [&](std::vector<Candidate>* heap, int max_level, const auto& tighten, Candidate* out) {
    while (!heap->empty()) {
      std::pop_heap(heap->begin(), heap->end(), by_bound);
      Candidate c = heap->back();
      heap->pop_back();
      if (c.lower_bound >= best_d) return false;  // nothing left can be nearer
      if (c.level == max_level) {
        *out = c;
        return true;
      }
      ++c.level;
      c.lower_bound = std::max(c.lower_bound, tighten(c, c.level));
      if (c.lower_bound < best_d) {
        heap->push_back(c);
        std::push_heap(heap->begin(), heap->end(), by_bound);
      }
    }
    return false;
  };

  // Body pairs, nearest bound first. With several bodies in B, each body
  // of A first enters against B's whole volume (b = -1, the box around B's
  // boxes) and meets B's bodies one by one only when that comes up.
  body_pairs_.clear();
  BoundingVolume group_b_volume;
  if (nb > 2) {
    Eigen::AlignedBox3d box;
    for (size_t j = 0; j < nb; ++j) {
      const BoundingVolume& v = body(group_b[j]).bounds;
      box.extend(v.center_W - v.aabb_half_W);
      box.extend(v.center_W + v.aabb_half_W);
    }
    group_b_volume.center_W = box.center();
    group_b_volume.half_F = group_b_volume.aabb_half_W = 0.5 * box.sizes();
    group_b_volume.radius = group_b_volume.half_F.norm();
    for (size_t i = 0; i < na; ++i) {
      body_pairs_.push_back({TightLowerBound(body(group_a[i]).bounds, group_b_volume), group_a[i], -1, 0});
    }
  } else {
    for (size_t i = 0; i < na; ++i) {
      for (size_t j = 0; j < nb; ++j) {
        body_pairs_.push_back(
            {SphereLowerBound(body(group_a[i]).bounds, body(group_b[j]).bounds), group_a[i], group_b[j], 0});
      }
    }
  }
  std::make_heap(body_pairs_.begin(), body_pairs_.end(), by_bound);
  const auto tighten_bodies = [&](const Candidate& c, int) {
    if (c.b >= 0) return TightLowerBound(body(c.a).bounds, body(c.b).bounds);
    // Body a against all of B: now against each of B's bodies.
    for (size_t j = 0; j < nb; ++j) {
      const double lb = SphereLowerBound(body(c.a).bounds, body(group_b[j]).bounds);
      if (lb < best_d) {
        body_pairs_.push_back({lb, c.a, group_b[j], 0});
        std::push_heap(body_pairs_.begin(), body_pairs_.end(), by_bound);
      }
    }
    return std::numeric_limits<double>::infinity();  // the group candidate itself is done
  };
  Candidate bodies{};
  while (next(&body_pairs_, 1, tighten_bodies, &bodies)) {
    const Body& A = body(bodies.a);
    const Body& B = body(bodies.b);
    // Their shape pairs, nearest bound first.
    shape_pairs_.clear();
    for (size_t i = 0; i < A.shapes.size(); ++i) {
      for (size_t j = 0; j < B.shapes.size(); ++j) {
        const double lb = SphereLowerBound(A.shapes[i].bounds, B.shapes[j].bounds);
        if (lb < best_d) shape_pairs_.push_back({lb, static_cast<int>(i), static_cast<int>(j), 0});
      }
    }
    std::make_heap(shape_pairs_.begin(), shape_pairs_.end(), by_bound);
    const auto tighten_shapes = [&](const Candidate& c, int level) {
      const Shape& sa = A.shapes[static_cast<size_t>(c.a)];
      const Shape& sb = B.shapes[static_cast<size_t>(c.b)];
      return level == 1 ? TightLowerBound(sa.bounds, sb.bounds) : SupportLowerBound(sa, sb);
    };
    Candidate shapes{};
    while (next(&shape_pairs_, 2, tighten_shapes, &shapes)) {
      const SignedDistancePair r = CalcCheckedShapeDistance(bodies.a, shapes.a, bodies.b, shapes.b);
      if (!r.valid) {
        if (shapes.lower_bound < failed_bound) {
          failed_bound = shapes.lower_bound;
          failed_a = bodies.a;
          failed_b = bodies.b;
        }
      } else if (r.distance < best_d) {
        best = r;
        best_d = r.distance;
      }
    }
  }
  return ResolveMinimum(best, failed_bound, failed_a, failed_b);
}

SignedDistancePair ClearanceQueryBase::ResolveMinimum(const SignedDistancePair& best, double failed_bound, int failed_a,
                                                      int failed_b) {
  // A failed pair whose lower bound is not above the best could have been
  // the minimum: the answer is unknown (and names that pair).
  if (failed_bound <= (best.valid ? best.distance : std::numeric_limits<double>::infinity())) {
    return Unknown(failed_a, failed_b);
  }
  return best;
}

}  // namespace safecell::twin::internal
