#include "twin/clearance_query.h"

#include <cstdio>
#include <stdexcept>

#include "twin/clearance_query_base.h"

namespace safecell::twin {

ConvexShape ConvexShape::Sphere(double radius) {
  ConvexShape s;
  s.kind = ShapeKind::kSphere;
  s.radius = radius;
  return s;
}

ConvexShape ConvexShape::Box(const Eigen::Vector3d& half_extents) {
  ConvexShape s;
  s.kind = ShapeKind::kBox;
  s.half_extents = half_extents;
  return s;
}

ConvexShape ConvexShape::Capsule(double radius, double half_length) {
  ConvexShape s;
  s.kind = ShapeKind::kCapsule;
  s.radius = radius;
  s.half_length = half_length;
  return s;
}

ConvexShape ConvexShape::Hull(TriangleMesh mesh) {
  ConvexShape s;
  s.kind = ShapeKind::kConvexHull;
  s.hull = std::move(mesh);
  return s;
}

const char* ToString(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kCapsule:
      return "capsule";
    case ShapeKind::kConvexHull:
      return "convex hull";
  }
  return "?";
}

const char* ToString(ClearanceBackend backend) {
  switch (backend) {
    case ClearanceBackend::kFcl:
      return "fcl";
    case ClearanceBackend::kBullet:
      return "bullet";
  }
  return "?";
}

const char* ToString(ClearanceFailure reason) {
  switch (reason) {
    case ClearanceFailure::kBadPose:
      return "bad_pose";
    case ClearanceFailure::kThrew:
      return "threw";
    case ClearanceFailure::kNoAnswer:
      return "no_answer";
    case ClearanceFailure::kNonFinite:
      return "non_finite";
    case ClearanceFailure::kOutOfBounds:
      return "out_of_bounds";
    case ClearanceFailure::kWitnessDistance:
      return "witness_distance";
    case ClearanceFailure::kWitnessPlane:
      return "witness_plane";
  }
  return "?";
}

std::string ClearanceFailureRecord::Describe(const std::string& name_a, const std::string& name_b) const {
  char buf[320];
  const char* who = backend == ClearanceBackend::kFcl ? "FCL" : "Bullet";
  switch (reason) {
    case ClearanceFailure::kBadPose:
      std::snprintf(buf, sizeof(buf), "a pose that is not finite or not rigid");
      break;
    case ClearanceFailure::kThrew:
      std::snprintf(buf, sizeof(buf), "%s threw: %.160s", who, what.c_str());
      break;
    case ClearanceFailure::kNoAnswer:
      std::snprintf(buf, sizeof(buf), "%s had no answer%s%.180s", who, what.empty() ? "" : ": ", what.c_str());
      break;
    case ClearanceFailure::kNonFinite:
      std::snprintf(buf, sizeof(buf), "%s answered a non-finite distance or witness (distance %g m)", who, distance);
      break;
    case ClearanceFailure::kOutOfBounds:
      std::snprintf(buf, sizeof(buf), "%s answered %g m, outside what the bounding spheres allow", who, distance);
      break;
    case ClearanceFailure::kWitnessDistance:
      std::snprintf(buf, sizeof(buf), "%s: witnesses %.6g m apart for a distance of %.6g m", who, witness_gap, distance);
      break;
    case ClearanceFailure::kWitnessPlane:
      std::snprintf(buf, sizeof(buf), "%s: distance %.6g m, witnesses %.3g m off the shapes' supporting planes", who,
                    distance, plane_error);
      break;
  }
  std::string out = buf;
  out += " (" + name_a + (shape_a >= 0 ? " #" + std::to_string(shape_a) : std::string()) + " vs " + name_b +
         (shape_b >= 0 ? " #" + std::to_string(shape_b) : std::string()) + ")";
  return out;
}

}  // namespace safecell::twin
