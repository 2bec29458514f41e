// `safecell calibrate`: a short calibration of the paper cell's watchers
// (three walks of 12 s), its files against the walks' own histograms, its
// use as a scenario's Z_d, its resume, and the requests it refuses.
#include "sweep/calibrate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "scenario/scenario.h"
#include "sweep/sweep.h"
#include "tests/test_util.h"
#include "validation/error_calibration.h"

namespace safecell::sweep {
namespace {

namespace fs = std::filesystem;


CalibrateSpec Spec(const fs::path& out) {
  CalibrateSpec s;
  s.scenario = testing::SourcePath("scenarios/random_walk.yaml");
  s.walks = 3;
  s.seed = 4;
  s.jobs = 2;
  s.out_dir = out.string();
  s.duration = 12.0;
  s.progress = false;
  return s;
}

class Calibrate : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(testing::FreshTempDir("calibrate_test_suite"));
    int status = -1;
    figures_ = new CalibrationFigures(RunCalibration(Spec(*root_ / "cal"), &status));
    status_ = status;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
    delete figures_;
  }
  static nlohmann::json Calibration() {
    return nlohmann::json::parse(testing::ReadFile((*root_ / "cal" / "calibration.json").string()));
  }
  static fs::path* root_;
  static CalibrationFigures* figures_;
  static int status_;
};
fs::path* Calibrate::root_ = nullptr;
CalibrationFigures* Calibrate::figures_ = nullptr;
int Calibrate::status_ = -1;

TEST_F(Calibrate, ItsFiguresAreThoseOfTheWalksHistograms) {
  ASSERT_EQ(status_, 0);
  const fs::path cal = *root_ / "cal";
  for (const char* f : {"calibration.json", "error_over_sigma.csv", "floor_map.csv", "floor_map.png", "walks/sweep.csv"}) {
    EXPECT_TRUE(fs::exists(cal / f)) << f;
  }
  validation::ErrorRatioHistogram all;
  bool first = true;
  for (const char* run : {"0000", "0001", "0002"}) {
    const fs::path file = cal / "walks" / "runs" / run / "error_over_sigma.json";
    const auto h = validation::ErrorRatioHistogram::FromJson(testing::ReadFile(file.string()), file.string());
    EXPECT_GT(h.ticks(), 5000) << run << ": she is tracked most of 12 s";
    if (first) all = h; else all.Merge(h);
    first = false;
  }
  const nlohmann::json j = Calibration();
  EXPECT_EQ(j["format"], "safecell.calibration");
  EXPECT_EQ(j["walks"], 3);
  EXPECT_EQ(j["tracked_ticks"].get<long>(), all.ticks());
  EXPECT_NE(j.value("counted", "").find("within her script's time"), std::string::npos) << "what was counted";
  // k for Z_d = max(floor, k sigma), the floor the scenario's 0.1 m; and for k sigma alone.
  EXPECT_DOUBLE_EQ(j["z_d_floor_m"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(all.floor(), 0.1);
  EXPECT_DOUBLE_EQ(j["k_point"].get<double>(), all.InflationOverFloor(1e-4));
  EXPECT_DOUBLE_EQ(j["k_sigma_only"].get<double>(), all.Inflation(1e-4));
  EXPECT_LE(j["k_point"].get<double>(), j["k_sigma_only"].get<double>()) << "the floor only covers more";
  EXPECT_EQ(j["ticks_over_k_point"].get<long>(), all.AboveFloor(j["k_point"].get<double>()));
  EXPECT_LE(j["ticks_over_k_point"].get<long>(), static_cast<long>(1e-4 * all.ticks()));
  // The adopted k: the bootstrap's bound over the walks, never under the point estimate.
  std::vector<validation::ErrorRatioHistogram> walks;
  for (const char* run : {"0000", "0001", "0002"}) {
    const fs::path file = cal / "walks" / "runs" / run / "error_over_sigma.json";
    walks.push_back(validation::ErrorRatioHistogram::FromJson(testing::ReadFile(file.string()), file.string()));
  }
  EXPECT_DOUBLE_EQ(j["k"].get<double>(), std::max(j["k_point"].get<double>(),
                                                  validation::BootstrapInflation(walks, 1e-4, 0.95, 1000, 4, true)));
  EXPECT_EQ(j["ticks_over_k"].get<long>(), all.AboveFloor(j["k"].get<double>()));
  EXPECT_GT(j["k"].get<double>(), 0.0);
  EXPECT_LT(j["k_sigma_only"].get<double>(), 20.0);
  // The quantiles rise; a consistent estimate's share over k is far below the target.
  EXPECT_LE(j["quantiles"]["0.5"].get<double>(), j["quantiles"]["0.99"].get<double>());
  EXPECT_LE(j["quantiles"]["0.99"].get<double>(), j["quantiles"]["0.9999"].get<double>());
  EXPECT_NEAR(j["gaussian_exceedance_at_k"].get<double>(), ChiSquare3Survival(3.0 * std::pow(j["k"].get<double>(), 2)),
              1e-15);
  EXPECT_LE(j["exceedance"]["3"].get<double>(), j["exceedance_sigma_only"]["3"].get<double>());
  // The cell's fingerprint is that of the scenario it calibrated.
  EXPECT_EQ(j["cell_fingerprint"], scenario::LoadScenario(testing::SourcePath("scenarios/random_walk.yaml"),
                                                          {{"perception.z_d", "~"}})
                                       .perception_fingerprint);
  // The floor map: the tracked ticks add up, the image is readable.
  const testing::Csv map = testing::ReadCsv((cal / "floor_map.csv").string());
  double ticks = 0.0;
  for (double n : map["ticks"]) ticks += n;
  EXPECT_EQ(static_cast<long>(ticks), all.ticks()) << "she walks inside the floor";
  const cv::Mat png = cv::imread((cal / "floor_map.png").string());
  EXPECT_GT(png.cols, 400);
}

// A walk that reaches its exit within the run (one leg at 2 m/s, no
// pauses; 25 s): the calibration counts her ticks until then, not her
// stand at the exit after it, which the run's own figures still hold.
TEST(CalibrateWalkEnd, TheStandAtTheExitAfterHerWalkIsNotCounted) {
  const fs::path root = testing::FreshTempDir("calibrate_walk_end");
  CalibrateSpec spec = Spec(root / "cal");
  spec.walks = 1;
  spec.jobs = 1;
  spec.duration = 25.0;
  spec.sets = {"operator.random_walk.legs=1", "operator.random_walk.start_pause=[0.0, 0.0]",
               "operator.random_walk.pause=[0.0, 0.0]", "operator.random_walk.speed=[2.0, 2.0]"};
  int status = -1;
  const CalibrationFigures f = RunCalibration(spec, &status);
  ASSERT_EQ(status, 0);
  const nlohmann::json run =
      nlohmann::json::parse(testing::ReadFile((root / "cal" / "walks" / "runs" / "0000" / "summary.json").string()));
  const long valid = run["perception"]["consistency"]["samples"].get<long>();
  // Her walk: BS1 (0.5, 4.8) to a point drawn in the area and on to the
  // exit, at most 26 m at 2 m/s: under 16 s of the 25 (7.9 s here).
  std::printf("tracked on her walk %ld of %ld valid ticks\n", f.tracked_ticks, valid);
  EXPECT_GT(f.tracked_ticks, 1000) << "her walk is tracked";
  EXPECT_LT(f.tracked_ticks, valid - 9000) << "the stand at the exit (over 9 s of ticks) is left out";
  // The run's own count of her script's tracked ticks is the calibration's.
  const nlohmann::json& oz = run["perception"]["over_z_d"];
  ASSERT_TRUE(oz.is_object()) << "the walks run with the validation";
  EXPECT_EQ(oz["tracked_ticks_on_script"].get<long>(), f.tracked_ticks);
  EXPECT_EQ(oz["tracked_ticks"].get<long>(), valid);
  EXPECT_LE(oz["ticks_on_script"].get<long>(), oz["ticks"].get<long>());
  fs::remove_all(root);
}

TEST(ChiSquare3, SurvivalAtKnownPoints) {
  // chi2_3: P(> 7.815) = 0.05, P(> 11.345) = 0.01, P(> 16.266) = 0.001.
  EXPECT_NEAR(ChiSquare3Survival(7.814728), 0.05, 1e-6);
  EXPECT_NEAR(ChiSquare3Survival(11.344867), 0.01, 1e-7);
  EXPECT_NEAR(ChiSquare3Survival(16.266236), 0.001, 1e-8);
  EXPECT_DOUBLE_EQ(ChiSquare3Survival(0.0), 1.0);
}

TEST_F(Calibrate, AScenarioTakesItsZdFromTheFileAndSaysSo) {
  ASSERT_EQ(status_, 0);
  const fs::path yaml = *root_ / "calibrated.yaml";
  std::ofstream(yaml) << "base: " << testing::SourcePath("scenarios/random_walk.yaml") << "\n"
                      << "perception:\n  z_d:\n    calibration: cal/calibration.json\n";
  const scenario::ScenarioConfig c = scenario::LoadScenario(yaml.string());
  EXPECT_DOUBLE_EQ(c.validation.ssm.uncertainty_sigmas, Calibration()["k"].get<double>());
  EXPECT_NE(c.validation.ssm.z_d_source.find("calibration.json: 3 walks"), std::string::npos)
      << c.validation.ssm.z_d_source;
  // The path is made absolute in the scenario as run.
  EXPECT_NE(c.resolved_text.find((*root_ / "cal" / "calibration.json").lexically_normal().string()), std::string::npos);
  // Another camera pose: the calibration is not this cell's.
  try {
    scenario::LoadScenario(yaml.string(), {{"watchers[0].position[2]", "3.0"}});
    ADD_FAILURE() << "a calibration of other watchers was accepted";
  } catch (const scenario::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("perception.z_d.calibration"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cell_fingerprint"), std::string::npos) << e.what();
  }
  // The mode is not part of the cell: an ideal-perception run of it loads.
  EXPECT_NO_THROW(scenario::LoadScenario(yaml.string(), {{"perception.mode", "ideal"}}));
  // Both the file and declared sigmas: one of them must go.
  try {
    scenario::LoadScenario(yaml.string(), {{"validation.ssm.uncertainty_sigmas", "3"}});
    ADD_FAILURE() << "two sources of Z_d's sigmas were accepted";
  } catch (const scenario::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("validation.ssm.uncertainty_sigmas"), std::string::npos) << e.what();
  }
}

TEST_F(Calibrate, TheSameCommandResumesWithoutRunningAWalkAgain) {
  ASSERT_EQ(status_, 0);
  const auto before = fs::last_write_time(*root_ / "cal" / "walks" / "runs" / "0001" / "summary.json");
  int status = -1;
  const CalibrationFigures again = RunCalibration(Spec(*root_ / "cal"), &status);
  EXPECT_EQ(status, 0);
  EXPECT_DOUBLE_EQ(again.k, figures_->k);
  EXPECT_EQ(again.tracked_ticks, figures_->tracked_ticks);
  EXPECT_EQ(fs::last_write_time(*root_ / "cal" / "walks" / "runs" / "0001" / "summary.json"), before);
}

TEST(CalibrateRequest, AScenarioWithoutARandomWalkOrAFolderOfSomethingElseIsRefused) {
  const fs::path d = testing::FreshTempDir("calibrate_test_refused");
  CalibrateSpec s = Spec(d / "a");
  s.scenario = testing::SourcePath("scenarios/paper.yaml");
  int status = -1;
  try {
    RunCalibration(s, &status);
    ADD_FAILURE() << "paper.yaml (a written script) was calibrated";
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("operator.random_walk"), std::string::npos) << e.what();
  }
  fs::create_directories(d / "b");
  std::ofstream(d / "b" / "notes.txt") << "mine\n";
  s = Spec(d / "b");
  try {
    RunCalibration(s, &status);
    ADD_FAILURE() << "a folder of something else was used";
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("not a calibration's folder"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(d / "b" / "notes.txt"));
  fs::remove_all(d);
}

}  // namespace
}  // namespace safecell::sweep
