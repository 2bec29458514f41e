// The perception stage hands the scenario's measurement model to the
// watchers whole: every `perception.measurement` and `perception.tracker` field set to a value of its
// own (none a default) arrives in the observer's parameters.
#include "sim/perception_stage.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "perception/watcher_observer.h"
#include "sim/cell_builder.h"
#include "sim/kinematics_stage.h"
#include "sim/world_stage.h"
#include "tests/test_util.h"

namespace safecell::sim {
namespace {

TEST(PerceptionStage, EveryMeasurementAndTrackerFieldReachesTheWatchers) {
  const scenario::ScenarioConfig c = scenario::LoadScenario(
      testing::SourcePath("scenarios/paper.yaml"),
      {{"perception.z_d", "~"},  // its calibration is of the cell's own values, which these void
       {"perception.mode", "watchers"},
       {"perception.measurement.covariance", "constant"},
       {"perception.measurement.detection_sigma_px", "0.071"},
       {"perception.measurement.height_std", "0.023"},
       {"perception.measurement.min_fill", "0.31"},
       {"perception.measurement.bias_fraction", "0.051"},
       {"perception.measurement.bias_per_loss", "0.43"},
       {"perception.measurement.bias_fraction_v", "0.047"},
       {"perception.measurement.bias_per_loss_v", "0.12"},
       {"perception.measurement.bias_per_height_loss_v", "0.83"},
       {"perception.measurement.bias_floor_px", "0.09"},
       {"perception.tracker.accel_psd", "0.037"},
       {"perception.tracker.jerk_psd", "41"},
       {"perception.tracker.mean_sojourn_s", "1.7"}});
  const auto model = BuildCellModel(c);
  KinematicsStage kinematics(*model);
  SolveStartConfigurations(*model, &kinematics);
  std::vector<std::string> names;
  for (const auto& w : c.workers) names.push_back(w.name);
  const twin::CellWorld world(*model->robot, names, MakeWorldSpec(*model));
  const PerceptionStage stage(*model, &world, 1);
  ASSERT_NE(stage.watchers(), nullptr);
  const perception::WatcherParams& p = stage.watchers()->params();
  EXPECT_EQ(p.covariance, perception::WatcherParams::Covariance::kConstant);
  EXPECT_EQ(p.detection_sigma_px, 0.071);
  EXPECT_EQ(p.height_std, 0.023);
  EXPECT_EQ(p.min_fill, 0.31);
  EXPECT_EQ(p.bias.fraction, 0.051);
  EXPECT_EQ(p.bias.per_loss, 0.43);
  EXPECT_EQ(p.bias.fraction_v, 0.047);
  EXPECT_EQ(p.bias.per_loss_v, 0.12);
  EXPECT_EQ(p.bias.per_height_loss_v, 0.83);
  EXPECT_EQ(p.bias.floor_px, 0.09);
  EXPECT_EQ(p.tracker.accel_psd, 0.037);
  EXPECT_EQ(p.tracker.jerk_psd, 41.0);
  EXPECT_EQ(p.tracker.mean_sojourn_s, 1.7);
}

}  // namespace
}  // namespace safecell::sim
