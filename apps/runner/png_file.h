#pragma once
// The program's PNG images (worst_clearance.png, the watchers' renders, the
// coverage and calibration maps), encoded with libpng's simplified API: 8-bit
// grey (CV_8UC1), BGR (CV_8UC3) or BGRA (CV_8UC4) images. libpng, not
// OpenCV's imgcodecs, so that a run does not load imgcodecs' 139 shared
// libraries (GDAL, TIFF, OpenEXR, ...) to write one PNG (docs/PERFORMANCE.md:
// start-up).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace safecell::runner {

// The PNG file's bytes; throws std::invalid_argument for another pixel type.
std::vector<unsigned char> EncodePng(const cv::Mat& image);
// Writes `path` (as `path`.part renamed when whole); throws std::runtime_error.
void WritePng(const std::string& path, const cv::Mat& image);

}  // namespace safecell::runner
