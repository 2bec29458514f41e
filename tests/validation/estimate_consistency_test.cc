// The estimate's consistency figures on drawn errors whose law is known:
// Gaussian errors with the covariance they claim average NEES 2 and exceed
// k sigma at exp(-k^2 / 2); a covariance claimed 2x too small in sigma
// quadruples the NEES and falls outside the band; an AR(1) series has the
// effective sample count its correlation implies; a person who stands at a
// few spots, returning to each (the same images, the same bias), gives one
// draw per spot, and the band that counts her ticks as independent is wrong.
#include "validation/estimate_consistency.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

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
  // Odd and fractional dof (a band at a fractional n_eff): the exact
  // quantiles (scipy.stats.chi2.ppf) to 1e-6.
  const struct { double dof, lo, hi; } exact[] = {{1.0, 0.0009820691, 5.0238861873},
                                                 {2.6, 0.1358162902, 8.5875542217},
                                                 {3.0, 0.2157952826, 9.3484036045},
                                                 {3.8, 0.4237103278, 10.7942401735},
                                                 {6.8, 1.5961305552, 15.7037266773},
                                                 {17.5, 7.8962660698, 30.8599226670},
                                                 {50.0, 32.3573636957, 71.4201951875}};
  for (const auto& x : exact) {
    EXPECT_NEAR(ChiSquareQuantile(0.025, x.dof), x.lo, 1e-6) << x.dof;
    EXPECT_NEAR(ChiSquareQuantile(0.975, x.dof), x.hi, 1e-6) << x.dof;
  }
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
  // tau = (1 + rho^2) / (2 (1 - rho^2)): 49.75 ticks at rho = 0.99.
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

TEST(EstimateConsistency, EachSpotSheStandsAtIsOneSample) {
  // Two spots, 500 ticks each, no moving tick: n_eff = n^2 / (2 (n / 2)^2) = 2.
  const Eigen::Matrix2d P = Eigen::Matrix2d::Identity() * 1e-3;
  EstimateConsistency c;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d spot = i % 2 == 0 ? Eigen::Vector2d(0.51, 4.81) : Eigen::Vector2d(-5.49, 4.52);
    c.Add(Eigen::Vector2d(0.02, -0.01), P, spot, 0.0);
  }
  const ConsistencyFigures f = c.Figures();
  EXPECT_EQ(f.samples, 1000);
  EXPECT_EQ(f.standing, 1000);
  EXPECT_EQ(f.standing_spots, 2);
  EXPECT_NEAR(f.n_eff, 2.0, 1e-12);
  EXPECT_EQ(f.moving(), 0);
  EXPECT_FALSE(f.moving_inside_band());
  EXPECT_NEAR(f.nees_mean_standing, f.nees_mean, 1e-12);
  // A walk at speed: none of it is a standstill.
  EstimateConsistency w;
  for (int i = 0; i < 100; ++i) w.Add(Eigen::Vector2d(0.02, 0), P, Eigen::Vector2d(0.01 * i, 0), 1.2);
  EXPECT_EQ(w.Figures().standing, 0);
  EXPECT_EQ(w.Figures().standing_spots, 0);
  EXPECT_EQ(w.Figures().moving(), 100);
  EXPECT_NEAR(w.Figures().nees_mean_moving, w.Figures().nees_mean, 1e-12);
}

// A drawn run of a consistent estimate: she walks (AR(1) errors, rho 0.99 a
// tick) between `spots` spots, `returns` times round; at each stop the
// error is that spot's one draw from the claimed covariance (the same
// images) plus a little noise of its own. With `with_spots` false the
// samples are given without position and speed (counted as independent in
// time, as before the standstill clusters).
bool DrawnStopsInsideBand(std::uint64_t seed, bool with_spots, double* n_eff, bool* moving_inside = nullptr,
                          double* n_eff_moving = nullptr) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  const Eigen::Matrix2d P = Cov();
  const Eigen::Matrix2d L = P.llt().matrixL();
  const int spots = 3, returns = 8, stop_ticks = 500, walk_ticks = 300;
  const double rho = 0.99;
  std::vector<Eigen::Vector2d> bias(spots);
  for (auto& b : bias) b = L * Eigen::Vector2d(n01(rng), n01(rng));
  EstimateConsistency c;
  Eigen::Vector2d e = L * Eigen::Vector2d(n01(rng), n01(rng));
  for (int r = 0; r < returns; ++r) {
    for (int s = 0; s < spots; ++s) {
      for (int i = 0; i < walk_ticks; ++i) {
        e = rho * e + std::sqrt(1 - rho * rho) * (L * Eigen::Vector2d(n01(rng), n01(rng)));
        if (with_spots) c.Add(e, P, Eigen::Vector2d(0.001 * i, 0.0), 1.2); else c.Add(e, P);
      }
      const Eigen::Vector2d at(2.0 * s + 0.013, -1.0);
      for (int i = 0; i < stop_ticks; ++i) {
        // 0.99 of the variance the spot's bias, 0.01 white.
        const Eigen::Vector2d stop = std::sqrt(0.99) * bias[s] + 0.1 * (L * Eigen::Vector2d(n01(rng), n01(rng)));
        if (with_spots) c.Add(stop, P, at, 0.0); else c.Add(stop, P);
      }
    }
  }
  const ConsistencyFigures f = c.Figures();
  *n_eff = f.n_eff;
  if (moving_inside) *moving_inside = f.moving_inside_band();
  if (n_eff_moving) *n_eff_moving = f.n_eff_moving;
  return f.inside_band();
}

TEST(EstimateConsistency, TheBandOfARunOfStopsCoversAConsistentEstimate) {
  // 200 drawn runs: the band holds the mean of a consistent estimate in
  // about 95 % of them once each spot is one draw (binomial sd at 200:
  // 1.5 %; the chi-square's fit of a weighted sum of few draws is not exact,
  // hence 90-99 %). Counted as independent in time, the stops' long flat
  // stretches are summed only until their autocorrelation first dips, and
  // the band is far too narrow: measured 98.0 % against 43 % (the walks
  // alone: 94.0 %, their n_eff 84 against 72: the sum stops at its first
  // autocorrelation under 0.05).
  const int runs = 200, time_runs = 100;  // the time-only count on the first 100 (a sanitizer build is slow)
  int inside = 0, inside_time_only = 0, moving_inside = 0;
  double n_eff_sum = 0.0, n_eff_time_sum = 0.0, n_eff_moving_sum = 0.0;
  for (int i = 0; i < runs; ++i) {
    double ne = 0.0, ne_time = 0.0;
    bool mi = false;
    double nm = 0.0;
    inside += DrawnStopsInsideBand(100 + i, true, &ne, &mi, &nm);
    moving_inside += mi;
    n_eff_moving_sum += nm;
    n_eff_sum += ne;
    if (i < time_runs) {
      inside_time_only += DrawnStopsInsideBand(100 + i, false, &ne_time);
      n_eff_time_sum += ne_time;
    }
  }
  const double coverage = static_cast<double>(inside) / runs;
  EXPECT_GE(coverage, 0.90);
  EXPECT_LE(coverage, 0.99);
  EXPECT_LT(static_cast<double>(inside_time_only) / time_runs, 0.80);
  // The walks alone (AR(1), consistent) have their own band, also at about 95 %.
  EXPECT_GE(static_cast<double>(moving_inside) / runs, 0.90);
  EXPECT_LE(static_cast<double>(moving_inside) / runs, 0.99);
  // Three spots, each 4000 of the 19,200 ticks, and 7200 walking ticks at
  // tau 49.75 (the NEES of an AR(1) at rho 0.99, as above): n_eff = 19200^2
  // / (3 4000^2 + 7200 99.5) = 7.6; the walks alone 7200 / 99.5 = 72.
  EXPECT_NEAR(n_eff_sum / runs, 7.6, 0.5);
  EXPECT_NEAR(n_eff_moving_sum / runs, 72.4, 0.2 * 72.4);
  EXPECT_GT(n_eff_time_sum / time_runs, 3.0 * n_eff_sum / runs);
}

TEST(PoolNees, RunsOfEqualWeightAddTheirEffectiveSamples) {
  // Two runs of equal samples: w = 1/2 each, n_eff = 1 / (1/4 / 3 + 1/4 / 5) = 7.5.
  const PooledNees p = PoolNees({{1000, 1.0, 3.0}, {1000, 2.0, 5.0}, {0, 9.0, 9.0}, {500, std::nan(""), 4.0}});
  EXPECT_EQ(p.runs, 2);
  EXPECT_EQ(p.samples, 2000);
  EXPECT_DOUBLE_EQ(p.nees_mean, 1.5);
  EXPECT_NEAR(p.n_eff, 7.5, 1e-12);
  EXPECT_NEAR(p.band_lo, ChiSquareQuantile(0.025, 15.0) / 7.5, 1e-12);
  EXPECT_TRUE(p.inside_band());
  // One run: its own figures.
  const PooledNees one = PoolNees({{800, 1.7, 12.5}});
  EXPECT_DOUBLE_EQ(one.n_eff, 12.5);
  EXPECT_FALSE(PoolNees({}).inside_band());
}

TEST(PoolNees, ManyRunsOfStopsTellAConservativeEstimate) {
  // 100 drawn runs of stops each say nothing alone about an estimate whose
  // covariance is twice the error's (sigma 1.41x): most are inside their
  // own wide bands. Pooled, the band is narrow and the mean (1 of 2) is outside.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01;
  std::vector<RunNees> runs;
  int inside_alone = 0;
  for (int r = 0; r < 100; ++r) {
    EstimateConsistency c;
    const Eigen::Matrix2d P = Eigen::Matrix2d::Identity() * 2e-3;  // claimed; the error's is 1e-3
    for (int s = 0; s < 3; ++s) {
      const Eigen::Vector2d bias = std::sqrt(1e-3) * Eigen::Vector2d(n01(rng), n01(rng));
      for (int i = 0; i < 400; ++i) c.Add(bias, P, Eigen::Vector2d(s, 0.0), 0.0);
    }
    const ConsistencyFigures f = c.Figures();
    inside_alone += f.inside_band();
    runs.push_back({f.samples, f.nees_mean, f.n_eff});
  }
  EXPECT_GT(inside_alone, 60);
  const PooledNees p = PoolNees(runs);
  EXPECT_NEAR(p.n_eff, 300.0, 1e-9);  // three spots a run, 100 runs
  EXPECT_NEAR(p.nees_mean, 1.0, 0.2);
  EXPECT_FALSE(p.inside_band());
  EXPECT_LT(p.band_hi - p.band_lo, 1.0);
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
