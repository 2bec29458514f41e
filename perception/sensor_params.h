#pragma once
// A watcher's sensor in the terms of EMVA 1288 (release 4.0, the linear
// camera model). The rendered intensity v (0..255) of a surface stands for
// its radiance relative to white under the cell's lighting; over an
// exposure of t ms a pixel receives mu_p = photons_white_per_ms t v / 255
// photons, of which eta mu_p become electrons (mu_e, capped at the full well
// mu_e,sat). The camera reads out
//   mu_y = black + K mu_e,   sigma_y^2 = K^2 (sigma_d^2 + mu_e) + 1/12
// in DN of its 8-bit output: K the overall system gain (DN / e-), sigma_d
// the temporal dark noise (e-), the shot noise's variance mu_e (Poisson,
// drawn as a Gaussian: mu_e is thousands of electrons where it matters, and
// the dark noise dominates where it is not), 1/12 the output's rounding.
// At gain_db = 0 the full well spans the ADC's 2^bit_depth - 1 codes and the
// output keeps the top 8 bits: K = (2^b - 1) / mu_e,sat 10^(gain_db/20) / 2^(b-8).
// The charge (signal plus shot noise) is clipped at the full well, so a
// saturated pixel reads the top code with only the dark noise left.
// Not modelled: dark current (negligible at millisecond exposures) and
// fixed-pattern noise (DSNU, PRNU).

#include <algorithm>
#include <cmath>

namespace safecell::perception {

// Defaults: a typical industrial 640 x 480 global-shutter CMOS camera, with
// values representative of published EMVA 1288 data of 0.3-0.4 MP sensors
// with 6.9 um pixels (the Sony IMX287 class), rounded: QE 65 % at 525 nm,
// temporal dark noise 10 e-, saturation capacity 22,000 e-, a 12-bit ADC.
// The photon flux is the cell's lighting (an assumption: a white surface
// fills 40 % of the well in about 2.5 ms).
struct SensorParams {
  double quantum_efficiency = 0.65;     // eta, electrons per photon
  double dark_noise_e = 10.0;           // sigma_d, e- (temporal)
  double saturation_e = 22000.0;        // mu_e,sat, e- (full well)
  int bit_depth = 12;                   // the ADC's bits (the output keeps the top 8)
  double gain_db = 0.0;                 // analogue gain over the unity setting
  double black_level_dn = 0.0;          // output DN of a dark pixel (its offset)
  double photons_white_per_ms = 5500.0;  // photons per pixel per ms from a white surface
  // Exposure: fixed at exposure_ms, or (auto_exposure) driven from it so
  // that the mean signal of the image is ae_target of full scale, each frame
  // closing the gap by 1 - exp(-frame period / ae_time_constant_s) in log
  // exposure (a lag), within [exposure_min_ms, exposure_max_ms] and the frame period.
  double exposure_ms = 4.0;
  bool auto_exposure = true;
  double ae_target = 0.4;
  double ae_time_constant_s = 0.3;
  double exposure_min_ms = 0.02, exposure_max_ms = 30.0;
  // Motion blur over the exposure (motion_blur.h): bodies whose image moves
  // by more than motion_blur_step_px during it are drawn at sub-frames at
  // most that far apart, and the pixel reads their mean. Half a pixel: under
  // the default lens's PSF (sigma 0.6 px) sub-frames that close blur as a
  // continuous motion does (the comb's ripple, exp(-2 pi^2 sigma^2 / step^2),
  // is 4e-13 of the level), and a smear of half a pixel left out widens the
  // PSF by 3 % (a box's std, step / sqrt(12), added in quadrature).
  bool motion_blur = true;
  double motion_blur_step_px = 0.5;

  // K, output DN per electron.
  double SystemGain() const;
  // mu_e, the photo-electrons of rendered level v at t ms (before the well
  // clips them), and the read-out's noise-free mean (DN, clipped at the full
  // well) and variance (DN^2, without the 1/12 of the rounding; the
  // linear model's, valid below saturation).
  double Electrons(double v, double exposure_ms) const;
  double MeanDn(double v, double exposure_ms) const;
  double VarianceDn(double v, double exposure_ms) const;
  // The longest exposure a frame period allows (ms): the limit and the period, never below the shortest.
  double LongestExposure(double period_s) const {
    return std::max(exposure_min_ms, std::min(exposure_max_ms, 1e3 * period_s));
  }
};

inline double SensorParams::SystemGain() const {
  const double codes = std::ldexp(1.0, bit_depth) - 1.0;
  return codes / saturation_e * std::pow(10.0, gain_db / 20.0) / std::ldexp(1.0, bit_depth - 8);
}

inline double SensorParams::Electrons(double v, double t_ms) const {
  return quantum_efficiency * photons_white_per_ms * t_ms * v / 255.0;
}

inline double SensorParams::MeanDn(double v, double t_ms) const {
  return black_level_dn + SystemGain() * std::min(saturation_e, Electrons(v, t_ms));
}

inline double SensorParams::VarianceDn(double v, double t_ms) const {
  const double K = SystemGain();
  return K * K * (dark_noise_e * dark_noise_e + Electrons(v, t_ms));
}

}  // namespace safecell::perception
