// The safety report (validation/report.h) on a synthetic run folder: the
// page's content, that it is self-contained, that every image is a PNG worth
// looking at, that unknown values are gaps (never zeros), what a browser
// shows (headless Chromium), and the errors for a missing or incomplete run.
#include "validation/report.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "tests/test_util.h"
#include "validation/sha256.h"

namespace safecell::validation {
namespace {

namespace fs = std::filesystem;

// ---- a synthetic run folder ----

constexpr const char* kScenarioYaml = "scenario: synthetic\nseed: 11\nduration: 20.0\n";
constexpr double kWorstT = 12.0;  // s, the worst clearance in the fixture

// 20 s at 50 ms: the load travels along x, the operator walks across its
// path; the leader scales at 5-8 s and avoids (impedance) at 11-14 s. Unknown
// (empty) fields: the operator estimate before 0.5 s, the clearance at
// 15-16 s, clr_wo3 always, the load's clearance before 4 s. No v_h_toward
// column at all. One outlier: v_r_toward = 500 m/s at t = 9 s.
std::string Timeseries() {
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

constexpr const char* kEvents =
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

constexpr const char* kCriteria[][4] = {
    // name, threshold, value, pass
    {"no robot-human or load-human contact", "0 contacts", "1 contact", "false"},
    {"minimum clearance to the operator", ">= 0.100 m", "0.040 m", "false"},
    {"no SSM violation", "0 violations", "3 violations (0.45 s)", "false"},
    {"f >= f_min while scaling", "undershoot <= 1e-6", "4.4e-16", "true"},
    {"perception error within Z_d", "<= 0.10 m", "not measured", "null"},
};

std::string SummaryJson(const std::string& scenario_sha) {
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
std::string WorstClearancePng() {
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
fs::path FreshDir(const std::string& name) {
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

fs::path SyntheticRun(const std::string& name) {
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
std::vector<std::string> ImageSources(const std::string& html) {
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

size_t Occurrences(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Independent of the report's encoder.
std::string DecodeBase64(const std::string& in) {
  std::string out;
  int bits = 0, value = 0;
  for (const char c : in) {
    int d = -1;
    if (c >= 'A' && c <= 'Z') d = c - 'A';
    else if (c >= 'a' && c <= 'z') d = c - 'a' + 26;
    else if (c >= '0' && c <= '9') d = c - '0' + 52;
    else if (c == '+') d = 62;
    else if (c == '/') d = 63;
    else if (c == '=') break;
    else continue;
    value = (value << 6) | d;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((value >> bits) & 0xff);
    }
  }
  return out;
}

cv::Mat DecodePng(const std::string& bytes) {
  return cv::imdecode(std::vector<uchar>(bytes.begin(), bytes.end()), cv::IMREAD_COLOR);
}

// Share of pixels that are not (nearly) white: how much a chart draws.
double InkFraction(const cv::Mat& img) {
  long ink = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      ink += (p[0] < 230 || p[1] < 230 || p[2] < 230);
    }
  }
  return static_cast<double>(ink) / static_cast<double>(img.total());
}

// Share of strongly coloured pixels: the curves (axes, text and grid are
// grey; the phases' shading is pale). An empty gnuplot chart has ~1e-4.
double ColourFraction(const cv::Mat& img) {
  long n = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      n += std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 60;
    }
  }
  return static_cast<double>(n) / static_cast<double>(img.total());
}

int Sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// ---- the pieces ----

TEST(Sha256, KnownDigests) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // Two blocks (56 bytes of message push the length into a second block).
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

// ---- the page ----

class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(SyntheticRun("full"));
    ReportOptions o;
    o.keep_work_dir = true;  // the gnuplot data is checked below
    info_ = new ReportInfo(WriteReport(*dir_, o));
    html_ = new std::string(testing::ReadFile((*dir_ / "report.html").string()));
  }
  static void TearDownTestSuite() {
    fs::remove_all(info_->work_dir);
    delete dir_;
    delete info_;
    delete html_;
  }
  static fs::path* dir_;
  static ReportInfo* info_;
  static std::string* html_;
};
fs::path* ReportTest::dir_ = nullptr;
ReportInfo* ReportTest::info_ = nullptr;
std::string* ReportTest::html_ = nullptr;

// 9 plots (Figs. 6-10, clearance, SSM, operator, top view) + worst_clearance.png.
constexpr int kExpectedImages = 10;

TEST_F(ReportTest, WritesTheVerdictEveryCriterionAndTheStatement) {
  EXPECT_TRUE(fs::exists(*dir_ / "report.html"));
  EXPECT_FALSE(fs::exists(*dir_ / "report.html.part"));
  EXPECT_EQ(info_->verdict, "FAIL");
  const std::string& h = *html_;
  EXPECT_NE(h.find("VERDICT: FAIL"), std::string::npos);
  EXPECT_NE(h.find("class=\"verdict fail\""), std::string::npos);
  for (const auto& c : kCriteria) {
    for (int i = 0; i < 3; ++i) {
      std::string text = c[i];
      text = std::regex_replace(std::regex_replace(text, std::regex("<"), "&lt;"), std::regex(">"), "&gt;");
      EXPECT_NE(h.find(text), std::string::npos) << text;
    }
  }
  // The criterion with pass = null is n.a., never PASS.
  EXPECT_NE(h.find("not measured</td><td class=\"result na\">n.a.</td>"), std::string::npos);
  EXPECT_NE(h.find("The watchers are simulated cameras, not safety-rated sensors. These figures validate a design in "
                   "simulation; they do not certify an installation."),
            std::string::npos);
  // Provenance and the plain-language account.
  EXPECT_NE(h.find(Sha256Hex(kScenarioYaml) + "  (matches scenario.resolved.yaml"), std::string::npos);
  EXPECT_NE(h.find("safecell 0.1.0, git commit not recorded"), std::string::npos);
  EXPECT_NE(h.find("First contact with a person</strong>: robot-human at t = 12.00 s"), std::string::npos);
  EXPECT_NE(h.find("0.040 m at t = 12.00 s, between wo1/forearm and chest"), std::string::npos);
  EXPECT_NE(h.find("Worst SSM margin</strong>: -0.460 m at t = 12.00 s"), std::string::npos);
  EXPECT_NE(h.find("unknown on 1000</strong> of 20001 ticks"), std::string::npos);
  EXPECT_NE(h.find("Task NOT completed"), std::string::npos);
  // The watchers' faults, the link and the identity switches are in the report.
  EXPECT_NE(h.find("wa1: blind 2.30 s, frozen 0.00 s, 9 frames dropped"), std::string::npos);
  EXPECT_NE(h.find("Frames blurred by motion over the exposure</th><td>wa1: 42 frames (2.5 sub-frames each, up to 1.2 px)"),
            std::string::npos);
  EXPECT_NE(h.find("lost</th><td>12 of 400"), std::string::npos);
  EXPECT_NE(h.find("Identity switches (persons in one vest)</th><td>1"), std::string::npos);
}

TEST_F(ReportTest, SaysNotRecordedForWhatTheFolderLacks) {
  const std::string& h = *html_;
  EXPECT_NE(h.find("v_h_toward (no such column in timeseries.csv)"), std::string::npos);
  EXPECT_NE(h.find("clr_wo3 (every value unknown)"), std::string::npos);
  EXPECT_NE(h.find("Run date</th><td class=\"nr\">not recorded"), std::string::npos);
  EXPECT_NE(h.find("Worst clearance, load to operator</th><td class=\"nr\">not recorded"), std::string::npos);
}

TEST_F(ReportTest, AnOutlierIsNotedNotAllowedToFlattenThePanel) {
  const std::string& h = *html_;
  EXPECT_NE(h.find("the y axis of \"speed toward [m/s]\" covers the central values; off the chart: max 500 at "
                   "t = 9 s."),
            std::string::npos);
  EXPECT_EQ(Occurrences(h, "off the chart"), 1u);  // no other panel clipped
  // The speed panel (the SSM figure's third) spans the +-0.4 m/s of the other values, not 500.
  const std::string gp = testing::ReadFile((info_->work_dir / "ssm.gp").string());
  size_t at = 0;
  for (int panel = 0; panel < 3; ++panel) at = gp.find("set yrange [", at) + 12;
  double lo = 0.0, hi = 0.0;
  ASSERT_EQ(std::sscanf(gp.c_str() + at, "%lf:%lf", &lo, &hi), 2) << gp;
  EXPECT_LE(lo, -0.4);
  EXPECT_GE(hi, 0.4);
  EXPECT_GT(lo, -1.0);
  EXPECT_LT(hi, 1.0);
}

TEST_F(ReportTest, IsSelfContained) {
  const std::string& h = *html_;
  EXPECT_EQ(h.find("src=\"http"), std::string::npos);
  EXPECT_EQ(h.find("href=\"http"), std::string::npos);
  EXPECT_EQ(h.find("file://"), std::string::npos);
  EXPECT_EQ(h.find("url("), std::string::npos);
  EXPECT_EQ(h.find("<link"), std::string::npos);
  EXPECT_EQ(h.find("<script src"), std::string::npos);
}

TEST_F(ReportTest, EveryImageIsAnEmbeddedPngWorthLookingAt) {
  const auto sources = ImageSources(*html_);
  ASSERT_EQ(static_cast<int>(sources.size()), kExpectedImages);
  EXPECT_EQ(info_->images, kExpectedImages);
  const std::string prefix = "data:image/png;base64,";
  for (size_t i = 0; i < sources.size(); ++i) {
    ASSERT_EQ(sources[i].rfind(prefix, 0), 0u) << "image " << i;
    const std::string png = DecodeBase64(sources[i].substr(prefix.size()));
    EXPECT_EQ(png.compare(0, 8, "\x89PNG\r\n\x1a\n"), 0) << "image " << i;
    EXPECT_GT(png.size(), 10000u) << "image " << i;
    const cv::Mat img = DecodePng(png);
    ASSERT_FALSE(img.empty()) << "image " << i;
    EXPECT_GE(img.cols, 600) << "image " << i;
    EXPECT_GE(img.rows, 400) << "image " << i;
    // A chart with curves, not an empty frame: an empty gnuplot chart with
    // axes, title and key has about 1 % ink and 0.01 % colour.
    EXPECT_GT(InkFraction(img), 0.012) << "image " << i;
    EXPECT_GT(ColourFraction(img), 0.001) << "image " << i;
  }
}

TEST_F(ReportTest, UnknownValuesAreGapsNotZeros) {
  // clr_human is empty (unknown) at 15-16 s: in gnuplot's data it is NaN.
  std::ifstream in(info_->work_dir / "clearance.dat");
  ASSERT_TRUE(in) << info_->work_dir;
  int nan_rows = 0, rows = 0;
  for (std::string line; std::getline(in, line); ++rows) {
    std::istringstream ls(line);
    std::string t, clr;
    ls >> t >> clr;
    const double tv = std::stod(t);
    if (tv >= 15.0 && tv < 15.999) {
      EXPECT_EQ(clr, "NaN") << "t = " << t;
      ++nan_rows;
    } else {
      EXPECT_NE(clr, "NaN") << "t = " << t;
    }
  }
  EXPECT_EQ(rows, 401);
  EXPECT_EQ(nan_rows, 20);
  // Before the first operator estimate (operator_valid = 0) the controller's d is a placeholder: a gap too.
  std::ifstream fig9(info_->work_dir / "fig9.dat");
  std::string first;
  std::getline(fig9, first);
  EXPECT_EQ(first.substr(first.find(' ') + 1, 3), "NaN") << first;
}

// ---- as a person sees it ----

TEST_F(ReportTest, ChromiumRendersThePageAndEveryImage) {
  const std::string chromium = "/usr/bin/chromium";
  if (access(chromium.c_str(), X_OK) != 0) GTEST_SKIP() << "safecell-skip: chromium is not installed (tools/setup.sh installs it)";
  const fs::path work = FreshDir("chromium");
  const std::string flags = " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                            "--disable-background-networking --disable-component-update --disable-sync "
                            "--user-data-dir=";
  const fs::path report = fs::absolute(*dir_ / "report.html");
  const fs::path shot = work / "screenshot.png", dom = work / "dom.html";
  ASSERT_EQ(Sh(chromium + flags + (work / "profile1").string() + " --screenshot=" + shot.string() +
               " --window-size=1280,6000 file://" + report.string() + " > " + (work / "shot.log").string() + " 2>&1"),
            0)
      << testing::ReadFile((work / "shot.log").string());
  ASSERT_EQ(Sh(chromium + flags + (work / "profile2").string() + " --virtual-time-budget=5000 --dump-dom file://" +
               report.string() + " > " + dom.string() + " 2> " + (work / "dom.log").string()),
            0)
      << testing::ReadFile((work / "dom.log").string());

  // The screenshot: not blank, and the red FAIL banner near the top.
  const cv::Mat img = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << shot;
  EXPECT_EQ(img.cols, 1280);
  EXPECT_GT(InkFraction(img), 0.05);
  long red = 0;
  for (int y = 0; y < std::min(img.rows, 1200); ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);  // BGR
      red += p[2] > 170 && p[1] < 60 && p[0] < 70;
    }
  }
  EXPECT_GT(red, 20000) << "no red verdict banner in the top 1200 px of the screenshot";

  // Every image rendered: the page's own check, run by the browser after load.
  const std::string d = testing::ReadFile(dom.string());
  EXPECT_NE(d.find("data-images=\"" + std::to_string(kExpectedImages) + "\" data-broken=\"0\""), std::string::npos)
      << d.substr(d.size() > 2000 ? d.size() - 2000 : 0);
  EXPECT_EQ(d.find("data-rendered=\"no\""), std::string::npos);
  EXPECT_EQ(Occurrences(d, "data-rendered=\"yes\""), static_cast<size_t>(kExpectedImages));

  // The check can fail: the same page with one image's data cut short.
  std::string broken = *html_;
  const size_t at = broken.find("data:image/png;base64,") + 22;
  broken.replace(at, 4000, "AAAA");
  const fs::path bad = work / "broken.html";
  std::ofstream(bad) << broken;
  ASSERT_EQ(Sh(chromium + flags + (work / "profile3").string() + " --virtual-time-budget=5000 --dump-dom file://" +
               bad.string() + " > " + dom.string() + " 2> " + (work / "dom.log").string()),
            0);
  const std::string d2 = testing::ReadFile(dom.string());
  EXPECT_NE(d2.find("data-images=\"" + std::to_string(kExpectedImages) + "\" data-broken=\"1\""), std::string::npos);
  EXPECT_EQ(Occurrences(d2, "data-rendered=\"no\""), 1u);
  fs::remove_all(work);
}

// ---- incomplete folders and errors ----

TEST(Report, AnEmptySummaryStillGivesAPageThatSaysNotRecorded) {
  const fs::path dir = FreshDir("empty_summary");
  std::ofstream(dir / "summary.json") << "{}\n";
  const ReportInfo info = WriteReport(dir);
  const std::string h = testing::ReadFile((dir / "report.html").string());
  EXPECT_EQ(info.verdict, "not recorded");
  EXPECT_NE(h.find("NO VERDICT RECORDED"), std::string::npos);
  EXPECT_EQ(h.find("VERDICT: PASS"), std::string::npos);
  EXPECT_NE(h.find("Not recorded: the run folder has no worst_clearance.png."), std::string::npos);
  EXPECT_NE(h.find("timeseries.csv (no plots over time)"), std::string::npos);
  EXPECT_EQ(info.images, 0);
}

TEST(Report, TimeseriesWithoutTheValidationColumnsDrawsThePapersFigures) {
  // A run made before the validation stage: no clr_*, ssm_* columns, no cell.
  const fs::path dir = SyntheticRun("old_run");
  std::ofstream(dir / "summary.json") << R"({"scenario": "old", "phases": [], "f_min": 3.5})";
  std::string ts = testing::ReadFile((dir / "timeseries.csv").string());
  std::ostringstream cut;
  std::istringstream in(ts);
  for (std::string line; std::getline(in, line);) {
    const auto fields = SplitCsvLine(line);
    for (size_t i = 0; i < 27; ++i) cut << (i ? "," : "") << fields[i];  // up to operator_valid
    cut << '\n';
  }
  std::ofstream(dir / "timeseries.csv") << cut.str();
  fs::remove(dir / "worst_clearance.png");
  const ReportInfo info = WriteReport(dir);
  const std::string h = testing::ReadFile((dir / "report.html").string());
  // Figs. 6-10, the operator and the top view (paths only); no clearance, no SSM.
  EXPECT_EQ(info.images, 7);
  EXPECT_NE(h.find("clr_human (no such column in timeseries.csv)"), std::string::npos);
  EXPECT_NE(h.find("Not drawn: nothing it needs is recorded."), std::string::npos);
}

TEST(Report, AMissingRunFolderIsAClearError) {
  const fs::path dir = fs::temp_directory_path() / "safecell_report_test_no_such_folder";
  fs::remove_all(dir);
  try {
    WriteReport(dir);
    FAIL() << "no error";
  } catch (const ReportInputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("safecell run"), std::string::npos) << e.what();
  }
}

TEST(Report, AFolderWithoutSummaryIsAClearError) {
  const fs::path dir = FreshDir("no_summary");
  std::ofstream(dir / "timeseries.csv.part") << "t\n";
  try {
    WriteReport(dir);
    FAIL() << "no error";
  } catch (const ReportInputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find((dir / "summary.json").string() + " is missing"), std::string::npos) << m;
    EXPECT_NE(m.find("interrupted"), std::string::npos) << m;
    EXPECT_NE(m.find("(re)run the scenario"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  std::ofstream(dir / "summary.json") << "{\"scenario\": ";  // cut short
  EXPECT_THROW(WriteReport(dir), ReportInputError);
}

TEST(Report, MissingGnuplotNamesThePackage) {
  const fs::path dir = SyntheticRun("no_gnuplot");
  ReportOptions o;
  o.gnuplot = "/nonexistent/gnuplot";
  try {
    WriteReport(dir, o);
    FAIL() << "no error";
  } catch (const GnuplotError& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot-nox"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  EXPECT_FALSE(fs::exists(dir / "report.html.part"));
}

TEST(Report, CommandLine) {
  const fs::path dir = SyntheticRun("cli");
  const fs::path log = dir.parent_path() / "cli.log";
  const std::string bin = SAFECELL_BINARY;
  EXPECT_EQ(Sh(bin + " report " + dir.string() + " > " + log.string() + " 2>&1"), 0) << testing::ReadFile(log.string());
  EXPECT_NE(testing::ReadFile(log.string()).find("verdict FAIL"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "report.html"));

  const fs::path none = dir.parent_path() / "cli_none";
  fs::create_directories(none);
  EXPECT_EQ(Sh(bin + " report " + none.string() + " > " + log.string() + " 2>&1"), 2);
  const std::string out = testing::ReadFile(log.string());
  EXPECT_NE(out.find((none / "summary.json").string()), std::string::npos) << out;
  EXPECT_EQ(Sh(bin + " report > " + log.string() + " 2>&1"), 2);
  EXPECT_EQ(Sh(bin + " report /no/such/run > " + log.string() + " 2>&1"), 2);
  EXPECT_NE(testing::ReadFile(log.string()).find("/no/such/run"), std::string::npos);
}

// The real thing: a short run of the paper scenario with --report, read
// back without a field of the wrong type (the contract with the runner).
TEST(Report, RunWithReportWritesTheReportOfARealRun) {
  const fs::path dir = FreshDir("real_run");
  const fs::path log = dir.parent_path() / "real_run.log";
  ASSERT_EQ(Sh(std::string(SAFECELL_BINARY) + " run " + testing::SourcePath("scenarios/paper.yaml") + " --out " +
               dir.string() + " --duration 1.5 --perception ideal --report > " + log.string() + " 2>&1"),
            0)
      << testing::ReadFile(log.string());
  EXPECT_NE(testing::ReadFile(log.string()).find("wrote " + (dir / "report.html").string()), std::string::npos);
  const std::string h = testing::ReadFile((dir / "report.html").string());
  EXPECT_NE(h.find("VERDICT: "), std::string::npos);
  EXPECT_EQ(h.find("(shown as not recorded)"), std::string::npos) << "summary.json has a field of an unexpected type";
  const SummaryRecord s = ParseSummary(testing::ReadFile((dir / "summary.json").string()), "summary.json");
  EXPECT_TRUE(s.problems.empty()) << s.problems.front();
  EXPECT_GE(ImageSources(h).size(), 9u);
  // Every field the report reads is found under the name the runner writes
  // (a renamed key would be "not recorded" here, not a wrong type).
  EXPECT_TRUE(s.scenario && s.scenario_sha256 && s.program_version && s.seed && s.duration_s && s.ticks);
  EXPECT_TRUE(s.f_min && s.task_completed && s.completion_time_s && s.nominal_completion_time_s);
  ASSERT_TRUE(s.contacts.has_value());
  for (const char* kind : {"robot-human", "load-human", "robot-station", "human-station", "load-station"}) {
    ASSERT_TRUE(s.contacts->count(kind)) << kind;
    EXPECT_TRUE(s.contacts->at(kind).count && s.contacts->at(kind).ticks) << kind;
  }
  EXPECT_TRUE(s.contacts->at("robot-human").critical && s.contacts->at("robot-human").standing);
  EXPECT_TRUE(s.contacts->at("robot-station").unplanned);
  EXPECT_TRUE(s.perception.mode);
  EXPECT_TRUE(s.clearance.recorded && s.clearance.backend && s.clearance.human.min_m && s.clearance.unknown_ticks &&
              s.clearance.ticks_checked);
  EXPECT_FALSE(s.clearance.per_robot.empty());
  EXPECT_TRUE(s.ssm.recorded && s.ssm.violations && s.ssm.violation_time_s);
  EXPECT_FALSE(s.ssm.params.empty());
  EXPECT_TRUE(s.belief_vs_truth.recorded && s.belief_vs_truth.events);
  EXPECT_TRUE(s.verdict.recorded && s.verdict.result);
  EXPECT_GE(s.verdict.criteria.size(), 10u);
  bool reported_row = false;
  for (const auto& c : s.verdict.criteria) reported_row = reported_row || !c.judged;
  EXPECT_TRUE(reported_row) << "\"judged\": false rows are read";
  EXPECT_TRUE(s.cell.recorded);
  EXPECT_NE(h.find("td class=\"result reported\""), std::string::npos) << "a reported row is shown as such";
}

}  // namespace
}  // namespace safecell::validation
