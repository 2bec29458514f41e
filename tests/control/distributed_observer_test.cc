#include "control/distributed_observer.h"

#include <gtest/gtest.h>

#include <random>

#include "control/graph.h"

namespace safecell::control {
namespace {

// With the exact zeta (z_i = k_sigma J x for a cell at rest), every agent's
// estimate of the whole cell converges to x although each measures only its
// own block.
TEST(DistributedObserver, EveryAgentConvergesToTheWholeCell) {
  const int n = 3;
  const TaskFunction task(n);
  const CommGraph g(n, {{0, 1}, {1, 2}});
  const ObserverGains gains;  // k_o = 20, k_sigma = 10
  std::mt19937_64 rng(2);
  std::normal_distribution<double> nd(0.0, 1.0);
  Vector x(task.dim());
  for (int i = 0; i < x.size(); ++i) x(i) = nd(rng);
  Vector z;
  task.Apply(x, &z);
  z *= gains.k_sigma;
  std::vector<Vector> xh(n), rate(n);
  for (int i = 0; i < n; ++i) xh[i] = x + Vector::NullaryExpr(x.size(), [&] { return 0.5 * nd(rng); });
  double e0 = 0.0;
  for (int i = 0; i < n; ++i) e0 += (xh[i] - x).squaredNorm();
  Vector scratch;
  const double dt = 1e-3;
  for (int k = 0; k < 3000; ++k) {
    for (int i = 0; i < n; ++i) {
      std::vector<const Vector*> nb;
      for (int j : g.neighbours(i)) nb.push_back(&xh[j]);
      CalcObserverRate(task, gains, i, xh[i], x.segment<6>(6 * i), z, nb, &scratch, &rate[i]);
    }
    for (int i = 0; i < n; ++i) xh[i] += dt * rate[i];
  }
  double e = 0.0;
  for (int i = 0; i < n; ++i) e += (xh[i] - x).squaredNorm();
  EXPECT_GT(std::sqrt(e0), 0.5);
  // The slowest mode decays at least at k_sigma = 10/s: e^-30 after 3 s.
  EXPECT_LT(std::sqrt(e), 1e-9 * std::sqrt(e0));
}

TEST(DistributedObserver, RateMatchesEquationTen) {
  const TaskFunction task(2);
  ObserverGains gains{2.0, 3.0};
  const Vector xh = Vector::LinSpaced(12, 0.0, 1.1), xj = Vector::LinSpaced(12, 1.0, -1.0);
  Vector6 xi = Vector6::Constant(0.5);
  const Vector z = Vector::LinSpaced(12, -0.3, 0.3);
  Vector scratch, rate;
  CalcObserverRate(task, gains, 1, xh, xi, z, {&xj}, &scratch, &rate);
  Matrix Pi = Matrix::Zero(12, 12);
  Pi.block(6, 6, 6, 6).setIdentity();
  Vector x_full = Vector::Zero(12);
  x_full.segment(6, 6) = xi;
  const Vector expected = gains.k_o * ((xj - xh) + Pi * (x_full - xh)) +
                          task.J_sigma_inverse() * (z - gains.k_sigma * task.J_sigma() * xh);
  EXPECT_TRUE(rate.isApprox(expected, 1e-12));
}

}  // namespace
}  // namespace safecell::control
