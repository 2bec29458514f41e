#include "twin/clearance_query.h"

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

std::unique_ptr<ClearanceQuery> MakeClearanceQuery(ClearanceBackend backend) {
  switch (backend) {
    case ClearanceBackend::kFcl:
      return internal::MakeFclClearanceQuery();
    case ClearanceBackend::kBullet:
      return internal::MakeBulletClearanceQuery();
  }
  throw std::invalid_argument("MakeClearanceQuery: unknown backend " + std::to_string(static_cast<int>(backend)) +
                              " (expected ClearanceBackend::kFcl or kBullet)");
}

}  // namespace safecell::twin
