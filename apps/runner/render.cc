#include "runner/render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "perception/camera_model.h"
#include "runner/png_file.h"
#include "runner/video_writer.h"
#include "perception/renderer.h"
#include "perception/watcher_observer.h"
#include "sim/cell_simulation.h"

namespace safecell::runner {

namespace {

cv::Mat MaskImage(const cv::Mat& instance) {
  cv::Mat out(instance.size(), CV_8UC3);
  for (int y = 0; y < instance.rows; ++y) {
    for (int x = 0; x < instance.cols; ++x) {
      const unsigned id = instance.at<uint16_t>(y, x);
      // A fixed pseudo-random colour per instance (0: black).
      const unsigned h = id * 2654435761u;
      out.at<cv::Vec3b>(y, x) = id == 0 ? cv::Vec3b(0, 0, 0) : cv::Vec3b(h & 255, (h >> 8) & 255, (h >> 16) & 255);
    }
  }
  return out;
}

cv::Mat DepthImage(const cv::Mat& depth) {
  cv::Mat out(depth.size(), CV_8UC1);
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const double z = static_cast<double>(depth.at<float>(y, x));
      out.at<uchar>(y, x) = std::isfinite(z) ? cv::saturate_cast<uchar>(255.0 * (1.0 - (z - 1.0) / 20.0)) : 0;
    }
  }
  return out;
}

// One marker per person's vest found (detections in the persons' order).
cv::Mat Overlay(const cv::Mat& bgr, const std::vector<perception::VestDetection>& dets, const std::string& label) {
  cv::Mat out = bgr.clone();
  int found = 0;
  for (const perception::VestDetection& d : dets) {
    if (!d.found) continue;
    ++found;
    const cv::Point c(static_cast<int>(std::lround(d.uv.x())), static_cast<int>(std::lround(d.uv.y())));
    cv::drawMarker(out, c, cv::Scalar(0, 0, 255), cv::MARKER_CROSS, 24, 2);
    cv::circle(out, c, static_cast<int>(std::sqrt(d.area_px / M_PI)) + 6, cv::Scalar(0, 0, 255), 2);
  }
  std::string status;
  if (found == 0) status = "  NO DETECTION";
  else if (found < static_cast<int>(dets.size())) status = "  " + std::to_string(found) + " of " + std::to_string(dets.size()) + " vests";
  cv::putText(out, label + status, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(20, 20, 20), 2);
  return out;
}

std::vector<perception::VestDetection> DetectAll(const std::vector<perception::VestDetector>& detectors,
                                                 const cv::Mat& bgr) {
  std::vector<perception::VestDetection> d;
  for (const auto& det : detectors) d.push_back(det.Detect(bgr));
  return d;
}

void Write(const std::string& path, const cv::Mat& img, std::vector<std::string>* written) {
  WritePng(path, img);
  written->push_back(path);
}

}  // namespace

std::vector<std::string> RenderWatchers(const scenario::ScenarioConfig& config_in, const RenderRequest& req) {
  scenario::ScenarioConfig config = config_in;
  config.world_enabled = true;
  config.perception.mode = scenario::PerceptionMode::kWatchers;
  if (config.watchers.empty()) throw scenario::ScenarioError(config.source, {"watchers: the scenario has no watcher camera"});
  std::vector<double> times = req.times;
  std::sort(times.begin(), times.end());
  if (req.video && req.video_duration >= 0.0 && !(req.video_duration <= config.duration)) {
    throw scenario::ScenarioError(config.source, {"--duration: " + std::to_string(req.video_duration) +
                                                  " s is beyond the scenario's duration " +
                                                  std::to_string(config.duration) + " s"});
  }
  // With --video the run stops at the video's end: no requested image may lie beyond it.
  const double last = req.video && req.video_duration >= 0.0 ? req.video_duration : config.duration;
  for (double t : times) {
    if (!(t >= 0.0 && t <= last)) {
      throw scenario::ScenarioError(config.source, {"--times: " + std::to_string(t) + " s is outside [0, " +
                                                    std::to_string(last) + "] s (the " +
                                                    (last < config.duration ? "video's" : "scenario's") + " duration)"});
    }
  }
  std::filesystem::create_directories(req.out_dir);
  control::NullEventSink events;
  sim::CellSimulation sim(config, config.seed, &events);
  perception::WatcherObserver& w = *sim.watchers();
  std::vector<perception::VestDetector> detectors;  // one per person's vest
  for (const auto& p : config.persons) detectors.emplace_back(perception::VestDetectorParams::ForVest(p.vest));
  std::vector<std::string> written;

  std::vector<VideoWriter> videos;
  std::vector<double> next_video_frame;
  if (req.video) {
    for (int i = 0; i < w.num_cameras(); ++i) {
      const auto& c = w.camera(i).config();
      const std::string path = req.out_dir + "/" + c.name + ".avi";
      videos.emplace_back(path, c.fps, c.width, c.height);
      written.push_back(path);
      next_video_frame.push_back(0.0);
    }
  }
  std::vector<long> video_frames(videos.size(), 0);
  const double t_end = req.video ? (req.video_duration >= 0.0 ? req.video_duration : config.duration)
                                 : (times.empty() ? 0.0 : times.back());
  size_t next = 0;
  perception::RenderedImage img;
  long frame = 0;
  while (true) {
    sim.Evaluate();
    const double t = sim.time();
    sim.PoseWorld();
    while (next < times.size() && t + 0.5 * sim.dt() >= times[next]) {
      for (int i = 0; i < w.num_cameras(); ++i) {
        w.RenderView(i, true, frame, &img);
        const auto d = DetectAll(detectors, img.bgr);
        char stem[256];
        std::snprintf(stem, sizeof(stem), "%s/%s_t%.2f", req.out_dir.c_str(), w.camera(i).config().name.c_str(),
                      times[next]);
        char label[128];
        std::snprintf(label, sizeof(label), "%s  t = %.2f s", w.camera(i).config().name.c_str(), t);
        Write(std::string(stem) + ".png", img.bgr, &written);
        Write(std::string(stem) + "_mask.png", MaskImage(img.instance), &written);
        Write(std::string(stem) + "_depth.png", DepthImage(img.depth), &written);
        Write(std::string(stem) + "_overlay.png", Overlay(img.bgr, d, label), &written);
      }
      ++next;
    }
    for (size_t i = 0; i < videos.size(); ++i) {
      if (t + 1e-9 < next_video_frame[i]) continue;
      w.RenderView(static_cast<int>(i), true, frame, &img);
      char label[128];
      std::snprintf(label, sizeof(label), "%s  t = %.2f s", w.camera(static_cast<int>(i)).config().name.c_str(), t);
      videos[i].Write(Overlay(img.bgr, DetectAll(detectors, img.bgr), label));
      ++video_frames[i];
      next_video_frame[i] += 1.0 / w.camera(static_cast<int>(i)).config().fps;
    }
    ++frame;
    if (t >= t_end - 1e-9) break;
    sim.Advance();
  }
  // OpenCV's writer reports no failed write (a full disk cut videos short
  // with exit 0): each video is read back and its frames counted.
  for (size_t i = 0; i < videos.size(); ++i) {
    videos[i].Close();
    const std::string path = req.out_dir + "/" + w.camera(static_cast<int>(i)).config().name + ".avi";
    const long frames = VideoWriter::CountFrames(path);
    if (frames != video_frames[i]) {
      throw std::runtime_error("writing '" + path + "' failed: it reads back with " + std::to_string(frames) + " of " +
                               std::to_string(video_frames[i]) + " frames (disk full?)");
    }
  }
  return written;
}

bool WriteWorstClearanceImage(const sim::CellSimulation& sim, const std::string& path) {
  const sim::ValidationStage* v = sim.validation();
  if (!v || !v->totals().human.known() || !sim.world()) return false;
  const auto& worst = v->totals().human;
  const auto& bodies = sim.world()->bodies();
  const auto& X_W = v->totals().X_W_bodies_at_worst;
  if (X_W.size() != bodies.size()) return false;

  // Aim at the pair's midpoint from 3.5 m away, across the line between the
  // witness points (both bodies side by side), 30 degrees above the horizon.
  const Eigen::Vector3d mid = 0.5 * (worst.p_WA + worst.p_WB);
  Eigen::Vector3d across = (worst.p_WA - worst.p_WB).cross(Eigen::Vector3d::UnitZ());
  if (across.norm() < 1e-9) across = Eigen::Vector3d::UnitX();
  across.normalize();
  const Eigen::Vector3d eye = mid + 3.5 * (std::cos(M_PI / 6.0) * across + std::sin(M_PI / 6.0) * Eigen::Vector3d::UnitZ());
  perception::CameraConfig cam;
  cam.name = "worst_clearance";
  cam.position = eye;
  cam.look_at = mid;
  cam.width = 960;
  cam.height = 720;
  cam.fov_y_rad = 55.0 * M_PI / 180.0;
  const perception::CameraModel camera(cam);

  std::vector<perception::RenderItem> items;
  for (size_t b = 0; b < bodies.size(); ++b) {
    const bool robot_side = static_cast<int>(b) == worst.body_a, human_side = static_cast<int>(b) == worst.body_b;
    Eigen::Vector3d rgb = 0.35 * bodies[b].rgb + Eigen::Vector3d::Constant(0.45);  // greyed
    if (robot_side) rgb = Eigen::Vector3d(0.95, 0.1, 0.1);
    if (human_side) rgb = Eigen::Vector3d(0.9, 0.1, 0.9);
    items.push_back({&bodies[b].mesh, X_W[b], rgb, static_cast<int>(b) + 1});
  }
  perception::Renderer renderer;
  perception::RenderedImage img;
  renderer.Render(camera, items, &img, nullptr, /*with_mask=*/false);

  // The witness points and the line between them, and what they mean.
  const Eigen::Vector2d a = camera.ProjectWorld(worst.p_WA), b = camera.ProjectWorld(worst.p_WB);
  const cv::Point pa(static_cast<int>(std::lround(a.x())), static_cast<int>(std::lround(a.y())));
  const cv::Point pb(static_cast<int>(std::lround(b.x())), static_cast<int>(std::lround(b.y())));
  cv::line(img.bgr, pa, pb, cv::Scalar(0, 200, 255), 2, cv::LINE_AA);
  cv::circle(img.bgr, pa, 6, cv::Scalar(0, 0, 200), 2, cv::LINE_AA);
  cv::circle(img.bgr, pb, 6, cv::Scalar(200, 0, 200), 2, cv::LINE_AA);
  const auto& name_a = bodies[static_cast<size_t>(worst.body_a)].name;
  const auto& name_b = bodies[static_cast<size_t>(worst.body_b)].name;
  char label[256];
  std::snprintf(label, sizeof(label), "t = %.2f s   %s (red) <-> %s (magenta)   clearance %.1f mm", worst.t,
                name_a.c_str(), name_b.c_str(), 1e3 * worst.value);
  cv::rectangle(img.bgr, cv::Point(0, 0), cv::Point(cam.width, 34), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::putText(img.bgr, label, cv::Point(10, 23), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  WritePng(path, img.bgr);
  return true;
}

}  // namespace safecell::runner
