#include "control/local_control.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <random>

namespace safecell::control {
namespace {

Matrix6X RandomJacobian(std::mt19937_64* rng, int n = 8) {
  std::normal_distribution<double> g(0.0, 1.0);
  Matrix6X J(6, n);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < n; ++c) J(r, c) = g(*rng);
  return J;
}

Vector6 Random6(std::mt19937_64* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Vector6::NullaryExpr([&] { return g(*rng); });
}

// Away from singularities the law realizes the paper's task-space dynamics
// x_ddot = J y + J_dot q_dot = v_dot + lambda_sigma (v - x_dot), whatever
// the null-space posture term does.
TEST(LocalControl, TaskSpaceDynamicsAreThePapers) {
  std::mt19937_64 rng(4);
  for (double k_n : {0.0, 1.0}) {
    LocalControlParams p;
    p.null_space_gain = k_n;
    const Matrix6X J = RandomJacobian(&rng);
    const Vector6 Jdq = Random6(&rng), v = Random6(&rng), v_dot = Random6(&rng);
    const Vector q = Vector::Random(8), q_dot = Vector::Random(8), q_post = Vector::Random(8);
    const Vector w = Vector::Ones(8);
    LocalControlWorkspace ws;
    Vector y;
    LocalControlInfo info;
    CalcLocalControl(p, J, Jdq, q, q_dot, v, v_dot, q_post, w, &ws, &y, &info);
    EXPECT_EQ(info.mu, 0.0);
    const Vector6 x_ddot = J * y + Jdq;
    const Vector6 expected = v_dot + p.lambda_sigma * (v - J * q_dot);
    EXPECT_TRUE(x_ddot.isApprox(expected, 1e-9)) << "k_n = " << k_n;
  }
}

TEST(LocalControl, DampsNearASingularityAndStaysBounded) {
  std::mt19937_64 rng(8);
  Matrix6X J = RandomJacobian(&rng);
  // Make the last singular value tiny: J = U S V^T with s6 = 1e-6.
  Eigen::JacobiSVD<Matrix> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
  Vector6 s = svd.singularValues();
  s(5) = 1e-6;
  J = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  LocalControlParams p;
  LocalControlWorkspace ws;
  Vector y;
  LocalControlInfo info;
  const Vector6 v = Vector6::Ones();
  CalcLocalControl(p, J, Vector6::Zero(), Vector::Zero(8), Vector::Zero(8), v, Vector6::Zero(), Vector::Zero(8),
                   Vector::Zero(8), &ws, &y, &info);
  EXPECT_NEAR(info.sigma_min, 1e-6, 1e-8);
  EXPECT_GT(info.mu, 0.9 * p.damping_max);
  // Undamped, the velocity along the singular direction would be ~1e6.
  EXPECT_LT(y.norm(), p.lambda_sigma * v.norm() / p.damping_max * 2.0);
}

TEST(LocalControl, SmallestEigenvalueMatchesEigen) {
  std::mt19937_64 rng(21);
  Vector6 v = Vector6::Constant(1.0 / std::sqrt(6.0));
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt;
  for (int trial = 0; trial < 50; ++trial) {
    const Matrix6X J = RandomJacobian(&rng);
    const Eigen::Matrix<double, 6, 6> A = J * J.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(A);
    const double lambda = SmallestEigenvalueSpd(A, &llt, &v);  // cold-ish start each time
    EXPECT_NEAR(lambda, es.eigenvalues()(0), 1e-7 * es.eigenvalues()(5)) << trial;
  }
  // Not positive definite: reported as 0.
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Identity();
  S(3, 3) = 0.0;
  EXPECT_EQ(SmallestEigenvalueSpd(S, &llt, &v), 0.0);
}

}  // namespace
}  // namespace safecell::control
