#include "perception/image_noise.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace safecell::perception {

ImageNoise::ImageNoise(const NoiseParams& params, std::uint64_t seed) : params_(params), seed_(seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  pool_.resize(1u << 20);
  for (auto& v : pool_) v = n(rng);
}

void ImageNoise::Apply(long frame_index, cv::Mat* bgr) const {
  if (params_.motion_blur_px > 1) cv::blur(*bgr, *bgr, cv::Size(params_.motion_blur_px, 1));
  std::mt19937_64 rng(seed_ ^ (0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(frame_index + 1)));
  const size_t mask = pool_.size() - 1;
  size_t idx = rng() & mask;
  const size_t stride = (rng() | 1u) & mask;  // odd: visits the whole pool
  const double g = params_.exposure, r2 = params_.read_noise * params_.read_noise;
  const double s2 = params_.shot_noise * params_.shot_noise / 255.0;
  for (int y = 0; y < bgr->rows; ++y) {
    auto* row = bgr->ptr<uchar>(y);
    for (int x = 0; x < bgr->cols * 3; ++x) {
      const double i = g * row[x];
      const double sigma = std::sqrt(r2 + s2 * i);
      idx = (idx + stride) & mask;
      row[x] = static_cast<uchar>(std::clamp(std::lround(i + sigma * static_cast<double>(pool_[idx])), 0L, 255L));
    }
  }
}

}  // namespace safecell::perception
