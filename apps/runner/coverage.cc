#include "runner/coverage.h"
#include "runner/png_file.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/camera_model.h"
#include "perception/fusion.h"
#include "perception/renderer.h"
#include "perception/vest_detector.h"
#include "runner/run_folder.h"
#include "sim/cell_simulation.h"
#include "sim/perception_stage.h"
#include "twin/human_body.h"
#include "twin/operator_script.h"

namespace safecell::runner {
namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

}  // namespace

CoverageModel::CoverageModel(const scenario::ScenarioConfig& config_in, const CoverageRequest& req) : request_(req) {
  scenario::ScenarioConfig config = config_in;
  if (config.watchers.empty()) throw scenario::ScenarioError(config.source, {"watchers: the scenario has no watcher camera"});
  if (!(req.cell_m >= 0.01 && req.cell_m <= 1.0)) throw std::invalid_argument("--cell: the grid spacing must be in [0.01, 1] m");
  config.world_enabled = true;
  config.perception.mode = scenario::PerceptionMode::kIdeal;  // the world only: the cameras are evaluated here
  control::NullEventSink events;
  sim::CellSimulation sim(config, config.seed, &events);
  sim.PoseWorld();
  // Each watcher's view of the static cell (its depth decides occlusion).
  std::vector<perception::RenderItem> items;
  const auto& bodies = sim.world()->bodies();
  for (size_t b = 0; b < bodies.size(); ++b) {
    if (bodies[b].kind != twin::BodyKind::kFloor && bodies[b].kind != twin::BodyKind::kStation) continue;
    items.push_back({&bodies[b].mesh, bodies[b].X_WB, bodies[b].rgb, static_cast<int>(b) + 1});
    if (bodies[b].kind != twin::BodyKind::kStation) continue;
    std::vector<cv::Point2f> plan, hull;
    for (const auto& part : bodies[b].mesh.Transformed(bodies[b].X_WB).parts)
      for (const auto& v : part.vertices) plan.emplace_back(static_cast<float>(v.x()), static_cast<float>(v.y()));
    cv::convexHull(plan, hull);
    footprints_.emplace_back();
    for (const auto& q : hull) footprints_.back().emplace_back(q.x, q.y);
  }
  perception::Renderer renderer;
  for (const auto& w : config.watchers) {
    cameras_.emplace_back(sim::CameraConfigOf(w));
    static_scene_.emplace_back();
    renderer.Render(cameras_.back(), items, &static_scene_.back(), nullptr, false);
  }
  const scenario::PersonConfig& person = config.persons.at(0);
  const twin::HumanBodyDims dims = twin::HumanBodyDims::FromStature(person.stature);
  chest_height_ = dims.hip_height + dims.chest_z;
  vest_area_ = 2.0 * dims.shoulder_half_width * 0.45;  // the shoulders' width by the chest's height
  min_area_px_ = perception::VestDetectorParams::ForVest(person.vest).min_area_px;
}

CoverageModel::Point CoverageModel::At(const Eigen::Vector3d& p) const {
  Point out;
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  for (size_t k = 0; k < cameras_.size(); ++k) {
    const perception::CameraModel& cam = cameras_[k];
    const Eigen::Vector3d p_C = cam.X_CW() * p;
    if (p_C.z() <= 0.1) continue;
    const Eigen::Vector2d uv = cam.ProjectWorld(p);
    const int w = cam.config().width, h = cam.config().height;
    if (!(uv.x() >= 8 && uv.y() >= 8 && uv.x() < w - 8 && uv.y() < h - 8)) continue;
    const double depth =
        static_cast<double>(static_scene_[k].depth.at<float>(static_cast<int>(uv.y()), static_cast<int>(uv.x())));
    if (std::isfinite(depth) && depth < p_C.z() - 0.05) continue;  // a station or the floor in front
    if (cam.fx() * cam.fy() * vest_area_ / (p_C.z() * p_C.z()) < min_area_px_) continue;  // too small to detect
    ++out.views;
    J += perception::ViewInformation(cam, p, request_.detection_std_px);
  }
  if (out.views == 0) return out;
  const Eigen::Matrix3d cov = perception::FusedCovariance(J, out.views, request_.height_prior_std);
  out.error = std::sqrt(std::max(0.0, cov.trace()));
  return out;
}

CoverageSummary WriteCoverage(const scenario::ScenarioConfig& config, const CoverageRequest& req) {
  RunFolder folder(req.out_dir);
  const CoverageModel model(config, req);
  const double chest_height = model.chest_height();
  const std::vector<std::vector<Eigen::Vector2d>>& footprints = model.footprints();
  // The grid, cell centres over the floor (centred on the origin).
  CoverageSummary sum;
  const Eigen::Vector2d size = config.floor_size;
  sum.nx = static_cast<int>(std::floor(size.x() / req.cell_m));
  sum.ny = static_cast<int>(std::floor(size.y() / req.cell_m));
  const double x0 = -0.5 * sum.nx * req.cell_m, y0 = -0.5 * sum.ny * req.cell_m;
  std::vector<int> count(static_cast<size_t>(sum.nx * sum.ny));
  std::vector<double> error(count.size());
  std::vector<double> seen_errors;
  long none = 0, one = 0, two = 0;
  for (int j = 0; j < sum.ny; ++j) {
    for (int i = 0; i < sum.nx; ++i) {
      const Eigen::Vector3d p(x0 + (i + 0.5) * req.cell_m, y0 + (j + 0.5) * req.cell_m, chest_height);
      const CoverageModel::Point c = model.At(p);
      const size_t k = static_cast<size_t>(j * sum.nx + i);
      count[k] = c.views;
      error[k] = c.error;
      (c.views == 0 ? none : c.views == 1 ? one : two) += 1;
      if (c.views > 0) seen_errors.push_back(c.error);
    }
  }
  const double n = static_cast<double>(count.size());
  sum.fraction_none = none / n;
  sum.fraction_one = one / n;
  sum.fraction_two_plus = two / n;
  sum.error_p50 = Percentile(seen_errors, 0.5);
  sum.error_p95 = Percentile(seen_errors, 0.95);
  // Along every person's walks.
  std::vector<Eigen::Vector2d> path;
  std::vector<double> path_height;  // each person's walk at her own chest height
  for (const auto& pc : config.persons) {
    const twin::HumanBodyDims d = twin::HumanBodyDims::FromStature(pc.stature);
    const twin::OperatorScript script(pc.script);
    for (const auto& leg : script.legs()) {
      if (leg.length <= 0.0) continue;
      for (double s = 0.0; s <= leg.length; s += 0.1) {
        path.push_back(leg.from + (leg.to - leg.from) * (s / leg.length));
        path_height.push_back(d.hip_height + d.chest_z);
      }
    }
  }
  long path_two = 0, path_seen = 0;
  double path_sum = 0.0;
  for (size_t k = 0; k < path.size(); ++k) {
    const Eigen::Vector2d& q = path[k];
    const CoverageModel::Point c = model.At(Eigen::Vector3d(q.x(), q.y(), path_height[k]));
    path_two += c.views >= 2;
    if (c.views > 0) {
      ++path_seen;
      path_sum += c.error;
      sum.path_error_max = std::max(sum.path_error_max, c.error);
    }
  }
  sum.path_fraction_two_plus = path.empty() ? std::nan("") : static_cast<double>(path_two) / path.size();
  sum.path_error_mean = path_seen ? path_sum / path_seen : std::nan("");
  // A blind point: unbounded; no walk at all: unknown.
  if (path.empty() || path_seen < static_cast<long>(path.size())) sum.path_error_max = std::nan("");

  // The floor map: two panels (views; expected error), world x right, y up.
  const double ppm = 40.0;  // px per m
  const int pw = static_cast<int>(std::lround(size.x() * ppm)), ph = static_cast<int>(std::lround(size.y() * ppm));
  const int margin = 30, legend = 70;
  cv::Mat img(ph + 2 * margin + legend, 2 * pw + 3 * margin, CV_8UC3, cv::Scalar(255, 255, 255));
  auto to_px = [&](int panel, double x, double y) {
    return cv::Point(margin + panel * (pw + margin) + static_cast<int>(std::lround((x + 0.5 * size.x()) * ppm)),
                     margin + static_cast<int>(std::lround((0.5 * size.y() - y) * ppm)));
  };
  const double e_max = 0.15;  // m: the error colour scale's top
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int v = 0; v < 256; ++v) ramp.at<uchar>(0, v) = static_cast<uchar>(v);
  cv::Mat lut;
  cv::applyColorMap(ramp, lut, cv::COLORMAP_VIRIDIS);
  const cv::Scalar view_colour[4] = {cv::Scalar(70, 70, 70), cv::Scalar(0, 170, 255), cv::Scalar(60, 170, 60),
                                     cv::Scalar(200, 120, 40)};
  for (int j = 0; j < sum.ny; ++j) {
    for (int i = 0; i < sum.nx; ++i) {
      const size_t k = static_cast<size_t>(j * sum.nx + i);
      const double x = x0 + i * req.cell_m, y = y0 + j * req.cell_m;
      for (int panel = 0; panel < 2; ++panel) {
        cv::Scalar colour = view_colour[std::min(count[k], 3)];
        if (panel == 1) {
          if (count[k] == 0) {
            colour = view_colour[0];
          } else {
            const int v = static_cast<int>(std::lround(255.0 * std::min(1.0, error[k] / e_max)));
            const cv::Vec3b c = lut.at<cv::Vec3b>(0, v);
            colour = cv::Scalar(c[0], c[1], c[2]);
          }
        }
        cv::rectangle(img, to_px(panel, x, y + req.cell_m), to_px(panel, x + req.cell_m, y), colour, cv::FILLED);
      }
    }
  }
  for (int panel = 0; panel < 2; ++panel) {
    for (const auto& footprint : footprints) {
      std::vector<cv::Point> poly;
      for (const auto& q : footprint) poly.push_back(to_px(panel, q.x(), q.y()));
      cv::polylines(img, poly, /*isClosed=*/true, cv::Scalar(255, 255, 255), 2);
    }
    for (size_t k = 1; k < path.size(); ++k) {
      if ((path[k] - path[k - 1]).norm() < 0.15 && k % 2 == 0) {
        cv::line(img, to_px(panel, path[k - 1].x(), path[k - 1].y()), to_px(panel, path[k].x(), path[k].y()),
                 cv::Scalar(255, 0, 255), 2);
      }
    }
    for (const auto& w : config.watchers) {
      const Eigen::Vector2d c = w.position.head<2>().cwiseMax(-0.5 * size).cwiseMin(0.5 * size);
      const Eigen::Vector2d a = c + 1.2 * (w.look_at - w.position).head<2>().normalized();
      cv::arrowedLine(img, to_px(panel, c.x(), c.y()), to_px(panel, a.x(), a.y()), cv::Scalar(0, 0, 220), 2);
      cv::circle(img, to_px(panel, c.x(), c.y()), 6, cv::Scalar(0, 0, 220), cv::FILLED);
      cv::putText(img, w.name, to_px(panel, c.x(), c.y()) + cv::Point(8, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  cv::Scalar(0, 0, 0), 1);
    }
  }
  char line[256];
  const int ty = ph + 2 * margin;
  cv::putText(img, "watchers seeing a standing person's vest:", cv::Point(margin, margin - 10), cv::FONT_HERSHEY_SIMPLEX,
              0.45, cv::Scalar(0, 0, 0), 1);
  std::snprintf(line, sizeof(line), "expected position error (0 - %.2f m), %.1f px detection noise:", e_max,
                req.detection_std_px);
  cv::putText(img, line, cv::Point(2 * margin + pw, margin - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1);
  const char* names[4] = {"none", "one (height prior)", "two", "three or more"};
  for (int k = 0; k < 4; ++k) {
    cv::rectangle(img, cv::Rect(margin + 150 * k, ty, 14, 14), view_colour[k], cv::FILLED);
    cv::putText(img, names[k], cv::Point(margin + 150 * k + 20, ty + 12), cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(0, 0, 0), 1);
  }
  for (int v = 0; v < 256; ++v) {
    const cv::Vec3b c = lut.at<cv::Vec3b>(0, v);
    cv::line(img, cv::Point(2 * margin + pw + v, ty), cv::Point(2 * margin + pw + v, ty + 14), cv::Scalar(c[0], c[1], c[2]));
  }
  std::snprintf(line, sizeof(line), "0 m ... %.2f m and beyond", e_max);
  cv::putText(img, line, cv::Point(2 * margin + pw + 262, ty + 12), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1);
  std::snprintf(line, sizeof(line),
                "floor: %.0f%% two or more views, %.0f%% one, %.0f%% none; error median %.3f m, 95%% %.3f m; "
                "her walks (magenta): %.0f%% two views, mean error %.3f m",
                100 * sum.fraction_two_plus, 100 * sum.fraction_one, 100 * sum.fraction_none, sum.error_p50,
                sum.error_p95, 100 * sum.path_fraction_two_plus, sum.path_error_mean);
  cv::putText(img, line, cv::Point(margin, ty + 40), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1);
  cv::putText(img, "white: stations and occluders; red: watchers (clamped to the floor's edge), aimed", cv::Point(margin, ty + 58),
              cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1);

  const std::vector<unsigned char> png = EncodePng(img);
  {
    StagedFile f(folder.staging(), "coverage.png");
    f.out().write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    f.Commit();
  }
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["scenario"] = config.source;
  j["model"] = {{"chest_height_m", chest_height},
                {"vest_area_m2", model.vest_area()},
                {"min_blob_px", model.min_area_px()},
                {"detection_std_px", req.detection_std_px},
                {"height_prior_std_m", req.height_prior_std},
                {"occluders", "the floor, the stations and the occluders (robots and persons left out)"}};
  j["grid"] = {{"x0_m", x0}, {"y0_m", y0}, {"cell_m", req.cell_m}, {"nx", sum.nx}, {"ny", sum.ny},
               {"order", "row-major from (x0, y0): index j * nx + i is the cell centred at (x0 + (i + 0.5) cell, y0 + (j + 0.5) cell)"}};
  nlohmann::json cams = nlohmann::json::array();
  for (const auto& w : config.watchers) {
    cams.push_back({{"name", w.name},
                    {"position", {w.position.x(), w.position.y(), w.position.z()}},
                    {"look_at", {w.look_at.x(), w.look_at.y(), w.look_at.z()}}});
  }
  j["watchers"] = cams;
  j["summary"] = {{"fraction_no_view", sum.fraction_none},
                  {"fraction_one_view", sum.fraction_one},
                  {"fraction_two_or_more_views", sum.fraction_two_plus},
                  {"error_median_m", num(sum.error_p50)},
                  {"error_p95_m", num(sum.error_p95)},
                  {"walks_fraction_two_or_more_views", num(sum.path_fraction_two_plus)},
                  {"walks_error_mean_m", num(sum.path_error_mean)},
                  {"walks_error_max_m", num(sum.path_error_max)}};
  nlohmann::json views_json = nlohmann::json::array(), error_json = nlohmann::json::array();
  for (size_t k = 0; k < count.size(); ++k) {
    views_json.push_back(count[k]);
    error_json.push_back(count[k] > 0 ? num(std::round(error[k] * 1e5) / 1e5) : nlohmann::json(nullptr));
  }
  j["views"] = views_json;
  j["error_m"] = error_json;
  {
    StagedFile f(folder.staging(), "coverage.json");
    f.out() << j.dump(1) << "\n";
    f.Commit();
  }
  folder.Commit();
  sum.written = {req.out_dir + "/coverage.png", req.out_dir + "/coverage.json"};
  return sum;
}

}  // namespace safecell::runner
