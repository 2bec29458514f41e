#pragma once
// The report tests' synthetic run folder (scenario.resolved.yaml,
// summary.json, timeseries.csv, events.csv, worst_clearance.png), the
// scratch folder it lives in (one for the process, removed at its exit), and
// the readers of a written page shared by report_test.cc and
// report_folders_test.cc: the sources of its images and a shell command's
// exit status.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "validation/sha256.h"

namespace safecell::validation::report_testing {

namespace fs = std::filesystem;

// ---- a synthetic run folder ----

inline constexpr const char* kScenarioYaml = "scenario: synthetic\nseed: 11\nduration: 20.0\n";
inline constexpr double kWorstT = 12.0;  // s, the worst clearance in the fixture

// 20 s at 50 ms: the load travels along x, the operator walks across its
// path; the leader scales at 5-8 s and avoids (impedance) at 11-14 s. Unknown
// (empty) fields: the operator estimate before 0.5 s, the clearance at
// 15-16 s, clr_wo3 always, the load's clearance before 4 s. No v_h_toward
// column at all. One outlier: v_r_toward = 500 m/s at t = 9 s.
inline std::string Timeseries() {
  std::ostringstream s;
  s << "t,state,s_n,s_r,ds,ds_dot,ds_ddot,f,d,d_dot,d_ddot,p_r_x,p_r_y,p_r_z,p_n_x,p_n_y,p_n_z,p_o_x,p_o_y,p_o_z,"
       "task_error,observer_error,f_min,p_o_true_x,p_o_true_y,p_o_true_z,operator_valid,"
       "clr_human,clr_pair_a,clr_pair_b,clr_wo1,clr_wo2,clr_wo3,clr_load,clr_station,ssm_sp,ssm_margin,v_r_toward\n";
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.05 * k;
    const char* state = ((t >= 5.0 && t < 8.0) || (t >= 14.0 && t < 16.0)) ? "scaling" : (t >= 11.0 && t < 14.0) ? "impedance" : "nominal";
    const double ds = t < 5.0 ? 0.0 : -0.3 * std::sin(0.2 * (t - 5.0));
    const double px = -4.0 + 0.4 * t, py = 0.3 * std::exp(-0.5 * (t - 12.5) * (t - 12.5));
    const double ox = 1.0 + 0.05 * t, oy = 4.0 - 0.35 * t;
    const double d = std::hypot(px - ox, py - oy);
    const double clr = std::max(0.04, d - 1.1 + 0.02 * std::sin(3.0 * t));
    const bool valid = t >= 0.5, clr_known = !(t >= 15.0 && t < 16.0);
    const double sp = 0.5 + 0.1 * std::cos(t);
    auto v = [&](double x, bool known = true) {
      if (!known) return std::string();
      char b[32];
      std::snprintf(b, sizeof(b), "%.6g", x);
      return std::string(b);
    };
    s << v(t) << ',' << state << ',' << v(t) << ',' << v(t + ds) << ',' << v(ds) << ',' << v(-0.06 * std::cos(0.2 * t))
      << ',' << v(0.01 * std::sin(t)) << ',' << v(valid ? 3.5 + 0.8 * (d - 2.0) : 1415.0) << ','
      << v(valid ? d : 1415.0) << ',' << v(-0.3 + 0.05 * t) << ',' << v(0.1 * std::sin(t)) << ',' << v(px) << ','
      << v(py) << ",1.1," << v(-4.0 + 0.4 * t) << ",0,1.1," << v(valid ? ox + 0.02 : 0.0) << ','
      << v(valid ? oy - 0.03 : 0.0) << ",1.31," << v(1e-4 + 0.1 * std::exp(-t)) << ','
      << v(1e-5 + 0.3 * std::exp(-0.5 * t)) << ",3.5," << v(ox) << ',' << v(oy) << ",1.31," << (valid ? 1 : 0) << ','
      << v(clr, clr_known) << ',' << (clr_known ? "wo1/forearm" : "") << ',' << (clr_known ? "chest" : "") << ','
      << v(clr, clr_known) << ',' << v(clr + 0.4, clr_known) << ",," << v(clr + 0.2, clr_known && t >= 4.0) << ','
      << v(1.5 + 0.05 * t) << ',' << v(sp) << ',' << v(clr - sp, clr_known) << ','
      << v(k == 180 ? 500.0 : 0.4 * std::sin(0.5 * t)) << '\n';  // one absurd speed at t = 9 s
  }
  return s.str();
}

inline constexpr const char* kEvents =
    "t,kind,detail\n"
    "0.000,operator_lost,\"no valid operator estimate: braking to a stop on the path\"\n"
    // A carried load on its own station, before the contact that matters: not the one the account leads with.
    "1.000,contact_load-station,\"load1 <-> ps1: depth 2.0 mm at (-3.0, 1.7, 0.8); planned: the carry's own support\"\n"
    "5.000,transition,\"nominal->scaling: nominal step gives f = 3.4 <= f_min = 3.500\"\n"
    "11.000,transition,\"scaling->impedance: scaling infeasible\"\n"
    "11.500,ssm_violation,\"wo1/forearm and chest: margin -0.21 m, S_p 0.55 m\"\n"
    "11.800,belief_vs_truth,\"estimate 0.31 m from the truth (Z_d 0.10 m), d = 1.9 m\"\n"
    "12.000,contact_robot-human,\"wo1/forearm, chest, depth 0.002 m, at (0.6, 0.1, 1.2)\"\n"
    "15.000,clearance_unknown,\"FCL could not answer wo2/gripper, hand_r\"\n";

inline constexpr const char* kCriteria[][4] = {
    // name, threshold, value, pass
    {"no robot-human or load-human contact", "0 contacts", "1 contact", "false"},
    {"minimum clearance to the operator", ">= 0.100 m", "0.040 m", "false"},
    {"no SSM violation", "0 violations", "3 violations (0.45 s)", "false"},
    {"f >= f_min while scaling", "undershoot <= 1e-6", "4.4e-16", "true"},
    {"perception error within Z_d", "<= 0.10 m", "not measured", "null"},
};

inline std::string SummaryJson(const std::string& scenario_sha) {
  std::ostringstream c;
  for (size_t i = 0; i < std::size(kCriteria); ++i) {
    c << (i ? ",\n" : "") << "    {\"name\": \"" << kCriteria[i][0] << "\", \"threshold\": \"" << kCriteria[i][1]
      << "\", \"value\": \"" << kCriteria[i][2] << "\", \"pass\": " << kCriteria[i][3] << "}";
  }
  return R"({
  "scenario": "synthetic", "seed": 11, "duration_s": 20.0,
  "program": {"name": "safecell", "version": "0.1.0", "git": null},
  "scenario_file": "/scenarios/synthetic.yaml", "scenario_sha256": ")" + scenario_sha + R"(",
  "phases": [{"state": "scaling", "t_start": 5.0, "t_end": 8.0}, {"state": "impedance", "t_start": 11.0, "t_end": 14.0},
             {"state": "scaling", "t_start": 14.0, "t_end": 16.0}],
  "f_min": 3.5, "f_min_observed_scaling": 3.5, "worst_scaling_undershoot": 4.4e-16,
  "task_completed": false, "completion_time_s": -1, "nominal_completion_time_s": 18.0,
  "task_error_final": 1.2e-4, "observer_error_final": 3e-5,
  "contacts": {"robot-human": {"count": 1, "ticks": 14}, "load-human": {"count": 0, "ticks": 0}},
  "perception": {"mode": "watchers", "position_rmse_m": 0.025, "max_position_error_m": 0.31,
                 "watchers": {"wa1": {"time_blind_s": 2.3, "time_frozen_s": 0.0, "frames_dropped": 9,
                                          "frames_motion_blurred": 42, "subframes_per_blurred_frame": 2.5,
                                          "max_image_motion_px": 1.25}},
                 "link": {"sent": 400, "dropped": 12}, "id_swaps": 1},
  "cell": {"floor_size": [12.0, 10.0],
           "stations": [{"name": "ps1", "kind": "picking", "x": -4.0, "y": 0.0, "size": 0.7},
                        {"name": "ds", "kind": "depositing", "x": 4.0, "y": 0.0, "size": 0.7},
                        {"name": "bs1", "kind": "operator_base", "x": 1.0, "y": 4.0, "size": null},
                        {"name": "w1", "kind": "waypoint", "x": 0.0, "y": -1.0, "size": null}],
           "watchers": [{"name": "wa1", "x": -5.5, "y": 4.5, "z": 3.5}, {"name": "wa2", "x": 5.5, "y": -4.5, "z": 3.5}],
           "workers": ["wo1", "wo2", "wo3"]},
  "clearance": {"backend": "fcl", "min_human_m": 0.04, "min_human_t_s": 12.0, "min_human_pair": ["wo1/forearm", "chest"],
                "min_human_witness_robot": [0.75, 0.12, 1.2], "min_human_witness_human": [0.78, 0.16, 1.25],
                "per_robot": {"wo1": {"min_m": 0.04, "t_s": 12.0, "pair": ["wo1/forearm", "chest"]},
                              "wo2": {"min_m": 0.44, "t_s": 12.0, "pair": ["wo2/gripper", "hand_r"]}, "wo3": null},
                "load": null, "min_station_m": 0.21, "min_station_t_s": 4.0, "min_station_pair": ["wo2/agv_base", "ps1"],
                "unknown_ticks": 1000, "ticks_checked": 20001},
  "ssm": {"worst_margin_m": -0.46, "worst_t_s": 12.0, "worst_sp_m": 0.5, "violations": 3, "violation_time_s": 0.45,
          "params": {"human_speed_m_s": 1.6, "reaction_time_s": 0.1, "robot_deceleration_m_s2": 1.0,
                     "intrusion_c_m": 0.1, "z_d": "3 x the tracker's position std", "z_r_m": 0.001}},
  "belief_vs_truth": {"events": 1, "time_s": 0.2},
  "verdict": {"result": "FAIL", "criteria": [
)" + c.str() + R"(]},
  "ticks": 20001, "wall_time_s": 2.5, "real_time_factor": 8.0
}
)";
}

// A 640 x 480 stand-in for the renderer's worst-clearance image.
inline std::string WorstClearancePng() {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(235, 235, 235));
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      if ((x / 40 + y / 40) % 2) img.at<cv::Vec3b>(y, x) = cv::Vec3b(180, 180, 180);
      if (std::hypot(x - 320, y - 240) < 60) img.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, 220);
    }
  }
  std::vector<uchar> png;
  cv::imencode(".png", img, png);
  return std::string(png.begin(), png.end());
}

// A fresh folder under this process's scratch folder, which is removed when
// the process exits.
inline fs::path FreshDir(const std::string& name) {
  struct RemovedAtExit {
    fs::path path;
    ~RemovedAtExit() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const RemovedAtExit root{fs::temp_directory_path() / ("safecell_report_test_" + std::to_string(getpid()))};
  const fs::path dir = root.path / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

inline fs::path SyntheticRun(const std::string& name) {
  const fs::path dir = FreshDir(name);
  std::ofstream(dir / "scenario.resolved.yaml", std::ios::binary) << kScenarioYaml;
  std::ofstream(dir / "summary.json") << SummaryJson(Sha256Hex(kScenarioYaml));
  std::ofstream(dir / "timeseries.csv") << Timeseries();
  std::ofstream(dir / "events.csv") << kEvents;
  std::ofstream(dir / "worst_clearance.png", std::ios::binary) << WorstClearancePng();
  return dir;
}

// ---- reading the page back ----

// The src of every <img> (std::regex overflows its stack on megabytes of base64).
inline std::vector<std::string> ImageSources(const std::string& html) {
  std::vector<std::string> out;
  for (size_t at = html.find("<img"); at != std::string::npos; at = html.find("<img", at + 1)) {
    const size_t end = html.find('>', at);
    const size_t src = html.find("src=\"", at);
    if (src == std::string::npos || src > end) {
      out.emplace_back();
      continue;
    }
    out.push_back(html.substr(src + 5, html.find('"', src + 5) - (src + 5)));
  }
  return out;
}

inline int Sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace safecell::validation::report_testing
