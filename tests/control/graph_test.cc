#include "control/graph.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

namespace safecell::control {
namespace {

// lambda_min(L (x) I_{Np} + Pi*) built densely, exactly as written in (16).
double DenseLambdaL(const CommGraph& g, int p) {
  const int n = g.num_nodes();
  const int m = n * p;
  const Matrix L = g.Laplacian();
  Matrix big = Matrix::Zero(n * m, n * m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) big.block(i * m, j * m, m, m) = L(i, j) * Matrix::Identity(m, m);
  for (int i = 0; i < n; ++i) big.block(i * m + i * p, i * m + i * p, p, p) += Matrix::Identity(p, p);
  Eigen::SelfAdjointEigenSolver<Matrix> es(big, Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff();
}

TEST(CommGraph, LaplacianOfAPath) {
  const CommGraph g(3, {{0, 1}, {1, 2}});
  Matrix expected(3, 3);
  expected << 1, -1, 0, -1, 2, -1, 0, -1, 1;
  EXPECT_TRUE(g.Laplacian().isApprox(expected));
  EXPECT_NEAR(g.Laplacian().rowwise().sum().norm(), 0.0, 1e-15);  // L 1 = 0
  EXPECT_EQ(g.neighbours(1), (std::vector<int>{0, 2}));
}

TEST(CommGraph, Connectivity) {
  EXPECT_TRUE(CommGraph(3, {{0, 1}, {1, 2}}).IsConnected());
  EXPECT_FALSE(CommGraph(4, {{0, 1}, {2, 3}}).IsConnected());
  EXPECT_FALSE(CommGraph(2, {}).IsConnected());
  EXPECT_TRUE(CommGraph(1, {}).IsConnected());
}

TEST(CommGraph, RejectsBadEdgesNamingThem) {
  try {
    CommGraph(3, {{0, 1}, {1, 1}});
    FAIL() << "self-loop accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("{1, 1}"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CommGraph(3, {{0, 3}}), std::invalid_argument);
  EXPECT_THROW(CommGraph(3, {{0, 1}, {1, 0}}), std::invalid_argument);
}

// The block decomposition of (16) against the dense N^2 p matrix.
TEST(CommGraph, LambdaLMatchesTheDenseDefinition) {
  const std::vector<CommGraph> graphs = {
      CommGraph(3, {{0, 1}, {1, 2}}), CommGraph(3, {{0, 1}, {1, 2}, {2, 0}}),
      CommGraph(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}}), CommGraph(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}})};
  for (const auto& g : graphs) {
    for (int p : {1, 2, 6}) EXPECT_NEAR(g.LambdaL(), DenseLambdaL(g, p), 1e-10) << "N=" << g.num_nodes() << " p=" << p;
  }
}

TEST(CommGraph, GainConditionOfThePaperGains) {
  // Triangle: L + e_k e_k^T has lambda_min = 2 - sqrt(3).
  const CommGraph g(3, {{0, 1}, {1, 2}, {2, 0}});
  const GainCondition c = CheckGainCondition(g, 20.0, 10.0);
  EXPECT_NEAR(c.lambda_L, 2.0 - std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(c.bound, 20.0 * c.lambda_L / 18.0, 1e-12);
  EXPECT_FALSE(c.satisfied);  // k_sigma = 10 > 0.298: sufficient condition not met (method.md)
  EXPECT_TRUE(CheckGainCondition(g, 20.0, 0.2).satisfied);
}

}  // namespace
}  // namespace safecell::control
