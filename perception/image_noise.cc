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
  size_t idx = rng() & mask;  // this frame's offset into the pool, read sequentially
  // Mean and std of every input level: I -> g I, sqrt(read^2 + shot^2 g I / 255).
  float mean[256], sigma[256];
  for (int v = 0; v < 256; ++v) {
    const double i = params_.exposure * v;
    mean[v] = static_cast<float>(i);
    sigma[v] = static_cast<float>(std::sqrt(params_.read_noise * params_.read_noise +
                                            params_.shot_noise * params_.shot_noise * i / 255.0));
  }
  const float* pool = pool_.data();
  for (int y = 0; y < bgr->rows; ++y) {
    auto* row = bgr->ptr<uchar>(y);
    const int n = bgr->cols * 3;
    for (int x = 0; x < n; ++x) {
      const uchar v = row[x];
      row[x] = cv::saturate_cast<uchar>(mean[v] + sigma[v] * pool[idx]);
      idx = (idx + 1) & mask;
    }
  }
}

}  // namespace safecell::perception
