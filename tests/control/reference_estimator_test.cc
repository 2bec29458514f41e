#include "control/reference_estimator.h"

#include <gtest/gtest.h>

#include <random>

#include "control/graph.h"

namespace safecell::control {
namespace {

struct EstimatorRun {
  double t_settle = -1.0;     // first t after which max_i |z_i - zeta_d| < 1e-3 for good
  double residual_z = 0.0;    // max |z_i - zeta_d| over the last second
  double residual_w = 0.0;    // max |w_i - zeta_dot_d| over the last second
};

// A network of estimators (7)-(9) with leader 0 and a static reference,
// integrated with step dt (semi-implicit Euler, as WorkerAgent does).
EstimatorRun RunNetwork(const CommGraph& g, double dt, double t_end) {
  const int n = g.num_nodes(), m = 2;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vector zeta_d = (Vector(m) << 0.7, -0.4).finished();
  const Vector zeta_dot_d = Vector::Zero(m);
  std::vector<Vector> z(n), w(n);
  for (int i = 0; i < n; ++i) {
    z[i] = zeta_d + Vector::NullaryExpr(m, [&] { return u(rng); });
    w[i] = Vector::Zero(m);
  }
  EstimatorGains gains;  // the paper's k1 = 200, k2 = 10
  EstimatorRun out;
  Vector alpha, ui;
  std::vector<Vector> unext(n);
  const long steps = std::lround(t_end / dt);
  double last_bad = 0.0;
  for (long k = 0; k <= steps; ++k) {
    const double t = k * dt;
    double err_z = 0.0, err_w = 0.0;
    for (int i = 0; i < n; ++i) {
      err_z = std::max(err_z, (z[i] - zeta_d).cwiseAbs().maxCoeff());
      err_w = std::max(err_w, (w[i] - zeta_dot_d).cwiseAbs().maxCoeff());
    }
    if (err_z >= 1e-3) last_bad = t;
    if (t >= t_end - 1.0) {
      out.residual_z = std::max(out.residual_z, err_z);
      out.residual_w = std::max(out.residual_w, err_w);
    }
    for (int i = 0; i < n; ++i) {
      std::vector<const Vector*> zn, wn;
      for (int j : g.neighbours(i)) {
        zn.push_back(&z[j]);
        wn.push_back(&w[j]);
      }
      const ReferenceSignal ref = i == 0 ? ReferenceSignal{&zeta_d, &zeta_dot_d} : ReferenceSignal{};
      CalcEstimatorInput(gains, z[i], w[i], zn, wn, ref, &alpha, &unext[i]);
    }
    for (int i = 0; i < n; ++i) {
      w[i] += dt * unext[i];
      z[i] += dt * w[i];
    }
  }
  out.t_settle = last_bad;
  return out;
}

// Finite time: the estimates settle at a fixed time, and what remains after
// it is discretization chatter that shrinks with the step (an asymptotic
// estimator would leave a residual set by t_end, not by dt).
void ExpectFiniteTimeConvergence(const CommGraph& g) {
  const EstimatorRun coarse = RunNetwork(g, 1e-4, 4.0);
  const EstimatorRun fine = RunNetwork(g, 1e-5, 4.0);
  EXPECT_GT(coarse.t_settle, 0.0);
  EXPECT_LT(coarse.t_settle, 3.0);
  EXPECT_NEAR(fine.t_settle, coarse.t_settle, 0.25);
  EXPECT_LT(fine.residual_z, 1e-5);
  EXPECT_LT(fine.residual_z, 0.1 * coarse.residual_z + 1e-12);  // ~dt^2 chatter
  // w chatters at k1 dt: bounded, and shrinking with dt.
  EXPECT_LT(coarse.residual_w, 200.0 * 1e-4 * 5);
  EXPECT_LT(fine.residual_w, coarse.residual_w);
}

TEST(ReferenceEstimator, ReachesAStaticReferenceInFiniteTimeOnAThreeNodePath) {
  ExpectFiniteTimeConvergence(CommGraph(3, {{0, 1}, {1, 2}}));
}

TEST(ReferenceEstimator, ReachesAStaticReferenceInFiniteTimeOnAFiveNodeRing) {
  ExpectFiniteTimeConvergence(CommGraph(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 0}}));
}

TEST(ReferenceEstimator, InputIsComponentwiseSignOfTheSlidingVariable) {
  EstimatorGains gains{3.0, 2.0};
  const Vector z = (Vector(3) << 0.0, 1.0, 0.0).finished(), w = Vector::Zero(3);
  const Vector zd = (Vector(3) << 4.0, 0.0, 0.0).finished(), wd = (Vector(3) << -5.0, 0.0, 0.0).finished();
  Vector alpha, u;
  CalcEstimatorInput(gains, z, w, {}, {}, ReferenceSignal{&zd, &wd}, &alpha, &u);
  // alpha = (4, -1, 0), alpha_dot = (-5, 0, 0); s = (-5 + 2*2, 0 - 2, 0).
  EXPECT_TRUE(alpha.isApprox((Vector(3) << 4.0, -1.0, 0.0).finished()));
  EXPECT_EQ(u, (Vector(3) << -3.0, -3.0, 0.0).finished());
}

}  // namespace
}  // namespace safecell::control
