#include "sweep/calibrate.h"

#include "runner/png_file.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "runner/coverage.h"
#include "runner/run_folder.h"
#include "scenario/scenario.h"
#include "sweep/sweep.h"
#include "validation/error_calibration.h"

namespace safecell::sweep {

namespace fs = std::filesystem;
using validation::ErrorRatioHistogram;

namespace {

constexpr const char* kSeedField = "operator.random_walk.seed";
constexpr int kBootstrapResamples = 1000;

// Writes `text` to DIR/NAME through NAME.part (runner/run_folder.h's StagedFile).
void WriteFile(const fs::path& dir, const std::string& name, const std::string& text) {
  runner::StagedFile file(dir, name);
  file.out() << text;
  file.Commit();
}

std::string Num(double v, const char* fmt = "%.6g") {
  if (!std::isfinite(v)) return "";
  char b[48];
  std::snprintf(b, sizeof(b), fmt, v);
  return b;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + p.string() + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The floor map: two panels (tracked ticks, log scale; the share of the
// cell's ticks over k), world x right, y up, the stations outlined.
void DrawFloorMap(const ErrorRatioHistogram& h, double k, const std::vector<std::vector<Eigen::Vector2d>>& footprints,
                  const fs::path& file) {
  const validation::FloorGrid& g = h.grid();
  const double ppm = 40.0;
  const int pw = static_cast<int>(std::lround(g.nx * g.cell * ppm)), ph = static_cast<int>(std::lround(g.ny * g.cell * ppm));
  const int margin = 30, legend = 60;
  cv::Mat img(ph + 2 * margin + legend, 2 * pw + 3 * margin, CV_8UC3, cv::Scalar(255, 255, 255));
  auto to_px = [&](int panel, double x, double y) {
    return cv::Point(margin + panel * (pw + margin) + static_cast<int>(std::lround((x - g.min.x()) * ppm)),
                     margin + static_cast<int>(std::lround((g.min.y() + g.ny * g.cell - y) * ppm)));
  };
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int v = 0; v < 256; ++v) ramp.at<uchar>(0, v) = static_cast<uchar>(v);
  cv::Mat viridis, inferno;
  cv::applyColorMap(ramp, viridis, cv::COLORMAP_VIRIDIS);
  cv::applyColorMap(ramp, inferno, cv::COLORMAP_INFERNO);
  long most = 1;
  for (int c = 0; c < g.nx * g.ny; ++c) most = std::max(most, h.CellTicks(c));
  const double share_top = 1e-2;  // the second panel's top: 1 % of a cell's ticks over k
  for (int c = 0; c < g.nx * g.ny; ++c) {
    const Eigen::Vector2d lo = g.Centre(c) - Eigen::Vector2d::Constant(0.5 * g.cell);
    const long n = h.CellTicks(c);
    for (int panel = 0; panel < 2; ++panel) {
      cv::Scalar colour(215, 215, 215);  // never tracked there
      if (n > 0 && panel == 0) {
        const int v = static_cast<int>(std::lround(255.0 * std::log10(1.0 + n) / std::log10(1.0 + most)));
        const cv::Vec3b px = viridis.at<cv::Vec3b>(0, std::clamp(v, 0, 255));
        colour = cv::Scalar(px[0], px[1], px[2]);
      } else if (n > 0) {
        const double share = static_cast<double>(h.CellAbove(c, k)) / n;
        // Log scale from 1e-5 to share_top; none over: the ramp's bottom.
        const double t = share > 0.0 ? std::clamp((std::log10(share) + 5.0) / (std::log10(share_top) + 5.0), 0.05, 1.0) : 0.0;
        const cv::Vec3b px = inferno.at<cv::Vec3b>(0, static_cast<int>(std::lround(255.0 * t)));
        colour = cv::Scalar(px[0], px[1], px[2]);
      }
      cv::rectangle(img, to_px(panel, lo.x(), lo.y() + g.cell), to_px(panel, lo.x() + g.cell, lo.y()), colour,
                    cv::FILLED);
    }
  }
  for (int panel = 0; panel < 2; ++panel) {
    for (const auto& footprint : footprints) {
      std::vector<cv::Point> poly;
      for (const auto& q : footprint) poly.push_back(to_px(panel, q.x(), q.y()));
      cv::polylines(img, poly, /*isClosed=*/true, cv::Scalar(255, 255, 255), 2);
    }
  }
  const int y_text = ph + 2 * margin + 15;
  cv::putText(img, "tracked ticks per 0.5 m cell (log scale; grey: never tracked)", cv::Point(margin, y_text),
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "share of the cell's ticks over " + Num(k, "%.1f") + " sigma (k rounded up, sigma alone: no floor; log 1e-5 .. 1e-2; black: none)",
              cv::Point(2 * margin + pw, y_text), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  runner::WritePng(file.string(), img);
}

}  // namespace

double ChiSquare3Survival(double x) {
  if (!(x > 0.0)) return 1.0;
  // Q(3/2, x/2) = erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2).
  return std::erfc(std::sqrt(0.5 * x)) + std::sqrt(2.0 * x / M_PI) * std::exp(-0.5 * x);
}

CalibrationFigures RunCalibration(const CalibrateSpec& spec, int* status) {
  if (spec.walks < 1) throw SweepError("--walks needs at least 1 walk");
  if (!(spec.target > 0.0 && spec.target < 1.0)) throw SweepError("--target needs a share in (0, 1)");
  // The scenario as the walks run it: the watchers on; its own Z_d
  // calibration (perhaps this very one, not yet written) left out: the
  // calibration measures the error, which Z_d does not change.
  std::vector<std::string> sets = spec.sets;
  sets.push_back("perception.z_d=~");
  std::vector<scenario::FieldOverride> overrides;
  for (const std::string& s : sets) overrides.push_back(scenario::ParseOverride(s));
  overrides.push_back({"perception.mode", "watchers"});
  const scenario::ScenarioConfig config = scenario::LoadScenario(spec.scenario, overrides);
  if (config.persons.size() != 1 || !config.persons[0].random_walk) {
    throw SweepError("'" + spec.scenario + "' has no operator.random_walk: calibrate walks one person at random through "
                     "the cell (her walk drawn from operator.random_walk.seed); give a scenario with one, e.g. "
                     "scenarios/random_walk.yaml (its base: the cell to calibrate)");
  }
  if (config.watchers.empty()) throw SweepError("'" + spec.scenario + "' has no watchers: nothing to calibrate");

  const fs::path out(spec.out_dir);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw SweepError("--out '" + spec.out_dir + "' is not a folder");
  if (fs::exists(out, ec) && !fs::is_empty(out, ec) && !fs::exists(out / "walks", ec)) {
    throw SweepError("--out '" + spec.out_dir + "' exists, is not empty and is not a calibration's folder (no walks/): "
                     "give a new or empty folder");
  }
  fs::create_directories(out, ec);
  if (ec) throw SweepError("cannot create '" + spec.out_dir + "': " + ec.message());

  SweepSpec sweep;
  sweep.scenario = spec.scenario;
  sweep.sets = sets;
  sweep.vary.push_back(ParseVary(std::string(kSeedField) + "=1:1000000"));
  sweep.runs = spec.walks;
  sweep.seed = spec.seed;
  sweep.jobs = spec.jobs;
  sweep.out_dir = (out / "walks").string();
  sweep.perception = "watchers";
  sweep.duration = spec.duration;
  sweep.error_ratios = true;
  sweep.progress = spec.progress;
  *status = RunSweep(sweep);
  CalibrationFigures f;
  if (*status != 0) return f;

  // The walks' histograms, and their sum.
  const validation::FloorGrid grid = validation::FloorGrid::Centred(config.floor_size, 0.5);
  const double floor = config.validation.ssm.position_uncertainty;
  ErrorRatioHistogram all(grid, floor);
  std::vector<ErrorRatioHistogram> walks;
  for (int i = 0; i < spec.walks; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%04d", i);
    const fs::path file = out / "walks" / "runs" / name / "error_over_sigma.json";
    if (!fs::exists(file, ec)) {
      throw std::runtime_error("'" + file.string() + "' is missing (a run made without it): calibrate into a new --out");
    }
    walks.push_back(ErrorRatioHistogram::FromJson(ReadText(file), file.string()));
    all.Merge(walks.back());
  }
  f.walks = spec.walks;
  f.tracked_ticks = all.ticks();
  if (f.tracked_ticks == 0) throw std::runtime_error("the walks tracked her on no tick: nothing to calibrate");
  // k for Z_d as the SSM computes it, max(floor, k sigma); and for k sigma alone.
  f.z_d_floor = floor;
  // The adopted k is the 95 % upper bound over walks (the walk is the
  // independent unit): a hundred walks put the pooled estimate's tail on a
  // few dozen of them, so the point estimate alone would be a coin's toss.
  f.k_point = all.InflationOverFloor(spec.target);
  f.k = std::max(f.k_point,
                 BootstrapInflation(walks, spec.target, 0.95, kBootstrapResamples, spec.seed, /*over_floor=*/true));
  f.ticks_over_k = all.AboveFloor(f.k);
  f.ticks_over_k_point = all.AboveFloor(f.k_point);
  for (const auto& w : walks) f.walks_over_k += w.AboveFloor(f.k) > 0 ? 1 : 0;
  f.k_sigma_only = all.Inflation(spec.target);
  f.declared_k = config.validation.ssm.uncertainty_sigmas;
  f.exceedance_at_declared = static_cast<double>(all.AboveFloor(f.declared_k)) / f.tracked_ticks;
  f.exceedance_at_declared_sigma_only = static_cast<double>(all.Above(f.declared_k)) / f.tracked_ticks;
  f.gaussian_exceedance_at_k = ChiSquare3Survival(3.0 * f.k * f.k);
  f.median = all.Quantile(0.5);
  f.q99 = all.Quantile(0.99);
  f.q999 = all.Quantile(0.999);
  f.q9999 = all.Quantile(0.9999);
  f.max = all.max_ratio();

  // The distribution: each bin up to the last one used, then the kept tail.
  {
    std::ostringstream os;
    os << "r_lo,r_hi,ticks,share_above_r_hi,gaussian_share_above_r_hi\n";
    int last = 0;
    for (int i = 0; i < ErrorRatioHistogram::kBins; ++i) {
      if (all.bins()[static_cast<size_t>(i)] > 0) last = i;
    }
    long above = f.tracked_ticks;
    for (int i = 0; i <= last; ++i) {
      const long n = all.bins()[static_cast<size_t>(i)];
      above -= n;
      const double hi = (i + 1) * ErrorRatioHistogram::kBin;
      os << Num(i * ErrorRatioHistogram::kBin, "%.2f") << ',' << Num(hi, "%.2f") << ',' << n << ','
         << Num(static_cast<double>(above) / f.tracked_ticks) << ',' << Num(ChiSquare3Survival(3.0 * hi * hi)) << '\n';
    }
    std::vector<double> tail = all.beyond();
    std::sort(tail.begin(), tail.end());
    for (size_t i = 0; i < tail.size(); ++i) {
      os << Num(tail[i]) << ',' << Num(tail[i]) << ",1,"
         << Num(static_cast<double>(tail.size() - 1 - i) / f.tracked_ticks) << ','
         << Num(ChiSquare3Survival(3.0 * tail[i] * tail[i])) << '\n';
    }
    WriteFile(out, "error_over_sigma.csv", os.str());
  }
  // The floor: where she was when the watchers were wrong. The cells' bins
  // are 0.1 wide: their threshold is k rounded up to one (exact counts).
  const double k_map = std::ceil(f.k / ErrorRatioHistogram::kCellBin - 1e-9) * ErrorRatioHistogram::kCellBin;
  nlohmann::json worst_cell = nullptr;
  {
    std::ostringstream os;
    os << "x_m,y_m,ticks,ticks_over_k_map,share_over_k_map,r_p99\n";
    double worst_share = -1.0;
    for (int c = 0; c < grid.nx * grid.ny; ++c) {
      const long n = all.CellTicks(c);
      if (n == 0) continue;
      const Eigen::Vector2d p = grid.Centre(c);
      const long over = all.CellAbove(c, k_map);
      const double share = static_cast<double>(over) / n;
      os << Num(p.x(), "%.2f") << ',' << Num(p.y(), "%.2f") << ',' << n << ',' << over << ',' << Num(share) << ','
         << Num(all.CellQuantile(c, 0.99), "%.2f") << '\n';
      if (over > 0 && share > worst_share) {
        worst_share = share;
        worst_cell = {{"x_m", p.x()}, {"y_m", p.y()}, {"ticks", n}, {"ticks_over_k_map", over}, {"share_over_k_map", share}};
      }
    }
    WriteFile(out, "floor_map.csv", os.str());
    runner::CoverageRequest req;
    const runner::CoverageModel model(config, req);  // the stations' outlines
    const fs::path part = out / "floor_map.part.png";
    DrawFloorMap(all, k_map, model.footprints(), part);
    fs::rename(part, out / "floor_map.png", ec);
    if (ec) throw std::runtime_error("cannot rename '" + part.string() + "': " + ec.message());
  }

  nlohmann::json j;
  j["format"] = "safecell.calibration";
  j["version"] = 1;
  j["scenario"] = spec.scenario;
  j["sets"] = spec.sets;
  j["cell_fingerprint"] = config.perception_fingerprint;
  j["walks"] = f.walks;
  j["seed"] = spec.seed;
  j["ratio"] = "r = |p_est - p_true| / sqrt(trace P): the 3-D error over the 3-D RMS the estimate's covariance claims, "
               "per tracked tick and person (Z_d = k sqrt(trace P))";
  j["counted"] = "the ticks within her script's time (a random walk's ends when she reaches its exit): her stand "
                 "there for the rest of the run is one spot, left out";
  j["tracked_ticks"] = f.tracked_ticks;
  j["untracked_ticks"] = all.untracked();
  j["target_exceedance"] = spec.target;
  j["z_d"] = "max(z_d_floor_m, k sqrt(trace P))";
  j["z_d_floor_m"] = f.z_d_floor;
  j["k"] = f.k;
  j["k_method"] = "the 95 % upper bound over walks (bootstrap, " + std::to_string(kBootstrapResamples) +
                  " resamples of the walks) of the least k with at most target_exceedance of tracked ticks over "
                  "Z_d; never under k_point";
  j["k_point"] = f.k_point;
  j["ticks_over_k_point"] = f.ticks_over_k_point;
  j["k_sigma_only"] = f.k_sigma_only;
  j["ticks_over_k"] = f.ticks_over_k;
  j["walks_over_k"] = f.walks_over_k;
  j["gaussian_exceedance_at_k"] = f.gaussian_exceedance_at_k;
  j["declared_k"] = f.declared_k;
  j["exceedance_at_declared_k"] = f.exceedance_at_declared;
  j["exceedance_at_declared_k_sigma_only"] = f.exceedance_at_declared_sigma_only;
  j["quantiles"] = {{"0.5", f.median}, {"0.99", f.q99}, {"0.999", f.q999}, {"0.9999", f.q9999}, {"max", f.max}};
  j["exceedance"] = nlohmann::json::object();             // the share with |e| > max(floor, k sigma)
  j["exceedance_sigma_only"] = nlohmann::json::object();  // the share with |e| > k sigma
  for (double kk : {1.0, 2.0, 3.0, 4.0, 5.0}) {
    j["exceedance"][Num(kk, "%.0f")] = static_cast<double>(all.AboveFloor(kk)) / f.tracked_ticks;
    j["exceedance_sigma_only"][Num(kk, "%.0f")] = static_cast<double>(all.Above(kk)) / f.tracked_ticks;
  }
  j["floor"] = {{"cell_m", grid.cell}, {"k_map", k_map}, {"worst_cell", worst_cell}};
  {
    const std::time_t now = std::time(nullptr);
    char when[32];
    std::strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    j["date"] = when;
  }
  WriteFile(out, "calibration.json", j.dump(2) + "\n");
  f.written = {"calibration.json", "error_over_sigma.csv", "floor_map.csv", "floor_map.png", "walks/"};
  return f;
}

}  // namespace safecell::sweep
