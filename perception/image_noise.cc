#include "perception/image_noise.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace safecell::perception {

ImageNoise::ImageNoise(const SensorParams& params, std::uint64_t seed) : params_(params), seed_(seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  pool_.resize(1u << 20);
  for (auto& v : pool_) v = n(rng);
}

void ImageNoise::Apply(long frame_index, double exposure_ms, cv::Mat* bgr, const cv::Rect* region) const {
  const cv::Rect all(0, 0, bgr->cols, bgr->rows);
  const cv::Rect r = region ? (*region & all) : all;
  if (r.empty()) return;
  std::mt19937_64 rng(seed_ ^ (0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(frame_index + 1)));
  const size_t mask = pool_.size() - 1;
  const size_t offset = rng() & mask;  // this frame's offset into the pool
  // Per rendered level at this exposure: the photo-electrons, their shot
  // noise, and the read-out's gain; the charge is clipped at the full well,
  // then the dark noise added: y = black + K (min(mu_e + sqrt(mu_e) n1, sat) + sigma_d n2),
  // with n1 and n2 drawn as one N(0, 1) when the well is far from full.
  const SensorParams& p = params_;
  const float K = static_cast<float>(p.SystemGain()), black = static_cast<float>(p.black_level_dn);
  const float sat = static_cast<float>(p.saturation_e), dark = static_cast<float>(p.dark_noise_e);
  float mean_e[256], sigma_e[256], sigma_total[256];
  bool near_full[256];
  for (int v = 0; v < 256; ++v) {
    const double e = p.Electrons(v, exposure_ms);
    mean_e[v] = static_cast<float>(e);
    sigma_e[v] = static_cast<float>(std::sqrt(e));
    sigma_total[v] = static_cast<float>(std::sqrt(e + p.dark_noise_e * p.dark_noise_e));
    near_full[v] = e + 6.0 * std::sqrt(e) >= p.saturation_e;
  }
  const float* pool = pool_.data();
  for (int y = r.y; y < r.y + r.height; ++y) {
    auto* row = bgr->ptr<uchar>(y);
    size_t idx = offset + (static_cast<size_t>(y) * static_cast<size_t>(bgr->cols) + static_cast<size_t>(r.x)) * 3;
    for (int x = 3 * r.x; x < 3 * (r.x + r.width); ++x, ++idx) {
      const uchar v = row[x];
      const float n = pool[idx & mask];
      float e;
      if (!near_full[v]) {
        e = mean_e[v] + sigma_total[v] * n;  // one draw: the sum of two independent Gaussians
      } else {
        // The dark noise's sample, half the pool away (it is another
        // sub-pixel's primary sample of this frame, about 270 rows off: a
        // correlation on the 0.12 DN dark noise of saturated pixels only).
        const float n2 = pool[(idx + (mask + 1) / 2) & mask];
        e = std::min(mean_e[v] + sigma_e[v] * n, sat) + dark * n2;
      }
      row[x] = cv::saturate_cast<uchar>(black + K * e);
    }
  }
}

double ImageNoise::NextExposure(const cv::Mat& clean, double exposure_ms, double period_s) const {
  const SensorParams& p = params_;
  const double hi = p.LongestExposure(period_s);
  if (!p.auto_exposure) return std::clamp(exposure_ms, p.exposure_min_ms, hi);
  double level[256];  // the noise-free read-out of each rendered level
  for (int v = 0; v < 256; ++v) level[v] = std::min(255.0, p.MeanDn(v, exposure_ms));
  double sum = 0.0;
  long n = 0;
  for (int y = kMeterOffset; y < clean.rows; y += kMeterStep) {
    const auto* row = clean.ptr<uchar>(y);
    for (int x = kMeterOffset; x < clean.cols; x += kMeterStep, ++n) sum += level[row[3 * x]] + level[row[3 * x + 1]] + level[row[3 * x + 2]];
  }
  if (n == 0) return exposure_ms;
  const double metered = std::max(sum / (3.0 * n) / 255.0, 1e-4);
  const double alpha = 1.0 - std::exp(-period_s / p.ae_time_constant_s);
  const double next = exposure_ms * std::pow(p.ae_target / metered, alpha);
  return std::clamp(next, p.exposure_min_ms, hi);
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

void ImageNoise::Form(long frame_index, double psf_sigma_px, double exposure_ms, const cv::Mat& clean, cv::Mat* out,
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
    const cv::Rect grown = Footprint(r, psf_sigma_px, clean.size());
    cv::Mat blurred;
    cv::GaussianBlur(clean(grown), blurred, cv::Size(2 * half + 1, 2 * half + 1), psf_sigma_px, psf_sigma_px,
                     cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
    blurred(cv::Rect(r.x - grown.x, r.y - grown.y, r.width, r.height)).copyTo(dst);
  } else {
    clean(r).copyTo(dst);
  }
  Apply(frame_index, exposure_ms, out, region ? &r : nullptr);
}

cv::Rect ImageNoise::Footprint(const cv::Rect& region, double psf_sigma_px, const cv::Size& size) {
  const cv::Rect all(0, 0, size.width, size.height);
  if (!(psf_sigma_px > 0.0)) return region & all;
  const int half = std::max(1, static_cast<int>(std::ceil(3.0 * psf_sigma_px)));
  return cv::Rect(region.x - half, region.y - half, region.width + 2 * half, region.height + 2 * half) & all;
}

void ImageNoise::FormOutside(long frame_index, double psf_sigma_px, double exposure_ms, const cv::Mat& clean,
                             cv::Mat* out, const cv::Rect& done_in) const {
  const cv::Rect all(0, 0, clean.cols, clean.rows);
  const cv::Rect done = done_in & all;
  if (done.empty()) {
    Form(frame_index, psf_sigma_px, exposure_ms, clean, out);
    return;
  }
  for (const cv::Rect& p : Around(all, done)) {
    if (!p.empty()) Form(frame_index, psf_sigma_px, exposure_ms, clean, out, &p);
  }
}

}  // namespace safecell::perception
