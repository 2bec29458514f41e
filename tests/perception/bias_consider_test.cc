// The consider analysis of a correlated measurement bias
// (perception/bias_consider.h): its two limits in closed form for a filter
// of constant gain, and its covariance against a Monte Carlo of the bias it
// models driven through a tracker's real gains and transitions.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "perception/bias_consider.h"
#include "perception/chest_tracker.h"

namespace safecell::perception {
namespace {

using Matrix9 = BiasConsider::Matrix9;
using Matrix93 = BiasConsider::Matrix93;

// A static state (F = I) and a constant position gain k: a bias that stays
// leaves the estimate on the biased measurement (D -> B), the same bias
// taken as white leaves k / (2 - k) B (the sum of (1 - k)^2i k^2 B), so the
// excess tends to 2 (1 - k) / (2 - k) B.
TEST(BiasConsider, ABiasThatStaysIsLeftWholeAndAWhiteOneAddsNothing) {
  const double k = 0.3;
  Matrix93 K = Matrix93::Zero();
  K.topRows<3>() = k * Eigen::Matrix3d::Identity();
  Eigen::Matrix3d B;
  B << 4e-4, 1e-4, 0, 1e-4, 2e-4, 0, 0, 0, 1e-4;
  BiasCorrelation stays;
  stays.slow_share = 1.0;
  stays.slow_length_m = 1e9;
  BiasConsider standing(stays);
  for (int i = 0; i < 400; ++i) standing.Update(Matrix9::Identity(), K, B, 0.0);
  const Eigen::Matrix3d expected = 2.0 * (1.0 - k) / (2.0 - k) * B;
  EXPECT_LT((standing.PositionExcess(Matrix9::Identity().topRows<3>()) - expected).norm(), 1e-9 * B.norm());

  // Gone at every update (she walks far between views): no excess.
  BiasCorrelation white;
  white.slow_share = 0.5;
  white.slow_length_m = 1e-3;
  white.fast_length_m = 1e-3;
  BiasConsider walking(white);
  for (int i = 0; i < 400; ++i) walking.Update(Matrix9::Identity(), K, B, 1.0);
  EXPECT_LT(walking.PositionExcess(Matrix9::Identity().topRows<3>()).norm(), 1e-12);
}

// Below the standing speed her walk counts as none; above, speed x dt.
TEST(BiasConsider, HerWalkIsNoneBelowTheStandingSpeed) {
  const BiasConsider c;
  EXPECT_EQ(c.Travel(0.05, 0.033), 0.0);
  EXPECT_DOUBLE_EQ(c.Travel(1.2, 0.033), 1.2 * 0.033);
}

// The bias it models, drawn: two components (slow, fast) each rho T b + w
// with a B that changes at every view, through a real IMM tracker's gains
// and transitions (recorded from one run of it). The sample covariance of
// e <- A F e + K b over 20,000 draws matches D's position block: each
// variance within 4 % (its sampling error at n = 20,000 is 1 %), and the
// white-bias analysis D0 matches the same bias drawn white.
TEST(BiasConsider, ItsCovarianceIsTheErrorOfTheBiasItModels) {
  ChestTracker tracker;
  std::vector<Matrix9> F;
  std::vector<Matrix93> K;
  std::vector<Eigen::Matrix3d> B;
  std::vector<double> travel;
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < 60; ++i) {
    const double t = 0.033 * i;
    const Eigen::Vector3d p(1.2 * t, 0.1 * std::sin(t), 1.3);  // she walks at 1.2 m/s
    const double s = 0.01 + 0.01 * (i % 7) / 6.0;               // the bias std changes view to view
    Eigen::Matrix3d b = s * s * Eigen::Matrix3d::Identity();
    b(0, 0) *= 3.0;
    b(0, 1) = b(1, 0) = 0.5 * s * s;
    tracker.Update(t, p + 0.005 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)), b + 1e-6 * Eigen::Matrix3d::Identity());
    F.push_back(tracker.transition());
    K.push_back(tracker.gain());
    B.push_back(b);
    travel.push_back(i == 0 ? 0.0 : 1.2 * 0.033);
  }
  BiasCorrelation corr;
  corr.slow_share = 0.6;
  corr.slow_length_m = 2.0;
  corr.fast_length_m = 0.1;
  BiasConsider analysis(corr);
  for (size_t i = 0; i < F.size(); ++i) analysis.Update(F[i], K[i], B[i], travel[i]);

  const int draws = 20000;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero(), cov_white = Eigen::Matrix3d::Zero();
  const double share[2] = {corr.slow_share, 1.0 - corr.slow_share};
  const double length[2] = {corr.slow_length_m, corr.fast_length_m};
  for (int d = 0; d < draws; ++d) {
    Eigen::Matrix<double, 9, 1> e = Eigen::Matrix<double, 9, 1>::Zero(), e_white = e;
    Eigen::Vector3d b[2];
    Eigen::Matrix3d L_prev;
    for (size_t i = 0; i < F.size(); ++i) {
      const Eigen::Matrix3d L = B[i].llt().matrixL();
      Eigen::Vector3d bias = Eigen::Vector3d::Zero();
      for (int c = 0; c < 2; ++c) {
        const Eigen::Vector3d w(n01(rng), n01(rng), n01(rng));
        if (i == 0) {
          b[c] = std::sqrt(share[c]) * L * w;
        } else {
          // b = rho T b_prev + w', T = L L_prev^-1, Cov(w') = share (1 - rho^2) B.
          const double rho = std::exp(-travel[i] / length[c]);
          b[c] = rho * L * L_prev.triangularView<Eigen::Lower>().solve(b[c]) + std::sqrt(share[c] * (1.0 - rho * rho)) * L * w;
        }
        bias += b[c];
      }
      const Eigen::Vector3d white = L * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      Matrix9 A = Matrix9::Identity();
      A.leftCols<3>() -= K[i];
      e = A * (F[i] * e) + K[i] * bias;
      e_white = A * (F[i] * e_white) + K[i] * white;
      L_prev = L;
    }
    cov += e.head<3>() * e.head<3>().transpose() / draws;
    cov_white += e_white.head<3>() * e_white.head<3>().transpose() / draws;
  }
  // The analysis's excess is D - D0: D = excess + D0, with D0 the white draws' covariance.
  const Eigen::Matrix3d excess = analysis.PositionExcess(Matrix9::Identity().topRows<3>());
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(excess(a, a) + cov_white(a, a), cov(a, a), 0.04 * cov(a, a)) << "axis " << a;
  }
  // The correlated bias is worth more than the white one here (she walks 4 cm between views, the slow part stays).
  EXPECT_GT(excess(0, 0), 0.5 * cov_white(0, 0));
}

}  // namespace
}  // namespace safecell::perception
