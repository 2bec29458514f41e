#include "runner/video_writer.h"

#include <dlfcn.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <vector>

#ifndef SAFECELL_PLUGIN_RELDIR
#define SAFECELL_PLUGIN_RELDIR "../lib/safecell"
#endif
#ifndef SAFECELL_BUILD_PLUGIN_DIR
#define SAFECELL_BUILD_PLUGIN_DIR ""
#endif

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

struct Plugin {
  void* (*open)(const char*, double, int, int, char*, int) = nullptr;
  int (*write)(void*, const unsigned char*, int, int, long) = nullptr;
  void (*close)(void*) = nullptr;
  long (*count)(const char*) = nullptr;
};

// Loaded once per process; throws naming every place it looked.
const Plugin& LoadPlugin() {
  static std::once_flag once;
  static Plugin plugin;
  static std::string failure;
  std::call_once(once, [] {
    std::vector<fs::path> dirs;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      dirs.push_back(exe.parent_path());
      dirs.push_back(exe.parent_path() / SAFECELL_PLUGIN_RELDIR);
    }
    if (const char* env = std::getenv("SAFECELL_PLUGIN_DIR")) dirs.emplace_back(env);
    if (*SAFECELL_BUILD_PLUGIN_DIR) dirs.emplace_back(SAFECELL_BUILD_PLUGIN_DIR);
    std::string looked;
    for (const fs::path& d : dirs) {
      const fs::path lib = (d / "libsafecell_video.so").lexically_normal();
      looked += (looked.empty() ? "" : ", ") + lib.string();
      if (!fs::is_regular_file(lib, ec)) continue;
      void* h = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!h) {
        failure = std::string("cannot load the video plugin '") + lib.string() + "': " + dlerror();
        return;
      }
      plugin.open = reinterpret_cast<decltype(plugin.open)>(dlsym(h, "safecell_video_open"));
      plugin.write = reinterpret_cast<decltype(plugin.write)>(dlsym(h, "safecell_video_write"));
      plugin.close = reinterpret_cast<decltype(plugin.close)>(dlsym(h, "safecell_video_close"));
      plugin.count = reinterpret_cast<decltype(plugin.count)>(dlsym(h, "safecell_video_count_frames"));
      if (!plugin.open || !plugin.write || !plugin.close || !plugin.count) {
        failure = "the video plugin '" + lib.string() + "' lacks its functions (a stale build: rebuild safecell)";
      }
      return;
    }
    failure = "videos need the plugin libsafecell_video.so, not found (looked in " + looked +
              "); rebuild safecell (it builds the plugin), or set SAFECELL_PLUGIN_DIR";
  });
  if (!failure.empty()) throw std::runtime_error(failure);
  return plugin;
}

}  // namespace

VideoWriter::VideoWriter(const std::string& path, double fps, int width, int height)
    : width_(width), height_(height), path_(path) {
  const Plugin& p = LoadPlugin();
  char error[256] = "";
  writer_ = p.open(path.c_str(), fps, width, height, error, static_cast<int>(sizeof(error)));
  if (!writer_) throw std::runtime_error("cannot open a video writer for '" + path + "': " + error);
}

VideoWriter::VideoWriter(VideoWriter&& other) noexcept
    : writer_(other.writer_), width_(other.width_), height_(other.height_), path_(std::move(other.path_)) {
  other.writer_ = nullptr;
}

VideoWriter::~VideoWriter() { Close(); }

void VideoWriter::Write(const cv::Mat& bgr) {
  if (!writer_) throw std::runtime_error("video '" + path_ + "' is closed");
  if (bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_) {
    throw std::invalid_argument("video '" + path_ + "': a frame that is not " + std::to_string(width_) + " x " +
                                std::to_string(height_) + " BGR");
  }
  if (!LoadPlugin().write(writer_, bgr.data, bgr.cols, bgr.rows, static_cast<long>(bgr.step[0]))) {
    throw std::runtime_error("writing a frame of '" + path_ + "' failed");
  }
}

void VideoWriter::Close() {
  if (!writer_) return;
  LoadPlugin().close(writer_);
  writer_ = nullptr;
}

long VideoWriter::CountFrames(const std::string& path) { return LoadPlugin().count(path.c_str()); }

}  // namespace safecell::runner
