// A person seen by the watchers, standing and walking: her estimate knows
// its own uncertainty.
//
// Standing. While she stands, each view's centroid bias stays (an arm
// hanging in front of one side of the vest, seen obliquely, moves it by a
// fifth of the vest's image radius), and a tracker that averages the noise
// down is left with it; the bias model (perception/view_footprint.h's
// CentroidBias) must cover it. A family: she walks from BS1 to a spot,
// stands there 15 s and walks back, at spots that turn her differently to
// the two cameras. Over the whole 40 s run (every tick with an estimate):
// no more ticks beyond 2 and 3 sigma than a consistent Gaussian estimate
// has (13.5 %, 1.1 %), and the mean NEES not above its 95 % band. Before
// the bias grew with the share of the footprint lost, the spot on the first
// carry's path had 40 % of its ticks beyond 2 sigma and 6.3 % beyond 3.
//
// Walking (below): the part of the bias that decorrelates as she walks is
// averaged down like noise (perception/bias_consider.h), so the covariance
// is not the conservative sum of the filter's and the whole bias.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>

#include "runner/run.h"
#include "validation/estimate_consistency.h"
#include "scenario/scenario.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

// The first `duration` s of the scenario, its outputs in a temporary folder removed after.
RunSummary RunFor(const scenario::ScenarioConfig& c, double duration) {
  RunOptions opt;
  opt.duration = duration;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_person_estimate_" + std::to_string(getpid()))).string();
  const RunSummary s = RunScenario(c, opt);
  fs::remove_all(opt.out_dir);
  return s;
}

class StandingPerson : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(StandingPerson, HerEstimateCoversTheBiasThatStaysWhileSheStands) {
  const auto& [x, y] = GetParam();
  char spot[64];
  std::snprintf(spot, sizeof(spot), "[%g, %g]", x, y);
  const scenario::ScenarioConfig c =
      scenario::LoadScenario(testing::SourcePath("scenarios/stands_on_path.yaml"),
                             {{"operator.script[1].walk_to", spot}, {"operator.script[2].pause", "15"}});
  ASSERT_EQ(c.perception.mode, scenario::PerceptionMode::kWatchers);
  const RunSummary s = RunFor(c, 40.0);
  const validation::ConsistencyFigures& cf = s.perception.consistency;
  const std::string replay = std::string("build/safecell run scenarios/stands_on_path.yaml --duration 40 --set "
                                         "'operator.script[1].walk_to=") + spot + "' --set 'operator.script[2].pause=15'";
  std::printf("  at %s: NEES %.2f in [%.2f, %.2f]; beyond 2 sigma %.4f, 3 sigma %.4f; RMSE %.3f m\n", spot, cf.nees_mean,
              cf.band_lo, cf.band_hi, cf.exceed[1], cf.exceed[2], s.perception.position_rmse());
  ASSERT_GT(cf.samples, 30000) << replay;  // she is tracked nearly all the run
  EXPECT_LE(cf.exceed[1], validation::ConsistencyFigures::kGaussian[1]) << replay;
  EXPECT_LE(cf.exceed[2], validation::ConsistencyFigures::kGaussian[2]) << replay;
  EXPECT_LE(cf.nees_mean, cf.band_hi) << replay;
}

// On the first carry's path (stands_on_path's own spot), in the middle of
// the cell, north of it and by PS1.
INSTANTIATE_TEST_SUITE_P(Spots, StandingPerson,
                         ::testing::Values(std::make_pair(2.2, -0.4), std::make_pair(-1.0, 0.5),
                                           std::make_pair(0.0, 2.5), std::make_pair(-4.0, 3.0)));

// Random walks through the paper cell (seeds the calibration does not use:
// it draws from seed 1), 60 s each: every walk's mean NEES at least 1 (the
// covariance at most twice the error's, by area), and the four walks'
// pooled mean NEES not above the 95 % band of their pooled effective
// samples (never over-confident on the whole). While the whole last bias
// was added to the filter's covariance the paper cell's walks sat at
// 0.4-0.6; with the filter's covariance alone (the bias taken for white)
// the shipped random_walk and head_on rose to 2.3 and 2.9, above their bands.
TEST(WalkingPerson, HerEstimateIsNeitherOverConfidentNorFarTooCautious) {
  double nees_sum = 0.0, n_eff = 0.0;
  long samples = 0;
  for (const int seed : {101, 202, 303, 404}) {
    const std::string sd = std::to_string(seed);
    const scenario::ScenarioConfig c =
        scenario::LoadScenario(testing::SourcePath("scenarios/random_walk.yaml"), {{"operator.random_walk.seed", sd}});
    ASSERT_EQ(c.perception.mode, scenario::PerceptionMode::kWatchers);
    const RunSummary s = RunFor(c, 60.0);
    const validation::ConsistencyFigures& cf = s.perception.consistency;
    const std::string replay =
        "build/safecell run scenarios/random_walk.yaml --duration 60 --set operator.random_walk.seed=" + sd;
    std::printf("  seed %s: NEES %.2f in [%.2f, %.2f]; beyond 2 sigma %.4f, 3 sigma %.4f; RMSE %.3f m\n", sd.c_str(),
                cf.nees_mean, cf.band_lo, cf.band_hi, cf.exceed[1], cf.exceed[2], s.perception.position_rmse());
    ASSERT_GT(cf.samples, 40000) << replay;
    EXPECT_GE(cf.nees_mean, 1.0) << replay;
    nees_sum += cf.nees_mean * static_cast<double>(cf.samples);
    samples += cf.samples;
    n_eff += cf.n_eff;
  }
  const double pooled = nees_sum / static_cast<double>(samples);
  const double band_hi = validation::ChiSquareQuantile(0.975, 2.0 * n_eff) / n_eff;
  std::printf("  pooled: NEES %.2f, band top %.2f at %.0f effective samples\n", pooled, band_hi, n_eff);
  EXPECT_LE(pooled, band_hi);
}

}  // namespace
}  // namespace safecell::runner
