// The watchers' declared faults and the perception link (issue: watchers
// that behave like real cameras): each fault appears in events.csv at its
// declared time, the images show it (no detection while dark, the same
// detection while frozen), and the perception summary counts it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "runner/run.h"
#include "scenario/scenario.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

using testing::Event;
using testing::ReadEvents;

// 3 sigma of a binomial count.
void ExpectBinomial(long count, long n, double p, const std::string& what) {
  const double mean = n * p, sd = std::sqrt(n * p * (1.0 - p));
  EXPECT_NEAR(static_cast<double>(count), mean, 3.0 * sd) << what << ": " << count << " of " << n;
}

TEST(CameraFaults, EachFaultIsLoggedAtItsTimeSeenInTheImagesAndCounted) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  // wa1: dark, then frozen on its black image (a freeze repeats the last image, which was black).
  c.watchers.at(0).faults = {{"dark", 5.0, 7.0}, {"freeze", 7.0, 8.0}};
  c.watchers.at(0).drop_probability = 0.1;
  c.watchers.at(1).faults = {{"freeze", 9.0, 11.0}};
  c.perception.link_jitter = 0.02;
  c.perception.link_drop_probability = 0.1;
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_faults_test_" + std::to_string(getpid()))).string();
  opt.duration = 13.0;
  opt.perception = safecell::scenario::PerceptionMode::kWatchers;
  RunScenario(c, opt);
  const auto events = ReadEvents(opt.out_dir + "/events.csv");
  const auto j = nlohmann::json::parse(testing::ReadFile(opt.out_dir + "/summary.json"))["perception"];
  const double frame = 1.0 / 30.0;

  // Onsets and ends at their declared times (the first frame at or after them).
  auto at = [&](const std::string& kind, const std::string& detail) {
    for (const Event& e : events)
      if (e.kind == kind && e.detail.find(detail) != std::string::npos) return e.t;
    return -1.0;
  };
  EXPECT_NEAR(at("watcher_fault", "wa1: dark"), 5.0, frame);
  EXPECT_GE(at("watcher_fault", "wa1: dark"), 5.0 - 1e-9);
  EXPECT_NEAR(at("watcher_fault_end", "wa1: dark"), 7.0, frame);
  EXPECT_NEAR(at("watcher_fault", "wa1: frozen"), 7.0, frame);
  EXPECT_NEAR(at("watcher_fault_end", "wa1: frozen"), 8.0, frame);
  EXPECT_NEAR(at("watcher_fault", "wa2: frozen"), 9.0, frame);
  EXPECT_NEAR(at("watcher_fault_end", "wa2: frozen"), 11.0, frame);

  // The counts: events and summary agree, and the draws are the declared probabilities.
  long dropped_events = 0, link_events = 0;
  for (const Event& e : events) {
    dropped_events += e.kind == "frame_dropped";
    link_events += e.kind == "estimate_dropped";
  }
  const auto& wa1 = j["watchers"]["wa1"];
  const auto& wa2 = j["watchers"]["wa2"];
  const long frames = j["frames"]["wa1"].get<long>();
  EXPECT_EQ(wa1["frames_dropped"].get<long>(), dropped_events);
  ExpectBinomial(dropped_events, frames, 0.1, "frames dropped");
  // The dark window's 60 frames are dark or dropped.
  EXPECT_NEAR(wa1["frames_dark"].get<long>(), 60 - 0.1 * 60, 3.0 * std::sqrt(60 * 0.09));
  EXPECT_LE(wa1["frames_dark"].get<long>(), 60);
  EXPECT_NEAR(wa1["time_blind_s"].get<double>(),
              (wa1["frames_dark"].get<long>() + wa1["frames_dropped"].get<long>()) * frame, 1e-9);
  EXPECT_EQ(wa2["frames_frozen"].get<long>(), 60);
  EXPECT_NEAR(wa2["time_frozen_s"].get<double>(), 2.0, 1e-9);
  EXPECT_EQ(wa2["frames_dropped"].get<long>(), 0);
  EXPECT_EQ(j["link"]["dropped"].get<long>(), link_events);
  ExpectBinomial(link_events, j["link"]["sent"].get<long>(), 0.1, "estimates lost");

  // The images: no detection on any row of the dark window (after its
  // first frame), one frozen detection through the freeze.
  const testing::Csv ts = testing::ReadCsv(opt.out_dir + "/timeseries.csv");
  const auto& t = ts["t"];
  const auto& det1 = ts["det_wa1"];
  const auto& area2 = ts["vest_px_wa2"];
  double frozen_area = -1.0;
  int dark_rows = 0, frozen_rows = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    if (t[k] >= 5.0 + frame && t[k] < 8.0) {  // dark, then the black image frozen
      EXPECT_EQ(det1[k], 0.0) << t[k];
      ++dark_rows;
    }
    if (t[k] >= 9.0 + frame && t[k] < 11.0) {
      if (frozen_area < 0.0) frozen_area = area2[k];
      EXPECT_EQ(area2[k], frozen_area) << t[k];
      ++frozen_rows;
    }
  }
  EXPECT_GT(dark_rows, 150);
  EXPECT_GT(frozen_rows, 150);
  EXPECT_GT(frozen_area, 0.0);
  fs::remove_all(opt.out_dir);
}

}  // namespace
}  // namespace safecell::runner
