#include "control/plan_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace safecell::control {
namespace {

// Unit vector of v, or `fallback` when v is (numerically) zero.
Vector2 UnitOr(const Vector2& v, const Vector2& fallback) {
  const double n = v.norm();
  return n > 1e-12 ? Vector2(v / n) : fallback;
}

Vector2 ClampToBox(const PlanBox& box, const Vector2& p) {
  return p.cwiseMax(box.center - box.half).cwiseMin(box.center + box.half);
}

}  // namespace

Vector2 ClosestPointOnSegment(const Vector2& a, const Vector2& b, const Vector2& p) {
  const Vector2 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 1e-24) return a;
  const double u = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + u * ab;
}

PlanDistance CapsuleToDisc(const PlanCapsule& capsule, const Vector2& p, double r) {
  PlanDistance out;
  out.witness_a = ClosestPointOnSegment(capsule.a, capsule.b, p);
  const Vector2 d = out.witness_a - p;
  out.normal = UnitOr(d, Vector2::UnitX());
  out.distance = d.norm() - capsule.radius - r;
  return out;
}

PlanDistance CapsuleToBox(const PlanCapsule& capsule, const PlanBox& box) {
  const Vector2& a = capsule.a;
  const Vector2& b = capsule.b;
  // Separating axes: the box's two and the segment's normal.
  Vector2 axes[3] = {Vector2::UnitX(), Vector2::UnitY(), Vector2::Zero()};
  int num_axes = 2;
  const Vector2 ab = b - a;
  if (ab.norm() > 1e-12) axes[num_axes++] = Vector2(-ab.y(), ab.x()).normalized();
  double min_overlap = std::numeric_limits<double>::infinity();
  Vector2 min_axis = Vector2::UnitX();
  for (int k = 0; k < num_axes; ++k) {
    const Vector2& u = axes[k];
    const double sa = u.dot(a), sb = u.dot(b);
    const double rb = box.half.x() * std::abs(u.x()) + box.half.y() * std::abs(u.y());
    const double c = u.dot(box.center);
    // The translations along -u and +u that separate the projections; the
    // lesser is the overlap on this axis (negative: separated along u).
    const double down = std::max(sa, sb) - (c - rb);
    const double up = (c + rb) - std::min(sa, sb);
    const double overlap = std::min(down, up);
    if (overlap < min_overlap) {
      min_overlap = overlap;
      min_axis = up <= down ? u : Vector2(-u);
    }
  }
  PlanDistance out;
  if (min_overlap >= 0.0) {
    // Overlapping cores: minus the least separating translation.
    out.distance = -min_overlap - capsule.radius;
    out.normal = min_axis;
    out.witness_a = ClosestPointOnSegment(a, b, box.center);
    return out;
  }
  // Apart: the minimum is attained at a segment end or at a box corner.
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](const Vector2& on_segment, const Vector2& on_box) {
    const double dist = (on_segment - on_box).norm();
    if (dist < best) {
      best = dist;
      out.witness_a = on_segment;
      out.normal = UnitOr(on_segment - on_box, min_axis);
    }
  };
  consider(a, ClampToBox(box, a));
  consider(b, ClampToBox(box, b));
  for (int sx = -1; sx <= 1; sx += 2) {
    for (int sy = -1; sy <= 1; sy += 2) {
      const Vector2 corner = box.center + Vector2(sx * box.half.x(), sy * box.half.y());
      consider(ClosestPointOnSegment(a, b, corner), corner);
    }
  }
  out.distance = best - capsule.radius;
  return out;
}

}  // namespace safecell::control
