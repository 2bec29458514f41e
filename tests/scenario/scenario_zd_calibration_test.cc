// perception.z_d.calibration: a calibration file checked when the scenario
// loads (missing, malformed or of another cell: a problem naming the field),
// and the fingerprint it is checked against, which moves with every field of
// the watchers, the perception and the cell.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/field_bounds.h"
#include "scenario/scenario.h"
#include "tests/scenario/scenario_problems.h"
#include "tests/test_util.h"

namespace safecell::scenario {
namespace {

using namespace scenario_testing;  // Paper, Problems, ExpectOneProblem (scenario_problems.h)
using testing::Replace;

TEST(ZdCalibration, AFileThatIsMissingMalformedOrOfAnotherCellIsAProblemNamingTheField) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("safecell_zd_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string fingerprint =
      LoadScenarioFromString(Paper(), "test.yaml", testing::SourcePath("scenarios"), {{"perception.z_d", "~"}})
          .perception_fingerprint;
  auto load = [&](const std::string& file) {
    return LoadScenarioFromString(Paper(), "test.yaml", testing::SourcePath("scenarios"),
                                  {{"perception.z_d", "~"}, {"perception.z_d.calibration", file}});
  };
  auto problem = [&](const std::string& file) -> std::string {
    try {
      load(file);
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.problems().size(), 1u);
      return e.problems().empty() ? "" : e.problems()[0];
    }
    return "";
  };
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream((dir / name).string()) << text;
    return (dir / name).string();
  };
  const std::string good = "{\"format\": \"safecell.calibration\", \"version\": 1, \"k\": 3.4, \"walks\": 100, "
                           "\"tracked_ticks\": 16000000, \"target_exceedance\": 1e-4, \"z_d_floor_m\": 0.1, \"cell_fingerprint\": \"" +
                           fingerprint + "\"}";
  const ScenarioConfig c = load(write("good.json", good));
  EXPECT_DOUBLE_EQ(c.validation.ssm.uncertainty_sigmas, 3.4);
  EXPECT_EQ(c.validation.ssm.z_d_source, "good.json: 100 walks, 16000000 tracked ticks, at most 1e-04 of them over");
  std::string p = problem((dir / "absent.json").string());
  EXPECT_EQ(p.rfind("perception.z_d.calibration: cannot read", 0), 0u) << p;
  EXPECT_NE(p.find("safecell calibrate"), std::string::npos) << p;
  p = problem(write("broken.json", "{\"format\": "));
  EXPECT_NE(p.find("is not JSON"), std::string::npos) << p;
  p = problem(write("other.json", "{\"format\": \"safecell.summary\"}"));
  EXPECT_NE(p.find("format"), std::string::npos) << p;
  p = problem(write("nan.json", testing::Replace(good, "\"k\": 3.4", "\"k\": -1")));
  EXPECT_NE(p.find(": k must be a number in (0, 20]"), std::string::npos) << p;
  p = problem(write("elsewhere.json", testing::Replace(good, fingerprint, "0123")));
  EXPECT_NE(p.find("cell_fingerprint differs"), std::string::npos) << p;
  p = problem(write("floor.json", testing::Replace(good, "\"z_d_floor_m\": 0.1", "\"z_d_floor_m\": 0.2")));
  EXPECT_NE(p.find("floor at 0.2"), std::string::npos) << p;
  fs::remove_all(dir);
}

// The fingerprint a Z_d calibration is checked against moves with every
// bounded field of the cameras, the perception settings and the cell's
// layout (a field left out of it would let a calibration of other cameras
// pass), and not with a written-out default, the mode or z_d.
// The shield verifies against at least the Z_d the run is judged by: its
// sigma_k and z_d_min follow validation.ssm (and a calibration's k) unless
// written, and written lower they are refused, naming the field.
TEST(ZdCalibration, TheShieldsUncertaintyFollowsTheVerdictsAndIsNeverWrittenBelowIt) {
  const std::string walk = testing::ReadFile(testing::SourcePath("scenarios/random_walk.yaml"));  // paper_cell.json
  auto load = [&](const std::vector<FieldOverride>& sets) {
    return LoadScenarioFromString(walk, "test.yaml", testing::SourcePath("scenarios"), sets);
  };
  const ScenarioConfig calibrated = load({});
  auto text = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  const double k = calibrated.validation.ssm.uncertainty_sigmas;  // the calibration's k, not the declared default 3
  EXPECT_NE(k, 3.0);
  EXPECT_NE(testing::ReadFile(testing::SourcePath("scenarios/calibration/paper_cell.json")).find("\"k\": " + text(k)),
            std::string::npos);
  EXPECT_EQ(calibrated.controller.safety.shield.sigma_k, calibrated.validation.ssm.uncertainty_sigmas);
  EXPECT_EQ(calibrated.controller.safety.shield.z_d_min, calibrated.validation.ssm.position_uncertainty);
  const ScenarioConfig declared =
      load({{"perception.z_d", "~"}, {"validation.ssm.uncertainty_sigmas", "4.0"},
            {"validation.ssm.position_uncertainty", "0.15"}});
  EXPECT_EQ(declared.controller.safety.shield.sigma_k, 4.0);
  EXPECT_EQ(declared.controller.safety.shield.z_d_min, 0.15);
  EXPECT_EQ(load({{"safety.shield.sigma_k", "5.0"}}).controller.safety.shield.sigma_k, 5.0);  // more: kept
  auto problem = [&](const std::vector<FieldOverride>& sets) -> std::string {
    try {
      load(sets);
    } catch (const ScenarioError& e) {
      return e.problems().size() == 1 ? e.problems()[0] : "";
    }
    return "";
  };
  const std::string low_k = problem({{"safety.shield.sigma_k", text(0.9 * k)}});
  EXPECT_EQ(low_k.rfind("safety.shield.sigma_k:", 0), 0u) << low_k;
  EXPECT_NE(low_k.find("uncertainty_sigmas"), std::string::npos) << low_k;
  const std::string low_floor = problem({{"safety.shield.z_d_min", "0.05"}});
  EXPECT_EQ(low_floor.rfind("safety.shield.z_d_min:", 0), 0u) << low_floor;
  EXPECT_NE(low_floor.find("position_uncertainty"), std::string::npos) << low_floor;
}

TEST(ZdCalibration, TheFingerprintMovesWithEveryFieldOfTheWatchersThePerceptionAndTheCell) {
  // The paper cell with an occluder and a camera fault, so that every list has an item.
  std::string text = Replace(Paper(), "  stations:\n",
                             "  occluders:\n    - {name: pillar, position: [5.0, 4.0], size: [0.4, 0.4, 3.0]}\n"
                             "  stations:\n");
  text = Replace(text, "psf_sigma_px: 0.6}", "psf_sigma_px: 0.6, faults: [{kind: dark, from: 50, to: 51}]}");
  auto fingerprint = [&](const std::vector<FieldOverride>& o) {
    return LoadScenarioFromString(text, "test.yaml", testing::SourcePath("scenarios"), o).perception_fingerprint;
  };
  const std::string base = fingerprint({{"perception.z_d", "~"}});
  EXPECT_EQ(fingerprint({{"perception.z_d", "~"}, {"perception.mode", "ideal"}}), base);
  EXPECT_EQ(fingerprint({{"perception.z_d", "~"}, {"watchers[0].pixel_samples", "1"}}), base) << "a default, written";
  int moved = 0;
  for (const FieldBound& b : FieldBounds()) {
    std::string path = b.path;
    if (path.rfind("watchers[].", 0) != 0 && path.rfind("perception.", 0) != 0 && path.rfind("cell.", 0) != 0) continue;
    for (size_t at; (at = path.find("[]")) != std::string::npos;) path.replace(at, 2, "[0]");
    // A value inside the bounds that no default or shipped value takes.
    double v = b.lo + 0.37 * (std::min(b.hi, b.lo + 10.0) - b.lo);
    if (b.integer) v = std::ceil(v);
    if (path == "perception.sensor.exposure_max_ms") v = 40.0;  // above exposure_min_ms
    if (path == "watchers[0].faults[0].to") v = 52.0;           // after its from
    std::ostringstream value;
    value.precision(17);
    value << v;
    std::string moved_to;
    try {
      moved_to = fingerprint({{"perception.z_d", "~"}, {path, value.str()}});
    } catch (const ScenarioError& e) {
      ADD_FAILURE() << path << " = " << value.str() << " does not load: " << e.what();
      continue;
    }
    EXPECT_NE(moved_to, base) << path << " = " << value.str() << " leaves the fingerprint as it was";
    ++moved;
  }
  EXPECT_GE(moved, 30);
}

}  // namespace
}  // namespace safecell::scenario
