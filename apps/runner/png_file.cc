#include "runner/png_file.h"

#include <png.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace safecell::runner {

std::vector<unsigned char> EncodePng(const cv::Mat& image) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.cols);
  png.height = static_cast<png_uint_32>(image.rows);
  // Speed over size (zlib's fast level, no filter search): these images are
  // written once per run and mostly flat colour.
  png.flags = PNG_IMAGE_FLAG_FAST;
  switch (image.type()) {
    case CV_8UC1: png.format = PNG_FORMAT_GRAY; break;
    case CV_8UC3: png.format = PNG_FORMAT_BGR; break;
    case CV_8UC4: png.format = PNG_FORMAT_BGRA; break;
    default:
      throw std::invalid_argument("EncodePng: an image of OpenCV type " + std::to_string(image.type()) +
                                  "; 8-bit grey, BGR or BGRA only");
  }
  if (image.empty()) throw std::invalid_argument("EncodePng: an empty image");
  const auto stride = static_cast<png_int_32>(image.step[0]);
  png_alloc_size_t size = 0;
  if (!png_image_write_get_memory_size(png, size, 0, image.data, stride, nullptr)) {
    throw std::runtime_error(std::string("PNG encoding failed: ") + png.message);
  }
  std::vector<unsigned char> bytes(size);
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, image.data, stride, nullptr)) {
    throw std::runtime_error(std::string("PNG encoding failed: ") + png.message);
  }
  bytes.resize(size);
  return bytes;
}

void WritePng(const std::string& path, const cv::Mat& image) {
  const std::vector<unsigned char> bytes = EncodePng(image);
  const std::string part = path + ".part";
  {
    std::ofstream out(part, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::remove(part.c_str());
      throw std::runtime_error("cannot write '" + path + "' (disk full, or no such folder?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(part, path, ec);
  if (ec) throw std::runtime_error("cannot rename '" + part + "' to '" + path + "': " + ec.message());
}

}  // namespace safecell::runner
