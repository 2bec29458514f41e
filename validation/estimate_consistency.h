#pragma once
// Whether a person's estimate knows its own uncertainty: its error against
// the truth measured in its own covariance, on the floor plane (where the
// shield and the SSM use it: her reachable disc is inflated by k sigma of
// the plan covariance's larger axis). Per tick with a valid estimate:
//   NEES  eps = e^T P^-1 e     (e, P: the plan error and covariance, 2 dof)
// and two exceedance counts for k = 1, 2, 3: the Mahalanobis one
// (eps > k^2) and the radius one (|e| > k sigma_max, sigma_max^2 the
// larger eigenvalue of P: the disc's test). For a consistent estimate both
// are at most exp(-k^2 / 2) (0.607, 0.135, 0.011; the Mahalanobis one
// equal to it) and eps averages 2.
//
// The 95 % band of the mean NEES assumes independent samples; successive
// ticks are not (the tracker smooths over many of them), so the band is
// taken over an effective sample count n_eff. Two kinds of dependence:
// - in time, while she moves: the integrated autocorrelation time tau of
//   eps over the moving ticks, tau = 1/2 + sum of its autocorrelations over
//   lags (estimated on every `decimation`-th moving sample, summed until the
//   autocorrelation first drops below 0.05, as MCMC practice does for an
//   effective sample size); each moving tick counts 1 / (2 tau);
// - at a spot where she stands still (plan speed below kStandingSpeed):
//   the cameras see the same body in the same place, so the bias of her
//   image, the largest part of the error there, is the same on every tick
//   and on every return to that spot (measured: long_shift.yaml's 127 stops
//   at two spots give eps 0.52 +- 0.06 and 0.51 +- 0.05): one draw however
//   long she stands. The stops are grouped by spot (a kSpotCell square of
//   her chest's plan position) and each group counts as one cluster of
//   perfectly correlated samples (Kish's effective size):
//   n_eff = n^2 / (sum over spots of n_spot^2 + n_moving 2 tau),
// which is n / (2 tau) for a run without stops. A run that is mostly stops
// thus has a wide band: it cannot tell much either way (at n_eff 2 a NEES
// of 5 is still inside), and its moving ticks' own band, or a sweep's
// pooled one, is where the test has power.
// Eigen only.

#include <array>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace safecell::validation {

struct ConsistencyFigures {
  long samples = 0;                    // ticks with a valid estimate and a finite, positive-definite covariance
  long singular = 0;                   // ticks whose covariance was not (counted, not used)
  double nees_mean = 0.0;              // over the samples; 2 when consistent
  double n_eff = 0.0;                  // effective independent samples of the mean
  long standing = 0;                   // of the samples, those at a standstill
  long standing_spots = 0;             // the distinct spots she stood at (each one draw)
  double nees_mean_standing = 0.0;     // over the standstill's samples (0 when none)
  // The moving samples alone, with their own band at n_eff_moving = n_moving
  // / (2 tau): where the images change as she walks, a run holds many
  // draws, and the test can tell.
  double nees_mean_moving = 0.0, n_eff_moving = 0.0, band_moving_lo = 0.0, band_moving_hi = 0.0;
  double band_lo = 0.0, band_hi = 0.0; // the 95 % band of the mean NEES at n_eff (chi-square, 2 n_eff dof)
  std::array<double, 3> exceed{};        // fraction with eps > k^2, k = 1, 2, 3
  std::array<double, 3> exceed_radius{};  // fraction with |e| > k sigma_max
  static constexpr std::array<double, 3> kGaussian = {0.60653065971263342, 0.1353352832366127,
                                                      0.011108996538242306};  // exp(-k^2 / 2)
  bool inside_band() const { return samples > 0 && nees_mean >= band_lo && nees_mean <= band_hi; }
  long moving() const { return samples - standing; }
  bool moving_inside_band() const {
    return moving() > 0 && nees_mean_moving >= band_moving_lo && nees_mean_moving <= band_moving_hi;
  }
};

class EstimateConsistency {
 public:
  // Every `decimation`-th sample enters the autocorrelation estimate.
  explicit EstimateConsistency(int decimation = 10) : decimation_(decimation < 1 ? 1 : decimation) {}

  static constexpr double kStandingSpeed = 0.02;  // m/s, her true plan speed below which she stands
  static constexpr double kSpotCell = 0.05;       // m, the side of a spot's square

  // One tick's plan error (estimate - truth) and plan covariance (m^2), of
  // a person who moves.
  void Add(const Eigen::Vector2d& error, const Eigen::Matrix2d& cov);
  // ... of a person at her true plan position p_W and plan speed (m/s): a
  // standstill's samples are grouped by spot.
  void Add(const Eigen::Vector2d& error, const Eigen::Matrix2d& cov, const Eigen::Vector2d& p_W, double speed);
  ConsistencyFigures Figures() const;

 private:
  int decimation_;
  long count_ = 0, singular_ = 0;
  double sum_ = 0.0;
  std::array<long, 3> over_{}, over_radius_{};
  long moving_ = 0;
  std::vector<double> series_;  // decimated eps of the moving samples
  double sum_moving_ = 0.0;
  std::map<std::pair<long, long>, long> spots_;  // a standstill's samples per spot
};

// The NEES of several independent runs (a sweep's, a calibration's walks)
// pooled: the mean over every sample, and its band at the pooled effective
// count. Under consistency a run's mean has variance 4 / n_eff (chi-square,
// 2 n_eff dof, over n_eff); the pooled mean weighs each run by its samples
// w_i = n_i / N, so its variance is sum w_i^2 4 / n_eff_i and
//   n_eff = 1 / sum (w_i^2 / n_eff_i).
// Many short runs with a few stops each pool into a band narrow enough to
// tell a conservative or an over-confident estimate, which one such run
// cannot.
struct RunNees {
  long samples = 0;
  double nees_mean = 0.0, n_eff = 0.0;
};
struct PooledNees {
  int runs = 0;
  long samples = 0;
  double nees_mean = 0.0, n_eff = 0.0, band_lo = 0.0, band_hi = 0.0;
  bool inside_band() const { return samples > 0 && nees_mean >= band_lo && nees_mean <= band_hi; }
};
// Runs without samples, or with a non-finite mean or n_eff, are left out.
PooledNees PoolNees(const std::vector<RunNees>& runs);

// The 95 % band of a mean NEES (2 dof a sample) at n_eff effective samples:
// chi-square with 2 n_eff dof, over n_eff.
void MeanNeesBand(double n_eff, double* lo, double* hi);

// The q-quantile of the chi-square distribution with `dof` degrees of
// freedom (any positive dof, fractional too: a band at n_eff 1.9 has 3.8):
// the regularized incomplete gamma inverted to 1e-9 up to 50 dof,
// Wilson-Hilferty above (within 0.1 %).
double ChiSquareQuantile(double q, double dof);
// P(a, x) = gamma(a, x) / Gamma(a), the chi-square's distribution function at P(dof / 2, x / 2).
double RegularizedGammaP(double a, double x);

}  // namespace safecell::validation
