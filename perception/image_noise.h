#pragma once
// Image formation after rendering: exposure, seeded sensor noise (read noise
// and signal-dependent shot noise), optional horizontal motion blur.
// Deterministic: a frame's noise depends on (seed, frame index) only. The
// Gaussian samples come from a pool of 2^20 drawn once from the seed, read
// sequentially from a per-frame offset: cheap enough for 60 frames per
// simulated second.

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
  // In place on a CV_8UC3 image.
  void Apply(long frame_index, cv::Mat* bgr) const;

 private:
  NoiseParams params_;
  std::uint64_t seed_;
  std::vector<float> pool_;  // N(0, 1)
};

}  // namespace safecell::perception
