#pragma once
// Image formation after rendering: exposure, seeded sensor noise (read noise
// and signal-dependent shot noise), optional horizontal motion blur.
// Deterministic: a frame's noise depends on (seed, frame index) only. The
// Gaussian samples come from a pool of 2^20 drawn once from the seed, read
// at a per-frame offset plus the sub-pixel's index: cheap enough for 60
// frames per simulated second.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace safecell::perception {

struct NoiseParams {
  double exposure = 1.0;     // gain on the rendered intensities
  double read_noise = 2.0;   // DN, std
  double shot_noise = 4.0;   // DN, std at full scale (255); scales with sqrt(I / 255)
  int motion_blur_px = 0;    // horizontal box blur length, 0 = off
};

class ImageNoise {
 public:
  ImageNoise(const NoiseParams& params, std::uint64_t seed);
  // In place on a CV_8UC3 image: the whole image, or only `region`. A
  // sub-pixel's noise depends on (seed, frame, its position) only, so noising
  // a region now and the rest later gives the same image as one pass.
  void Apply(long frame_index, cv::Mat* bgr, const cv::Rect* region = nullptr) const;
  // The image the sensor reads out from the rendered `clean` one: the
  // lens's PSF (a Gaussian of std `psf_sigma_px`; 0: none), then the noise,
  // into `out` (allocated as `clean`), over `region` or the whole image. The
  // PSF mixes the colours of neighbouring surfaces at every edge, so that the
  // noise decides a vest's border pixels. It reads `clean` only (neighbours
  // included): forming a region now and the rest later gives the one-pass image.
  void Form(long frame_index, double psf_sigma_px, const cv::Mat& clean, cv::Mat* out,
            const cv::Rect* region = nullptr) const;
  // Everything but `done` (formed already).
  void FormOutside(long frame_index, double psf_sigma_px, const cv::Mat& clean, cv::Mat* out,
                   const cv::Rect& done) const;

 private:
  NoiseParams params_;
  std::uint64_t seed_;
  std::vector<float> pool_;  // N(0, 1)
};

}  // namespace safecell::perception
