// libsafecell_video.so: the watchers' videos (`safecell render --video`),
// OpenCV's videoio behind a C interface, loaded by video_writer.cc only when
// a video is asked for. videoio brings 243 shared libraries (FFmpeg,
// GStreamer, ...); every other run of the program starts without them
// (docs/PERFORMANCE.md: start-up).
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <exception>

extern "C" {

// A writer of MJPG frames of width x height at fps into `path`, or null
// (`error` says why).
void* safecell_video_open(const char* path, double fps, int width, int height, char* error, int error_size) {
  try {
    auto* w = new cv::VideoWriter(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(width, height));
    if (w->isOpened()) return w;
    delete w;
    std::snprintf(error, static_cast<size_t>(error_size), "OpenCV's video writer cannot open it");
  } catch (const std::exception& e) {
    std::snprintf(error, static_cast<size_t>(error_size), "%s", e.what());
  }
  return nullptr;
}

// One BGR frame (rows of `step` bytes); 0 when OpenCV threw.
int safecell_video_write(void* writer, const unsigned char* bgr, int width, int height, long step) {
  try {
    const cv::Mat frame(height, width, CV_8UC3, const_cast<unsigned char*>(bgr), static_cast<size_t>(step));
    static_cast<cv::VideoWriter*>(writer)->write(frame);
    return 1;
  } catch (const std::exception&) {
    return 0;
  }
}

void safecell_video_close(void* writer) { delete static_cast<cv::VideoWriter*>(writer); }

// The frames of the video at `path` as they read back (-1: it cannot be opened).
long safecell_video_count_frames(const char* path) {
  try {
    cv::VideoCapture check(path);
    if (!check.isOpened()) return -1;
    long frames = 0;
    for (cv::Mat f; check.read(f);) ++frames;
    return frames;
  } catch (const std::exception&) {
    return -1;
  }
}

}  // extern "C"
