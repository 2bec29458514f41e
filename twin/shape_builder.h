#pragma once
// Parametric solids for the project's own meshes: each is a closed, convex
// TriangleMesh with outward (counter-clockwise) triangles.

#include <string>

#include "twin/mesh.h"

namespace safecell::twin {

// An axis-aligned box of half extents h around c, then posed by X.
TriangleMesh MakeBox(const std::string& name, const Eigen::Vector3d& half, const Eigen::Isometry3d& X);
// A cylinder (or frustum: r0 at p0, r1 at p1) between two points.
TriangleMesh MakeCylinder(const std::string& name, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r0,
                          double r1, int segments = 24);
// A capsule: a cylinder of radius r between p0 and p1 with hemispherical caps.
TriangleMesh MakeCapsule(const std::string& name, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r,
                         int segments = 20, int cap_rings = 5);
// An ellipsoid with semi-axes `radii` around c (axis-aligned, then posed by X).
TriangleMesh MakeEllipsoid(const std::string& name, const Eigen::Vector3d& radii, const Eigen::Isometry3d& X,
                           int segments = 20, int rings = 12);
// A vertical prism: the convex polygon `xy` (counter-clockwise) extruded from z0 to z1, posed by X.
TriangleMesh MakePrism(const std::string& name, const std::vector<Eigen::Vector2d>& xy, double z0, double z1,
                       const Eigen::Isometry3d& X);

// Pose helpers.
Eigen::Isometry3d Translation(double x, double y, double z);

}  // namespace safecell::twin
