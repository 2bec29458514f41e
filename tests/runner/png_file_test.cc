// apps/runner/png_file.h: libpng's encoding of the program's images reads
// back (OpenCV's decoder) pixel for pixel, for grey, BGR and BGRA, from a
// view with its own row stride; other pixel types are refused; a file is
// written whole or not at all.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "runner/png_file.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

cv::Mat Random(int rows, int cols, int type, unsigned seed) {
  cv::Mat m(rows, cols, type);
  std::mt19937 rng(seed);
  for (int y = 0; y < rows; ++y) {
    for (size_t x = 0; x < m.cols * m.elemSize(); ++x) m.ptr<unsigned char>(y)[x] = static_cast<unsigned char>(rng());
  }
  return m;
}

TEST(PngFile, EveryPixelReadsBack) {
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4}) {
    const cv::Mat big = Random(61, 83, type, 7u + static_cast<unsigned>(type));
    const cv::Mat view = big(cv::Rect(3, 5, 70, 50));  // a stride wider than the row
    const std::vector<unsigned char> png = EncodePng(view);
    const cv::Mat back = cv::imdecode(png, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), type);
    ASSERT_EQ(back.size(), view.size());
    EXPECT_EQ(cv::norm(back, view, cv::NORM_INF), 0.0) << "type " << type;
  }
}

TEST(PngFile, OtherPixelTypesAreRefused) {
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_16UC1, cv::Scalar(1))), std::invalid_argument);
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_32FC3, cv::Scalar(1))), std::invalid_argument);
  EXPECT_THROW(EncodePng(cv::Mat()), std::invalid_argument);
}

TEST(PngFile, AFileIsWrittenWholeAndAFailureLeavesNothing) {
  const auto dir = testing::FreshTempDir("png");
  const cv::Mat img = Random(20, 30, CV_8UC3, 3);
  WritePng((dir / "a.png").string(), img);
  EXPECT_EQ(cv::norm(cv::imread((dir / "a.png").string(), cv::IMREAD_UNCHANGED), img, cv::NORM_INF), 0.0);
  EXPECT_FALSE(std::filesystem::exists(dir / "a.png.part"));
  EXPECT_THROW(WritePng((dir / "no_such_folder" / "b.png").string(), img), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(dir / "no_such_folder" / "b.png.part"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace safecell::runner
