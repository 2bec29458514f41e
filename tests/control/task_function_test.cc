#include "control/task_function.h"

#include <gtest/gtest.h>

#include <random>

namespace safecell::control {
namespace {

Vector Random(int n, std::mt19937_64* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vector v(n);
  for (int i = 0; i < n; ++i) v(i) = g(*rng);
  return v;
}

TEST(TaskFunction, BlocksAreThePapers) {
  const TaskFunction t(3);
  std::mt19937_64 rng(3);
  const Vector x = Random(18, &rng);
  Vector sigma;
  t.Apply(x, &sigma);
  // sigma_1 = mean, sigma_2 = [x3 - x2; x2 - x1].
  EXPECT_TRUE(sigma.head(6).isApprox((x.segment(0, 6) + x.segment(6, 6) + x.segment(12, 6)) / 3.0));
  EXPECT_TRUE(sigma.segment(6, 6).isApprox(x.segment(12, 6) - x.segment(6, 6)));
  EXPECT_TRUE(sigma.segment(12, 6).isApprox(x.segment(6, 6) - x.segment(0, 6)));
}

TEST(TaskFunction, StructuredProductsMatchTheDenseMatrices) {
  std::mt19937_64 rng(5);
  for (int n = 2; n <= 7; ++n) {
    const TaskFunction t(n);
    const int m = t.dim();
    EXPECT_TRUE((t.J_sigma() * t.J_sigma_inverse()).isApprox(Matrix::Identity(m, m), 1e-12)) << n;
    const Vector x = Random(m, &rng);
    Vector sigma, back;
    t.Apply(x, &sigma);
    EXPECT_TRUE(sigma.isApprox(t.J_sigma() * x, 1e-13)) << n;
    t.ApplyInverse(sigma, &back);
    EXPECT_TRUE(back.isApprox(x, 1e-12)) << n;
    EXPECT_TRUE(back.isApprox(t.J_sigma_inverse() * sigma, 1e-12)) << n;
    for (int i = 0; i < n; ++i) {
      Vector6 xi;
      t.ApplyInverseBlock(sigma, i, &xi);
      EXPECT_TRUE(xi.isApprox(x.segment(6 * i, 6), 1e-12)) << n << " block " << i;
    }
  }
}

TEST(TaskFunction, RejectsFewerThanTwoWorkers) { EXPECT_THROW(TaskFunction(1), std::invalid_argument); }

}  // namespace
}  // namespace safecell::control
