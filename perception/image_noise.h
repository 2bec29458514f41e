#pragma once
// Image formation after rendering: the lens's PSF (a Gaussian per watcher),
// then the sensor of perception/sensor_params.h (EMVA 1288's linear model).
// Motion blur over the exposure is not modelled.
// Deterministic: a frame's noise depends on (seed, frame index) only. The
// Gaussian samples come from a pool of 2^20 drawn once from the seed, read
// at a per-frame offset plus the sub-pixel's index.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "perception/sensor_params.h"

namespace safecell::perception {

class ImageNoise {
 public:
  ImageNoise(const SensorParams& params, std::uint64_t seed);
  const SensorParams& params() const { return params_; }
  // The sensor's read-out, in place on a CV_8UC3 image of rendered levels:
  // the whole image, or only `region`. A sub-pixel's noise depends on
  // (seed, frame, its position) only, so a region now and the rest later
  // give the same image as one pass.
  void Apply(long frame_index, double exposure_ms, cv::Mat* bgr, const cv::Rect* region = nullptr) const;
  // The image the camera reads out from the rendered `clean` one: the
  // lens's PSF (a Gaussian of std `psf_sigma_px`; 0: none), then the
  // sensor, into `out` (allocated as `clean`), over `region` or the whole
  // image. The PSF mixes the colours of neighbouring surfaces at every
  // edge, so that the noise decides a vest's border pixels. It reads `clean`
  // only (neighbours included): forming a region now and the rest later
  // gives the one-pass image.
  void Form(long frame_index, double psf_sigma_px, double exposure_ms, const cv::Mat& clean, cv::Mat* out,
            const cv::Rect* region = nullptr) const;
  // The pixels of `clean` that forming `region` reads: the region grown by
  // the PSF kernel's half width, within an image of `size`.
  static cv::Rect Footprint(const cv::Rect& region, double psf_sigma_px, const cv::Size& size);
  // Everything but `done` (formed already).
  void FormOutside(long frame_index, double psf_sigma_px, double exposure_ms, const cv::Mat& clean, cv::Mat* out,
                   const cv::Rect& done) const;
  // The auto-exposure's next exposure after a frame of `clean` at
  // `exposure_ms` (metering the noise-free mean signal over the pixels (x,
  // y) with x and y = kMeterOffset modulo kMeterStep), for a frame period
  // of `period_s`.
  static constexpr int kMeterStep = 8, kMeterOffset = 4;
  double NextExposure(const cv::Mat& clean, double exposure_ms, double period_s) const;

 private:
  SensorParams params_;
  std::uint64_t seed_;
  std::vector<float> pool_;  // N(0, 1)
};

}  // namespace safecell::perception
