// The sensor model (perception/sensor_params.h) against EMVA 1288's linear
// model: a uniform patch's mean and temporal variance over many frames, the
// photon transfer's linearity and saturation, and the auto-exposure's lag.
#include <gtest/gtest.h>

#include <cmath>

#include "perception/image_noise.h"

namespace safecell::perception {
namespace {

struct PatchStats {
  double mean = 0.0, variance = 0.0;
};

// Mean and temporal variance of a uniform patch of rendered level v, over
// `frames` frames: the variance is each pixel's over the frames (EMVA
// 1288's temporal variance: the difference of frames, here the per-pixel
// sample variance), averaged over the patch.
PatchStats Measure(const ImageNoise& sensor, int v, double exposure_ms, int frames = 24) {
  const cv::Mat clean(64, 64, CV_8UC3, cv::Scalar(v, v, v));
  std::vector<double> sum(64 * 64 * 3, 0.0), sq(64 * 64 * 3, 0.0);
  for (int f = 0; f < frames; ++f) {
    cv::Mat out;
    sensor.Form(f, 0.0, exposure_ms, clean, &out);
    const uchar* p = out.ptr<uchar>(0);
    for (size_t i = 0; i < sum.size(); ++i) {
      sum[i] += p[i];
      sq[i] += static_cast<double>(p[i]) * p[i];
    }
  }
  PatchStats s;
  for (size_t i = 0; i < sum.size(); ++i) {
    const double m = sum[i] / frames;
    s.mean += m;
    s.variance += (sq[i] - frames * m * m) / (frames - 1);
  }
  s.mean /= static_cast<double>(sum.size());
  s.variance /= static_cast<double>(sum.size());
  return s;
}

// mu_y = black + K mu_e and sigma_y^2 = K^2 (sigma_d^2 + mu_e) + 1/12, at
// several signal levels and gains. 24 frames x 12,288 sub-pixels: the
// variance's relative standard error is sqrt(2 / (23 x 12288)) = 0.26 %;
// the 1/12 of the rounding holds for sigma_y above about 0.5 DN (it is 0.6-2 DN
// here); tolerances 4 % on the variance, 0.1 DN + 0.3 % on the mean.
TEST(Sensor, AUniformPatchHasEmvasMeanAndVariance) {
  int checked = 0;
  for (const double gain_db : {0.0, 6.0, 12.0}) {
    SensorParams p;
    p.gain_db = gain_db;
    p.black_level_dn = 4.0;
    const ImageNoise sensor(p, 11);
    for (const int v : {40, 120, 200}) {
      const double t = 2.0;
      const double K = p.SystemGain();
      const double mu_e = p.Electrons(v, t);
      const double mean = p.black_level_dn + K * mu_e;
      if (mean > 230.0) continue;  // clipping at 255 would cut the noise's tail
      const double var0 = K * K * (p.dark_noise_e * p.dark_noise_e + mu_e);
      if (var0 < 0.6 * 0.6) continue;  // the rounding is no longer uniform noise of variance 1/12
      const double var = var0 + 1.0 / 12.0;
      ++checked;
      const PatchStats s = Measure(sensor, v, t);
      EXPECT_NEAR(s.mean, mean, 0.1 + 0.003 * mean) << "gain " << gain_db << " dB, v " << v;
      EXPECT_NEAR(s.variance, var, 0.04 * var) << "gain " << gain_db << " dB, v " << v << ", mean " << mean;
    }
  }
  EXPECT_GE(checked, 5);
}

// The gain and the full well as EMVA 1288 defines them: at 0 dB the well
// spans the ADC (the top 8 bits kept); the photon transfer is linear in the
// exposure until the well is full, then the output stays at its top.
TEST(Sensor, ThePhotonTransferIsLinearUntilTheWellIsFull) {
  SensorParams p;
  EXPECT_NEAR(p.SystemGain() * p.saturation_e, 4095.0 / 16.0, 1e-9);  // 12-bit codes, the top 8 bits
  const ImageNoise sensor(p, 3);
  const int v = 128;
  const double t_full = p.saturation_e / (p.quantum_efficiency * p.photons_white_per_ms * v / 255.0);
  const PatchStats a = Measure(sensor, v, 0.2 * t_full), b = Measure(sensor, v, 0.4 * t_full);
  EXPECT_NEAR(b.mean / a.mean, 2.0, 0.01);
  const PatchStats full = Measure(sensor, v, 1.5 * t_full);
  EXPECT_GT(full.mean, 254.9);    // saturated: the top code (255.94 before the 8-bit output's limit) ...
  EXPECT_LT(full.variance, 0.05);  // ... the shot noise clipped at the well, the dark noise (0.12 DN) below a code
}

// Another seed, another noise; the same seed, the same image.
TEST(Sensor, TheNoiseIsTheSeeds) {
  const cv::Mat clean(48, 64, CV_8UC3, cv::Scalar(90, 140, 200));
  cv::Mat a, b, c;
  ImageNoise(SensorParams{}, 5).Form(2, 0.6, 3.0, clean, &a);
  ImageNoise(SensorParams{}, 5).Form(2, 0.6, 3.0, clean, &b);
  ImageNoise(SensorParams{}, 6).Form(2, 0.6, 3.0, clean, &c);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 1000.0);
}

// The auto-exposure closes 1 - exp(-T / tau) of the gap in log exposure per
// frame, converges to the target, and stays within its limits and the frame period.
TEST(Sensor, TheAutoExposureFollowsWithItsLag) {
  SensorParams p;
  const ImageNoise sensor(p, 1);
  const cv::Mat clean(48, 64, CV_8UC3, cv::Scalar(100, 100, 100));
  const double period = 1.0 / 30.0;
  const double t_target = p.ae_target * 255.0 / (p.SystemGain() * p.quantum_efficiency * p.photons_white_per_ms * 100.0 / 255.0);
  double t = 1.0;
  const double next = sensor.NextExposure(clean, t, period);
  const double alpha = 1.0 - std::exp(-period / p.ae_time_constant_s);
  EXPECT_NEAR(std::log(next / t), alpha * std::log(t_target / t), 1e-9);
  for (int k = 0; k < 200; ++k) t = sensor.NextExposure(clean, t, period);
  EXPECT_NEAR(t, t_target, 1e-6 * t_target);
  // A black scene: the exposure opens to its longest, never beyond the frame period.
  const cv::Mat dark = cv::Mat::zeros(48, 64, CV_8UC3);
  for (int k = 0; k < 200; ++k) t = sensor.NextExposure(dark, t, period);
  EXPECT_DOUBLE_EQ(t, std::min(p.exposure_max_ms, 1e3 * period));
  SensorParams fixed = p;
  fixed.auto_exposure = false;
  EXPECT_DOUBLE_EQ(ImageNoise(fixed, 1).NextExposure(clean, 2.5, period), 2.5);
}

}  // namespace
}  // namespace safecell::perception
