#include "validation/estimate_consistency.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace safecell::validation {
namespace {

// The standard normal's q-quantile (Acklam's rational approximation, relative
// error below 1.2e-9).
double NormalQuantile(double q) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425;
  if (q < lo) {
    const double r = std::sqrt(-2.0 * std::log(q));
    return (((((c[0] * r + c[1]) * r + c[2]) * r + c[3]) * r + c[4]) * r + c[5]) /
           ((((d[0] * r + d[1]) * r + d[2]) * r + d[3]) * r + 1.0);
  }
  if (q > 1.0 - lo) return -NormalQuantile(1.0 - q);
  const double u = q - 0.5, r = u * u;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * u /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

}  // namespace

// The regularized lower incomplete gamma function P(a, x) = gamma(a, x) /
// Gamma(a), a > 0, x >= 0: its series for x < a + 1, else 1 - the upper
// function's continued fraction (modified Lentz), each to 1e-14.
double RegularizedGammaP(double a, double x) {
  if (!(x > 0.0)) return 0.0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < 1e-14 * std::abs(sum)) break;
    }
    return std::min(1.0, sum * std::exp(log_prefix));
  }
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int n = 1; n < 1000; ++n) {
    const double an = -n * (n - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-14) break;
  }
  return std::max(0.0, 1.0 - std::exp(log_prefix) * h);
}

double ChiSquareQuantile(double q, double dof) {
  if (dof > 50.0) {  // Wilson-Hilferty: within 0.1 % here
    const double z = NormalQuantile(q);
    const double h = 2.0 / (9.0 * dof);
    const double w = 1.0 - h + z * std::sqrt(h);
    return dof * w * w * w;
  }
  // P(X <= x) = P(dof / 2, x / 2), inverted by bisection (any dof, fractional too).
  const double a = 0.5 * std::max(dof, 1e-6);
  double lo = 0.0, hi = dof + 40.0 * std::sqrt(2.0 * dof) + 40.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (RegularizedGammaP(a, 0.5 * mid) < q) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

void EstimateConsistency::Add(const Eigen::Vector2d& e, const Eigen::Matrix2d& cov) {
  Add(e, cov, Eigen::Vector2d::Zero(), std::numeric_limits<double>::infinity());
}

void EstimateConsistency::Add(const Eigen::Vector2d& e, const Eigen::Matrix2d& cov, const Eigen::Vector2d& p_W,
                              double speed) {
  const Eigen::Matrix2d P = 0.5 * (cov + cov.transpose());
  if (!e.allFinite() || !P.allFinite()) {
    ++singular_;
    return;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(P);
  const Eigen::Vector2d lambda = eig.eigenvalues();
  if (!(lambda(0) > 0.0)) {
    ++singular_;
    return;
  }
  const Eigen::Vector2d f = eig.eigenvectors().transpose() * e;
  const double eps = f(0) * f(0) / lambda(0) + f(1) * f(1) / lambda(1);
  const double r2 = e.squaredNorm() / lambda(1);
  for (int k = 1; k <= 3; ++k) {
    over_[static_cast<size_t>(k - 1)] += eps > k * k;
    over_radius_[static_cast<size_t>(k - 1)] += r2 > k * k;
  }
  sum_ += eps;
  ++count_;
  if (speed < kStandingSpeed && p_W.allFinite()) {
    // Squares centred on multiples of kSpotCell: an authored stop (4.80 m) sits in a square's middle, not on its edge.
    ++spots_[{std::lround(p_W.x() / kSpotCell), std::lround(p_W.y() / kSpotCell)}];
    return;
  }
  if (moving_ % decimation_ == 0) series_.push_back(eps);
  ++moving_;
  sum_moving_ += eps;
}

ConsistencyFigures EstimateConsistency::Figures() const {
  ConsistencyFigures out;
  out.samples = count_;
  out.singular = singular_;
  if (count_ == 0) return out;
  const double n = static_cast<double>(count_);
  out.nees_mean = sum_ / n;
  for (size_t k = 0; k < 3; ++k) {
    out.exceed[k] = static_cast<double>(over_[k]) / n;
    out.exceed_radius[k] = static_cast<double>(over_radius_[k]) / n;
  }
  // The integrated autocorrelation time of the decimated series.
  const size_t m = series_.size();
  double tau = 0.5;  // in decimated samples: 1/2 + sum of the autocorrelations
  if (m >= 4) {
    double mean = 0.0;
    for (double v : series_) mean += v;
    mean /= static_cast<double>(m);
    double c0 = 0.0;
    for (double v : series_) c0 += (v - mean) * (v - mean);
    if (c0 > 0.0) {
      // At most kMaxLag lags (20 s of 1 kHz ticks at decimation 10): a run of
      // an hour stays linear in its length.
      constexpr size_t kMaxLag = 2000;
      for (size_t lag = 1; lag < std::min(m / 2, kMaxLag); ++lag) {
        double c = 0.0;
        for (size_t i = 0; i + lag < m; ++i) c += (series_[i] - mean) * (series_[i + lag] - mean);
        const double rho = c / c0;
        if (rho < 0.05) break;
        tau += rho;
      }
    }
  }
  // Back in ticks: a correlation smooth over the decimation's d ticks sums
  // over every lag to d tau (the Riemann sum of the decimated lags, d (tau -
  // 1/2), misses the (d - 1) / 2 between lag 0 and lag d); white noise
  // (no lag summed) keeps 1/2.
  const double tau_ticks = tau > 0.5 ? tau * static_cast<double>(decimation_) : 0.5;
  out.standing = count_ - moving_;
  out.standing_spots = static_cast<long>(spots_.size());
  if (out.standing > 0) out.nees_mean_standing = (sum_ - sum_moving_) / static_cast<double>(out.standing);
  if (moving_ > 0) {
    const double nm = static_cast<double>(moving_);
    out.nees_mean_moving = sum_moving_ / nm;
    out.n_eff_moving = std::max(1.0, nm / (2.0 * tau_ticks));
    MeanNeesBand(out.n_eff_moving, &out.band_moving_lo, &out.band_moving_hi);
  }
  if (spots_.empty()) {
    out.n_eff = std::max(1.0, n / (2.0 * tau_ticks));
  } else {
    double clustered = 0.0;  // sum over spots of n_spot^2
    for (const auto& [spot, count] : spots_) clustered += static_cast<double>(count) * static_cast<double>(count);
    out.n_eff = std::max(1.0, n * n / (clustered + static_cast<double>(moving_) * 2.0 * tau_ticks));
  }
  MeanNeesBand(out.n_eff, &out.band_lo, &out.band_hi);
  return out;
}

PooledNees PoolNees(const std::vector<RunNees>& runs) {
  PooledNees out;
  double sum = 0.0, inverse = 0.0;  // sum n_i mean_i; sum n_i^2 / n_eff_i (= N^2 sum w_i^2 / n_eff_i)
  for (const RunNees& r : runs) {
    if (r.samples <= 0 || !std::isfinite(r.nees_mean) || !(r.n_eff >= 1.0)) continue;
    const double ni = static_cast<double>(r.samples);
    ++out.runs;
    out.samples += r.samples;
    sum += ni * r.nees_mean;
    inverse += ni * ni / r.n_eff;
  }
  if (out.samples == 0) return out;
  const double n = static_cast<double>(out.samples);
  out.nees_mean = sum / n;
  out.n_eff = n * n / inverse;
  MeanNeesBand(out.n_eff, &out.band_lo, &out.band_hi);
  return out;
}

void MeanNeesBand(double n_eff, double* lo, double* hi) {
  *lo = ChiSquareQuantile(0.025, 2.0 * n_eff) / n_eff;
  *hi = ChiSquareQuantile(0.975, 2.0 * n_eff) / n_eff;
}

}  // namespace safecell::validation
