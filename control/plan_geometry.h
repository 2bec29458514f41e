#pragma once
// Plan-view (floor-plane) geometry for the leader's protective layer: a
// capsule is a segment swept by a disc (a disc when its ends coincide), a box
// is an axis-aligned rectangle; each has a vertical extent [z_lo, z_hi].
// Bodies that stand on the floor (robots, people, stations) are treated as
// vertical prisms: their plan-view distance is a lower bound on the 3-D
// distance of any two of their points whose heights overlap, which is what
// makes it a safe distance to act on. Distances are signed (negative: the
// plan shapes overlap, by the depth of the least translation that separates
// them).

#include <Eigen/Core>

namespace safecell::control {

using Vector2 = Eigen::Vector2d;

struct PlanCapsule {
  Vector2 a = Vector2::Zero(), b = Vector2::Zero();  // segment ends, world plan, m
  double radius = 0.0;                               // m
  double z_lo = 0.0, z_hi = 0.0;                     // m, world heights
};

struct PlanBox {
  Vector2 center = Vector2::Zero();
  Vector2 half = Vector2::Zero();  // half extents along world x, y, m
  double z_lo = 0.0, z_hi = 0.0;
};

// A signed plan distance between shape A and shape B with its geometry:
// `normal` is the unit direction from B towards A (moving A along it
// increases the distance at rate 1, to first order), `witness_a` the point
// of A's core (its segment, not its swept surface) where the distance is
// attained: the material point whose velocity changes the distance.
struct PlanDistance {
  double distance = 0.0;
  Vector2 normal = Vector2::UnitX();
  Vector2 witness_a = Vector2::Zero();
};

// The closest point of segment [a, b] to p.
Vector2 ClosestPointOnSegment(const Vector2& a, const Vector2& b, const Vector2& p);

// Capsule (A) to a disc of radius r at p (B).
PlanDistance CapsuleToDisc(const PlanCapsule& capsule, const Vector2& p, double r);

// Capsule (A) to box (B): exact when apart (the minimum over the segment's
// ends to the box and the box's corners to the segment); when they overlap,
// minus the least overlap over the separating axes (x, y, the segment's
// normal).
PlanDistance CapsuleToBox(const PlanCapsule& capsule, const PlanBox& box);

// Whether two vertical extents overlap (touching counts).
inline bool HeightsOverlap(double lo_a, double hi_a, double lo_b, double hi_b) {
  return lo_a <= hi_b && lo_b <= hi_a;
}

}  // namespace safecell::control
