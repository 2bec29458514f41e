#include "control/load_transport_path.h"

#include <gtest/gtest.h>

namespace safecell::control {
namespace {

struct PathFixture : ::testing::Test {
  PathFixture()
      : task(3),
        path(task,
             {{Vector3(-3, 1.8, 0.85), 0.0, 0.0, 2.0},
              {Vector3(-3, 1.8, 1.1), 0.0, 2.0, 0.0},
              {Vector3(3, 0, 1.1), 0.4, 16.0, 1.0}},
             {{Vector3(0, 0.45, 0), Vector3(0.1, 0.0, 0.0)},
              {Vector3(-0.39, -0.225, 0), Vector3::Zero()},
              {Vector3(0.39, -0.225, 0), Vector3(0.0, 0.05, -0.02)}}) {}
  TaskFunction task;
  LoadTransportPath path;
};

TEST_F(PathFixture, TimelineFromMovesAndDwells) {
  EXPECT_DOUBLE_EQ(path.final_s(), 2.0 + 2.0 + 16.0 + 1.0);
  EXPECT_DOUBLE_EQ(path.ArrivalS(1), 4.0);
  EXPECT_DOUBLE_EQ(path.ArrivalS(2), 20.0);
}

// DwellEnd: the end of the rest that s lies in, s itself on a move; and over
// [s, DwellEnd(s)] the poses do not change.
TEST_F(PathFixture, DwellEndIsWhereTheRestEnds) {
  EXPECT_DOUBLE_EQ(path.DwellEnd(0.0), 2.0);
  EXPECT_DOUBLE_EQ(path.DwellEnd(1.3), 2.0);
  EXPECT_DOUBLE_EQ(path.DwellEnd(2.0), 2.0);   // the lift starts here
  EXPECT_DOUBLE_EQ(path.DwellEnd(3.0), 3.0);   // on the lift
  EXPECT_DOUBLE_EQ(path.DwellEnd(4.0), 4.0);   // waypoint 1 has no dwell
  EXPECT_DOUBLE_EQ(path.DwellEnd(20.5), 21.0);
  EXPECT_DOUBLE_EQ(path.DwellEnd(21.0), 21.0);  // the path's end
  Vector x0, x1, dx, ddx;
  path.PosesAt(0.0, &x0, &dx, &ddx);
  path.PosesAt(path.DwellEnd(0.0) - 1e-12, &x1, &dx, &ddx);
  EXPECT_EQ((x1 - x0).norm(), 0.0);
}

// Analytic d/ds and d2/ds2 against central differences. With |sigma| < 10 and
// quintic moves of >= 2 s: h = 1e-5 for the first derivative (truncation
// ~1e-9, rounding 1e-15/h ~ 1e-10), h = 1e-4 for the second (truncation
// h^2 |x''''| / 12 ~ 1e-8, rounding 4e-15 / h^2 ~ 4e-7).
TEST_F(PathFixture, DerivativesMatchFiniteDifferences) {
  PathSample a, b, c;
  for (double s : {0.5, 2.7, 3.99, 5.0, 11.3, 19.5}) {
    path.SampleAt(s, &b);
    for (double h : {1e-5, 1e-4}) {
      path.SampleAt(s - h, &a);
      path.SampleAt(s + h, &c);
      if (h == 1e-5) {
        EXPECT_LT(((c.sigma - a.sigma) / (2 * h) - b.dsigma).cwiseAbs().maxCoeff(), 1e-8) << "s = " << s;
      } else {
        EXPECT_LT(((c.sigma - 2 * b.sigma + a.sigma) / (h * h) - b.ddsigma).cwiseAbs().maxCoeff(), 1e-6) << "s = " << s;
      }
    }
  }
}

TEST_F(PathFixture, RestsAtWaypointsAndHoldsTheFormation) {
  PathSample at, later;
  path.SampleAt(4.0, &at);
  EXPECT_LT(at.dsigma.norm(), 1e-12);
  EXPECT_LT(at.ddsigma.norm(), 1e-12);
  EXPECT_TRUE(at.sigma.head<3>().isApprox(Vector3(-3, 1.8, 1.1)));  // symmetric grasps: centroid = load
  path.SampleAt(30.0, &later);                                          // past the end: at rest at the end
  EXPECT_TRUE(later.sigma.head<3>().isApprox(Vector3(3, 0, 1.1)));
  // Fixed formation in the load frame: |x3 - x2| is constant while the load yaws.
  Vector x, dx, ddx;
  path.PosesAt(0.0, &x, &dx, &ddx);
  const double span0 = (x.segment<3>(12) - x.segment<3>(6)).norm();
  path.PosesAt(12.0, &x, &dx, &ddx);
  EXPECT_NEAR((x.segment<3>(12) - x.segment<3>(6)).norm(), span0, 1e-12);
  EXPECT_GT(x(3), 0.1);  // worker 1's tool yaw = grasp yaw + load yaw
}

TEST(LoadTransportPath, RejectsBadWaypoints) {
  const TaskFunction task(2);
  const std::vector<GraspFrame> g(2);
  EXPECT_THROW(LoadTransportPath(task, {{Vector3::Zero(), 0, 0, 0}}, g), std::invalid_argument);
  EXPECT_THROW(LoadTransportPath(task, {{Vector3::Zero(), 0, 0, 0}, {Vector3::Ones(), 0, 0.0, 0}}, g),
               std::invalid_argument);
  EXPECT_THROW(LoadTransportPath(task, {{Vector3::Zero(), 0, 0, 0}, {Vector3::Ones(), 0, 1.0, 0}}, {GraspFrame{}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace safecell::control
