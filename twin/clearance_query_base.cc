// The backends' shared base, part 1 of 3: the body registry and the checks
// of what is registered (each shape a finite convex solid, each pose a
// finite rigid transform). The checks every answer passes, with the
// failure records and the fallback: clearance_answer_checks.cc; the
// broadphase: clearance_broadphase.cc.

#include "twin/clearance_query_base.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
  // meshes come from files with float coordinates, so coplanar faces are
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

}  // namespace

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
  // Unchanged (a static body, a robot at rest): the stored pose was rigid,
  // so this one is; no rigidity check, no bounds posed again.
  if (b.pose_ok && X_WB.matrix() == b.X_WB.matrix()) return;
  const bool ok = IsRigid(X_WB);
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

void ClearanceQueryBase::SetFallback(std::unique_ptr<ClearanceQuery> fallback) {
  if (!bodies_.empty() || (fallback && fallback->num_bodies() > 0)) {
    throw std::logic_error("ClearanceQuery::SetFallback: set the fallback before the first AddBody, on an empty query");
  }
  if (fallback && !dynamic_cast<ClearanceQueryBase*>(fallback.get())) {
    throw std::invalid_argument("ClearanceQuery::SetFallback: the fallback must be made by MakeClearanceQuery");
  }
  fallback_ = std::move(fallback);
}

}  // namespace safecell::twin::internal
