// Determinism: one scenario and one seed give byte-identical outputs; another
// seed changes what each seeded stream draws (the agents' priors, the
// network's drops, the watchers' image noise).
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "runner/run.h"
#include "scenario/scenario.h"
#include "tests/test_util.h"

namespace safecell {
namespace {

namespace fs = std::filesystem;

// The paper cell for 12 s with every seeded stream on: priors, 10 % drops
// on a 3-tick network, the watchers' read and shot noise.
scenario::ScenarioConfig Noisy() {
  return scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"),
                                {{"duration", "12.0"},
                                 {"network.drop_probability", "0.1"},
                                 {"network.delay_ticks", "3"},
                                 {"perception.mode", "watchers"}});
}

fs::path RunWithSeed(const scenario::ScenarioConfig& c, std::uint64_t seed, const std::string& tag) {
  runner::RunOptions opt;
  opt.seed = seed;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_determinism_" + tag + "_" + std::to_string(getpid()))).string();
  runner::RunScenario(c, opt);
  return opt.out_dir;
}

nlohmann::json Summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

// summary.json without what the clock writes (and, with `searches`, without
// how each watcher searched its images).
std::string SummaryWithoutClock(const fs::path& dir, bool searches = true) {
  nlohmann::json j = Summary(dir);
  for (const char* k : {"wall_time_s", "real_time_factor", "date"}) j.erase(k);
  if (!searches) {
    for (auto& [name, w] : j["perception"]["watchers"].items()) {
      w.erase("frames_searched_whole");
      w.erase("frames_searched_predicted");
    }
  }
  return j.dump(1);
}

// Runs a and b wrote the same `files` byte for byte and the same
// summary.json but for the clock; then both folders are removed.
void ExpectSameOutputs(const fs::path& a, const fs::path& b, const std::vector<const char*>& files,
                       const std::string& between, bool searches = true) {
  for (const char* f : files) {
    const std::string x = testing::ReadFile((a / f).string()), y = testing::ReadFile((b / f).string());
    EXPECT_GT(x.size(), 100u) << f;
    EXPECT_TRUE(x == y) << f << " differs between " << between;
  }
  EXPECT_EQ(SummaryWithoutClock(a, searches), SummaryWithoutClock(b, searches));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Determinism, OneSeedGivesByteIdenticalOutputs) {
  const auto c = Noisy();
  const fs::path a = RunWithSeed(c, 5, "a"), b = RunWithSeed(c, 5, "b");
  ExpectSameOutputs(a, b, {"timeseries.csv", "events.csv", "scenario.resolved.yaml"}, "two runs with seed 5");
}

// The watchers draw only the search window and the metering grid while they
// track (WatcherParams::render_windows): a pure saving. On the paper cell
// and on the pillar cell (where wa2 loses her behind the pillar and draws
// the rest of its frames on each miss), with 2 x 2 samples per pixel, and in
// a dim cell (long exposures, heavy motion blur), every output is the same
// byte for byte as with every frame drawn whole.
TEST(Determinism, DrawingOnlyTheSearchWindowsChangesNoNumber) {
  // (The pillar hides her from wa2 again at 13.3 s: 15 s include that miss;
  // with 2 x 2 samples per pixel the samples are drawn in the windows.)
  struct Case {
    const char* file;
    std::vector<scenario::FieldOverride> set;
  };
  for (const Case& run : {Case{"scenarios/paper.yaml", {{"duration", "12.0"}}},
                          Case{"tests/scenarios/pillar_at_bs1.yaml", {{"duration", "15.0"}}},
                          // (Other cameras or lighting than paper.yaml's Z_d calibration's: Z_d declared.)
                          Case{"scenarios/paper.yaml",
                               {{"perception.z_d", "~"}, {"duration", "8.0"}, {"watchers[0].pixel_samples", "2"},
                                {"watchers[1].pixel_samples", "2"}}},
                          // A dim cell: exposures of 30 ms, every step she takes blurred over many sub-frames.
                          Case{"scenarios/paper.yaml",
                               {{"perception.z_d", "~"}, {"duration", "10.0"},
                                {"perception.sensor.photons_white_per_ms", "500"}}}}) {
    SCOPED_TRACE(run.file + std::string(" ") + run.set.back().path);
    scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath(run.file), run.set);
    ASSERT_EQ(c.perception.mode, safecell::scenario::PerceptionMode::kWatchers);
    const fs::path a = RunWithSeed(c, 5, "windows");
    c.perception.render_windows = false;
    const fs::path b = RunWithSeed(c, 5, "whole");
    // She walks from 6 s on: the windows hold blurred frames (motion_blur.h) too.
    for (const auto& w : Summary(a)["perception"]["watchers"]) EXPECT_GT(w["frames_motion_blurred"].get<long>(), 10);
    ExpectSameOutputs(a, b, {"timeseries.csv", "events.csv"}, "windowed and whole frames");
  }
}

// A camera that lost the one vest while the other view keeps her track
// searches only where the track predicts her, and the whole image every 10th
// frame (WatcherParams::full_search_every). On the pillar cell (the pillar
// hides her from wa2 for most of the first 20 s) and the paper cell's first
// 25 s (wa2 loses her behind the robots three times), nothing it skipped
// held her vest: every number is the same byte for byte as with every such
// frame searched whole.
TEST(Determinism, SearchingWhereTheTrackPredictsHerChangesNoNumberHere) {
  struct Case {
    const char* file;
    const char* duration;
    long min_predicted;  // frames searched by prediction: the test shows something
  };
  for (const Case& run : {Case{"tests/scenarios/pillar_at_bs1.yaml", "20.0", 200}, Case{"scenarios/paper.yaml", "25.0", 3}}) {
    SCOPED_TRACE(run.file);
    scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath(run.file), {{"duration", run.duration}});
    ASSERT_EQ(c.perception.mode, safecell::scenario::PerceptionMode::kWatchers);
    ASSERT_EQ(c.perception.full_search_every, 10);
    const fs::path a = RunWithSeed(c, 5, "predicted");
    c.perception.full_search_every = 1;
    const fs::path b = RunWithSeed(c, 5, "whole_search");
    auto count = [](const fs::path& dir, const char* key) {
      const nlohmann::json j = Summary(dir);
      long n = 0;
      for (const auto& w : j["perception"]["watchers"]) n += w[key].get<long>();
      return n;
    };
    const long predicted = count(a, "frames_searched_predicted"), whole = count(a, "frames_searched_whole");
    EXPECT_GE(predicted, run.min_predicted);
    // At most 9 frames searched by prediction between two whole searches, per watcher.
    const nlohmann::json summary_a = Summary(a);
    for (const auto& w : summary_a["perception"]["watchers"]) {
      EXPECT_LE(w["frames_searched_predicted"].get<long>(), 9 * w["frames_searched_whole"].get<long>());
    }
    EXPECT_EQ(count(b, "frames_searched_predicted"), 0);
    // Each frame searched by prediction alone was searched whole in the
    // other run (and so were those where the prediction found her again).
    EXPECT_GE(count(b, "frames_searched_whole"), whole + predicted);
    ExpectSameOutputs(a, b, {"timeseries.csv", "events.csv"}, "predicted and whole searches", /*searches=*/false);
  }
}

TEST(Determinism, AnotherSeedChangesEverySeededStream) {
  const auto c = Noisy();
  const fs::path a = RunWithSeed(c, 5, "s5"), b = RunWithSeed(c, 6, "s6");
  std::ifstream ia(a / "summary.json"), ib(b / "summary.json");
  const nlohmann::json sa = nlohmann::json::parse(ia), sb = nlohmann::json::parse(ib);
  // The agents' priors.
  EXPECT_NE(sa["observer_error_initial"].get<double>(), sb["observer_error_initial"].get<double>());
  // The network's drops: which messages are lost.
  const std::string ea = testing::ReadFile((a / "events.csv").string()), eb = testing::ReadFile((b / "events.csv").string());
  EXPECT_GT(sa["messages_dropped"].get<long>(), 0);
  EXPECT_NE(ea, eb);
  // The watchers' image noise: what the leader is told of the operator.
  const auto ta = testing::ReadCsv((a / "timeseries.csv").string());
  const auto tb = testing::ReadCsv((b / "timeseries.csv").string());
  long differ = 0, valid = 0;
  for (std::size_t r = 0; r < std::min(ta.rows(), tb.rows()); ++r) {
    if (std::isnan(ta["p_o_x"][r]) || std::isnan(tb["p_o_x"][r])) continue;
    ++valid;
    differ += ta["p_o_x"][r] != tb["p_o_x"][r];
  }
  EXPECT_GT(valid, 100);
  EXPECT_GT(differ, valid / 2) << "the image noise changed " << differ << " of " << valid << " estimates";
  fs::remove_all(a);
  fs::remove_all(b);
}

}  // namespace
}  // namespace safecell
