// The safety report (validation/report.h) on a synthetic run folder
// (report_synthetic_run.h): the page's content, that it is self-contained,
// that every image is a PNG worth looking at, that unknown values are gaps
// (never zeros), and what a browser shows (headless Chromium); and the
// SHA-256 it names the scenario by. (Incomplete folders, the errors, the
// command line and a real run: report_folders_test.cc.)
#include "validation/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_util.h"
#include "tests/validation/report_synthetic_run.h"
#include "validation/sha256.h"

namespace safecell::validation {
namespace {

using namespace report_testing;  // the synthetic run folder (report_synthetic_run.h)

namespace fs = std::filesystem;

// ---- reading the page back ----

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

}  // namespace
}  // namespace safecell::validation
