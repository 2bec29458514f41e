// control/plan_geometry.h on hand-made cases: the capsule's distances to a
// disc and to a box against their closed forms, apart and overlapping.
#include "control/plan_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace safecell::control {
namespace {

TEST(PlanGeometry, CapsuleToDiscIsTheClosedForm) {
  const PlanCapsule c{Vector2(0, 0), Vector2(2, 0), 0.3, 0, 1};
  // Beside the segment: distance to the line minus both radii.
  PlanDistance d = CapsuleToDisc(c, Vector2(1.0, 1.5), 0.2);
  EXPECT_NEAR(d.distance, 1.5 - 0.3 - 0.2, 1e-15);
  EXPECT_NEAR(d.normal.y(), -1.0, 1e-15);  // from the disc towards the capsule
  EXPECT_NEAR(d.witness_a.x(), 1.0, 1e-15);
  // Beyond an end: distance to the end point.
  d = CapsuleToDisc(c, Vector2(5.0, 4.0), 0.0);
  EXPECT_NEAR(d.distance, 5.0 - 0.3, 1e-15);
  // Overlapping: negative by the overlap.
  d = CapsuleToDisc(c, Vector2(1.0, 0.1), 0.5);
  EXPECT_NEAR(d.distance, 0.1 - 0.8, 1e-15);
}

TEST(PlanGeometry, CapsuleToBoxApartAndOverlapping) {
  const PlanBox box{Vector2(0, 0), Vector2(1.0, 0.5), 0, 1};
  // A disc (degenerate capsule) off a corner: Euclidean to the corner.
  PlanCapsule disc{Vector2(4, 4.5), Vector2(4, 4.5), 0.5, 0, 1};
  PlanDistance d = CapsuleToBox(disc, box);
  EXPECT_NEAR(d.distance, 5.0 - 0.5, 1e-12);
  EXPECT_NEAR(d.normal.x(), 0.6, 1e-12);
  EXPECT_NEAR(d.normal.y(), 0.8, 1e-12);
  // A segment passing over a corner at 45 degrees: corner to the segment.
  const PlanCapsule diag{Vector2(1.5, 0.0), Vector2(0.0, 1.5), 0.0, 0, 1};
  d = CapsuleToBox(diag, box);
  // The line x + y = 1.5 is 0 / sqrt(2) from (1, 0.5): touching.
  EXPECT_NEAR(d.distance, 0.0, 1e-12);
  // A capsule through the box along x, 0.2 above its centre line, radius
  // 0.1: the least separating translation is up, 0.5 - 0.2 = 0.3 (down would
  // take 0.7, along x 4), plus the radius.
  const PlanCapsule through{Vector2(-3, 0.2), Vector2(3, 0.2), 0.1, 0, 1};
  d = CapsuleToBox(through, box);
  EXPECT_NEAR(d.distance, -0.3 - 0.1, 1e-12);
  EXPECT_NEAR(d.normal.y(), 1.0, 1e-12);  // out through the top side
}

}  // namespace
}  // namespace safecell::control
