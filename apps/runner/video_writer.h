#pragma once
// A watcher's video, written by the plugin libsafecell_video.so (OpenCV's
// videoio, loaded with dlopen on first use; video_plugin.cc). The plugin is
// looked for beside the program, in its lib/safecell/ (installed), in
// $SAFECELL_PLUGIN_DIR, and in the build tree.

#include <string>

#include <opencv2/core.hpp>

namespace safecell::runner {

class VideoWriter {
 public:
  // MJPG in an AVI container; throws std::runtime_error (no plugin: it says where it looked).
  VideoWriter(const std::string& path, double fps, int width, int height);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  VideoWriter(VideoWriter&& other) noexcept;
  void Write(const cv::Mat& bgr);  // CV_8UC3 of the video's size
  void Close();
  // The frames of `path` as they read back (the plugin's reader; -1: unreadable).
  static long CountFrames(const std::string& path);

 private:
  void* writer_ = nullptr;
  int width_ = 0, height_ = 0;
  std::string path_;
};

}  // namespace safecell::runner
