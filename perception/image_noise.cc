#include "perception/image_noise.h"

#include <algorithm>
#include <array>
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

void ImageNoise::Apply(long frame_index, cv::Mat* bgr, const cv::Rect* region) const {
  const cv::Rect all(0, 0, bgr->cols, bgr->rows);
  const cv::Rect r = region ? (*region & all) : all;
  if (r.empty()) return;
  // Motion blur mixes neighbours: only meaningful over the whole image.
  if (params_.motion_blur_px > 1 && !region) cv::blur(*bgr, *bgr, cv::Size(params_.motion_blur_px, 1));
  std::mt19937_64 rng(seed_ ^ (0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(frame_index + 1)));
  const size_t mask = pool_.size() - 1;
  const size_t offset = rng() & mask;  // this frame's offset into the pool
  // Mean and std of every input level: I -> g I, sqrt(read^2 + shot^2 g I / 255).
  float mean[256], sigma[256];
  for (int v = 0; v < 256; ++v) {
    const double i = params_.exposure * v;
    mean[v] = static_cast<float>(i);
    sigma[v] = static_cast<float>(std::sqrt(params_.read_noise * params_.read_noise +
                                            params_.shot_noise * params_.shot_noise * i / 255.0));
  }
  const float* pool = pool_.data();
  for (int y = r.y; y < r.y + r.height; ++y) {
    auto* row = bgr->ptr<uchar>(y);
    size_t idx = offset + (static_cast<size_t>(y) * static_cast<size_t>(bgr->cols) + static_cast<size_t>(r.x)) * 3;
    for (int x = 3 * r.x; x < 3 * (r.x + r.width); ++x, ++idx) {
      const uchar v = row[x];
      row[x] = cv::saturate_cast<uchar>(mean[v] + sigma[v] * pool[idx & mask]);
    }
  }
}

namespace {

// The four parts of the image around `done` (some empty).
std::array<cv::Rect, 4> Around(const cv::Rect& all, const cv::Rect& done) {
  return {
      cv::Rect(0, 0, all.width, done.y),                                              // above
      cv::Rect(0, done.y + done.height, all.width, all.height - done.y - done.height),  // below
      cv::Rect(0, done.y, done.x, done.height),                                         // left
      cv::Rect(done.x + done.width, done.y, all.width - done.x - done.width, done.height)};  // right
}

}  // namespace

void ImageNoise::Form(long frame_index, double psf_sigma_px, const cv::Mat& clean, cv::Mat* out,
                      const cv::Rect* region) const {
  out->create(clean.size(), clean.type());
  const cv::Rect all(0, 0, clean.cols, clean.rows);
  const cv::Rect r = region ? (*region & all) : all;
  if (r.empty()) return;
  cv::Mat dst = (*out)(r);
  if (psf_sigma_px > 0.0) {
    // The region grown by the kernel's half width (clipped to the image),
    // filtered as an image of its own (borders replicated), and its inner
    // part kept: exactly the one-pass result, at the image's borders too
    // (a submatrix filtered in place rounds those rows differently).
    const int half = std::max(1, static_cast<int>(std::ceil(3.0 * psf_sigma_px)));
    const cv::Rect grown = cv::Rect(r.x - half, r.y - half, r.width + 2 * half, r.height + 2 * half) & all;
    cv::Mat blurred;
    cv::GaussianBlur(clean(grown), blurred, cv::Size(2 * half + 1, 2 * half + 1), psf_sigma_px, psf_sigma_px,
                     cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
    blurred(cv::Rect(r.x - grown.x, r.y - grown.y, r.width, r.height)).copyTo(dst);
  } else {
    clean(r).copyTo(dst);
  }
  Apply(frame_index, out, region ? &r : nullptr);
}

void ImageNoise::FormOutside(long frame_index, double psf_sigma_px, const cv::Mat& clean, cv::Mat* out,
                             const cv::Rect& done_in) const {
  const cv::Rect all(0, 0, clean.cols, clean.rows);
  const cv::Rect done = done_in & all;
  if (done.empty()) {
    Form(frame_index, psf_sigma_px, clean, out);
    return;
  }
  for (const cv::Rect& p : Around(all, done)) {
    if (!p.empty()) Form(frame_index, psf_sigma_px, clean, out, &p);
  }
}

}  // namespace safecell::perception
