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
// taken over an effective sample count n_eff = n / (2 tau) with tau the
// integrated autocorrelation time of eps, tau = 1/2 + sum of its
// autocorrelations over lags (estimated on every `decimation`-th sample,
// summed until the autocorrelation first drops below 0.05, as MCMC practice
// does for an effective sample size).
// Eigen only.

#include <array>
#include <vector>

#include <Eigen/Core>

namespace safecell::validation {

struct ConsistencyFigures {
  long samples = 0;                    // ticks with a valid estimate and a finite, positive-definite covariance
  long singular = 0;                   // ticks whose covariance was not (counted, not used)
  double nees_mean = 0.0;              // over the samples; 2 when consistent
  double n_eff = 0.0;                  // effective independent samples of the mean
  double band_lo = 0.0, band_hi = 0.0; // the 95 % band of the mean NEES at n_eff (chi-square, 2 n_eff dof)
  std::array<double, 3> exceed{};        // fraction with eps > k^2, k = 1, 2, 3
  std::array<double, 3> exceed_radius{};  // fraction with |e| > k sigma_max
  static constexpr std::array<double, 3> kGaussian = {0.60653065971263342, 0.1353352832366127,
                                                      0.011108996538242306};  // exp(-k^2 / 2)
  bool inside_band() const { return samples > 0 && nees_mean >= band_lo && nees_mean <= band_hi; }
};

class EstimateConsistency {
 public:
  // Every `decimation`-th sample enters the autocorrelation estimate.
  explicit EstimateConsistency(int decimation = 10) : decimation_(decimation < 1 ? 1 : decimation) {}

  // One tick's plan error (estimate - truth) and plan covariance (m^2).
  void Add(const Eigen::Vector2d& error, const Eigen::Matrix2d& cov);
  ConsistencyFigures Figures() const;

 private:
  int decimation_;
  long count_ = 0, singular_ = 0;
  double sum_ = 0.0;
  std::array<long, 3> over_{}, over_radius_{};
  std::vector<double> series_;  // decimated eps
};

// The q-quantile of the chi-square distribution with `dof` degrees of
// freedom: exact for even dof up to 50 (an odd or fractional dof is rounded
// down to even: a slightly wider band), Wilson-Hilferty above (within 0.1 %).
double ChiSquareQuantile(double q, double dof);

}  // namespace safecell::validation
