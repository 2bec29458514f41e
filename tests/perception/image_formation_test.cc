// Image formation (perception/image_noise.h): the lens's PSF against its
// definition, forming the search window first and the rest after equal to
// one pass with the PSF, and the sensor noise moving a vest's detection
// under the PSF.
#include <gtest/gtest.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <utility>

#include "perception/camera_model.h"
#include "perception/image_noise.h"
#include "perception/renderer.h"
#include "perception/vest_detector.h"
#include "tests/perception/operator_scene.h"

namespace safecell::perception {
namespace {

using testing::OperatorScene;
using testing::PaperCamera;

// The lens's PSF against its definition: a point source spreads into a
// Gaussian of the stated std (second moment), its light kept (sum).
TEST(ImageFormation, APointSourceSpreadsAsThePsfSays) {
  // A noiseless sensor whose read-out equals the rendered level: no dark
  // noise, no shot noise (a vanishing gain with a matching flux), no well limit.
  SensorParams quiet;
  quiet.dark_noise_e = 0.0;
  quiet.bit_depth = 8;
  quiet.saturation_e = 255.0 * 1e6;
  quiet.quantum_efficiency = 1.0;
  quiet.photons_white_per_ms = 255.0 * 1e6;  // K = 1e-6 DN / e-: mu_y = v, sigma_y = 1e-3 sqrt(v) DN
  const ImageNoise form(quiet, 1);
  for (const double sigma : {0.6, 1.0, 1.5}) {
    cv::Mat out;
    // 8-bit output: a 3x3 source keeps the quantization small.
    cv::Mat big(61, 61, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::rectangle(big, cv::Rect(29, 29, 3, 3), cv::Scalar(255, 255, 255), cv::FILLED);
    form.Form(0, sigma, 1.0, big, &out);
    double sum = 0, m2 = 0;
    for (int y = 0; y < out.rows; ++y) {
      for (int x = 0; x < out.cols; ++x) {
        const double v = out.at<cv::Vec3b>(y, x)[1];
        sum += v;
        m2 += v * ((x - 30) * (x - 30) + (y - 30) * (y - 30));
      }
    }
    // A 3x3 box (second moment 2 x 2/3 px^2) convolved with the PSF:
    // 2 (2/3 + sigma^2). Within 4 %: the kernel is cut at 3 sigma and the
    // output is 8-bit, so the faintest tail rounds to 0 (both lower it).
    EXPECT_NEAR(sum, 9 * 255.0, 9 * 255.0 * 0.03) << sigma;
    const double expect = 2.0 * (2.0 / 3.0 + sigma * sigma);
    EXPECT_NEAR(m2 / sum, expect, 0.04 * expect) << sigma;
    EXPECT_LT(m2 / sum, expect) << sigma;
  }
}

// The watchers form the search window first and the rest only if needed:
// with the PSF reading its neighbours, the image equals the one-pass image.
TEST(ImageFormation, FormingInPiecesEqualsOnePassWithThePsf) {
  cv::Mat clean(480, 640, CV_8UC3);
  cv::randu(clean, 0, 255);
  const ImageNoise form({}, 7);
  cv::Mat a, b;
  form.Form(3, 0.8, 4.0, clean, &a);
  const cv::Rect window(500, -50, 240, 240);  // partly outside the image
  form.Form(3, 0.8, 4.0, clean, &b, &window);
  form.FormOutside(3, 0.8, 4.0, clean, &b, window);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

// With the PSF, the sensor noise decides a vest's border pixels: another
// seed moves the detected chest pixel (without it, no pixel flips).
TEST(ImageFormation, WithThePsfAnotherSeedMovesTheDetection) {
  const CameraModel cam(PaperCamera(Eigen::Vector3d(-7.5, 5.5, 3.5), Eigen::Vector3d(0, 0, 0.8)));
  const OperatorScene scene(Eigen::Vector2d(1, 1));
  Renderer r;
  RenderedImage img;
  r.Render(cam, scene.Items(), &img);
  const VestDetector detector;
  for (const double sigma : {0.0, 0.6}) {
    std::set<std::pair<double, double>> centres;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      cv::Mat out;
      ImageNoise({}, seed).Form(0, sigma, 4.0, img.bgr, &out);
      const VestDetection d = detector.Detect(out);
      ASSERT_TRUE(d.found) << sigma;
      centres.insert({d.uv.x(), d.uv.y()});
    }
    if (sigma == 0.0) {
      EXPECT_EQ(centres.size(), 1u) << "hard edges: the noise flips no pixel";
    } else {
      // Only border pixels within the noise of a colour threshold flip: a
      // few seeds share a mask. At least two distinct results.
      EXPECT_GE(centres.size(), 2u) << "six seeds, " << centres.size() << " distinct detections";
    }
  }
}


}  // namespace
}  // namespace safecell::perception
