// The estimate's consistency figures on drawn errors whose law is known:
// Gaussian errors with the covariance they claim average NEES 2 and exceed
// k sigma at exp(-k^2 / 2); a covariance claimed 2x too small in sigma
// quadruples the NEES and falls outside the band; an AR(1) series has the
// effective sample count its correlation implies.
#include "validation/estimate_consistency.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace safecell::validation {
namespace {

TEST(ChiSquareQuantile, MatchesTheTables) {
  // Exact for 2 dof: -2 ln(1 - q).
  EXPECT_NEAR(ChiSquareQuantile(0.975, 2), -2.0 * std::log(0.025), 1e-9);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 2), -2.0 * std::log(0.975), 1e-9);
  // Tables (Abramowitz and Stegun 26.8): 10 dof 3.24697 / 20.4832; 200 dof 162.728 / 241.058.
  EXPECT_NEAR(ChiSquareQuantile(0.025, 10), 3.24697, 1e-4);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 10), 20.4832, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 200), 162.728, 0.2);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 200), 241.058, 0.2);
}

Eigen::Matrix2d Cov() {
  Eigen::Matrix2d P;
  P << 0.004, 0.0015, 0.0015, 0.001;  // an ellipse along a ray (sigma 6.5 cm and 2.4 cm)
  return P;
}

// n independent errors drawn from `scale`^2 Cov(), each claiming Cov().
ConsistencyFigures DrawnGaussian(std::uint64_t seed, double scale, long n) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  const Eigen::Matrix2d P = Cov();
  const Eigen::Matrix2d L = P.llt().matrixL();
  EstimateConsistency c;
  for (long i = 0; i < n; ++i) c.Add(scale * L * Eigen::Vector2d(n01(rng), n01(rng)), P);
  return c.Figures();
}

TEST(EstimateConsistency, AGaussianErrorWithItsOwnCovarianceIsConsistent) {
  const long n = 200000;
  const ConsistencyFigures f = DrawnGaussian(3, 1.0, n);
  EXPECT_EQ(f.samples, n);
  // Independent samples: n_eff within a few % of n (the estimator's noise).
  EXPECT_GT(f.n_eff, 0.8 * n);
  EXPECT_TRUE(f.inside_band()) << f.nees_mean << " not in [" << f.band_lo << ", " << f.band_hi << "]";
  for (size_t k = 0; k < 3; ++k) {
    // Binomial: 4 standard deviations of a fraction at n samples.
    const double p = ConsistencyFigures::kGaussian[k];
    const double sd = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(f.exceed[k], p, 4 * sd) << "k = " << k + 1;
    EXPECT_LE(f.exceed_radius[k], f.exceed[k]);  // |e|^2 / lambda_max <= e^T P^-1 e
  }
}

TEST(EstimateConsistency, ACovarianceTooSmallIsOutsideTheBand) {
  const ConsistencyFigures f = DrawnGaussian(4, 2.0, 20000);
  EXPECT_NEAR(f.nees_mean, 8.0, 0.3);
  EXPECT_FALSE(f.inside_band());
  EXPECT_GT(f.exceed[2], 0.3);  // exp(-9/8) = 0.32 of the ticks beyond 3 sigma
}

TEST(EstimateConsistency, CorrelatedErrorsHaveFewerEffectiveSamples) {
  // AR(1) in each axis with rho per tick: tau = (1 + rho) / (2 (1 - rho))
  // for the error; its NEES (a square) has autocorrelation rho^2 at lag 1,
  // tau = (1 + rho^2) / (2 (1 - rho^2)): 25.5 ticks at rho = 0.99.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  const double rho = 0.99;
  const Eigen::Matrix2d P = Eigen::Matrix2d::Identity() * 1e-3;
  EstimateConsistency c;
  Eigen::Vector2d e(0, 0);
  const long n = 400000;
  for (long i = 0; i < n; ++i) {
    e = rho * e + std::sqrt(1 - rho * rho) * std::sqrt(1e-3) * Eigen::Vector2d(n01(rng), n01(rng));
    c.Add(e, P);
  }
  const ConsistencyFigures f = c.Figures();
  const double tau = (1 + rho * rho) / (2 * (1 - rho * rho));
  EXPECT_NEAR(f.n_eff, n / (2 * tau), 0.25 * n / (2 * tau));
  EXPECT_TRUE(f.inside_band()) << f.nees_mean << " not in [" << f.band_lo << ", " << f.band_hi << "]";
}

TEST(EstimateConsistency, ASingularCovarianceIsCountedNotUsed) {
  EstimateConsistency c;
  c.Add(Eigen::Vector2d(0.1, 0), Eigen::Matrix2d::Zero());
  c.Add(Eigen::Vector2d(0.1, 0), Eigen::Matrix2d::Constant(std::numeric_limits<double>::quiet_NaN()));
  const ConsistencyFigures f = c.Figures();
  EXPECT_EQ(f.samples, 0);
  EXPECT_EQ(f.singular, 2);
  EXPECT_FALSE(f.inside_band());
}

}  // namespace
}  // namespace safecell::validation
