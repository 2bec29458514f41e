// `safecell coverage` (apps/runner/coverage.h): its error model against the
// project's own fusion under the same noise, its occlusion by a station,
// and what it writes.
#include <gtest/gtest.h>

#include <optional>

#include <unistd.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "perception/fusion.h"
#include "runner/coverage.h"
#include "scenario/scenario.h"
#include "tests/geometry_util.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

scenario::ScenarioConfig Paper() { return scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml")); }

// The predicted error (3D RMS) against Monte Carlo of the fusion itself:
// two views triangulated (midpoint) from pixels with 0.5 px noise; one
// view intersected with a chest height off by 5 cm std. The prediction is
// the weighted least-squares optimum; the midpoint weights both rays alike,
// so it may do worse where the two distances differ: within 15 %.
TEST(Coverage, TheExpectedErrorIsTheFusionsUnderTheSameNoise) {
  CoverageRequest req;
  const CoverageModel model(Paper(), req);
  const auto& cams = model.cameras();
  ASSERT_EQ(cams.size(), 2u);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> px(0.0, req.detection_std_px), dh(0.0, req.height_prior_std);
  int two = 0, one = 0;
  for (const Eigen::Vector2d& xy : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, -3.0), Eigen::Vector2d(-3.0, 3.0),
                                   Eigen::Vector2d(4.0, 2.0), Eigen::Vector2d(-7.0, 4.5), Eigen::Vector2d(7.0, -3.5)}) {
    const Eigen::Vector3d p(xy.x(), xy.y(), model.chest_height());
    const CoverageModel::Point c = model.At(p);
    if (c.views == 0) continue;
    double sq = 0.0;
    const int trials = 3000;
    for (int k = 0; k < trials; ++k) {
      Eigen::Vector3d est;
      if (c.views >= 2) {
        const Eigen::Vector2d a = cams[0].ProjectWorld(p) + Eigen::Vector2d(px(rng), px(rng));
        const Eigen::Vector2d b = cams[1].ProjectWorld(p) + Eigen::Vector2d(px(rng), px(rng));
        ASSERT_TRUE(perception::TriangulateMidpoint(cams[0], a, cams[1], b, &est));
      } else {
        // The one camera that sees it (its image holds the point; no station is in the way out here).
        auto in_image = [&](const perception::CameraModel& cam) {
          const Eigen::Vector2d uv = cam.ProjectWorld(p);
          return (cam.X_CW() * p).z() > 0.0 && uv.x() >= 8 && uv.y() >= 8 && uv.x() < cam.config().width - 8 &&
                 uv.y() < cam.config().height - 8;
        };
        const perception::CameraModel& cam = in_image(cams[0]) ? cams[0] : cams[1];
        const Eigen::Vector2d a = cam.ProjectWorld(p) + Eigen::Vector2d(px(rng), px(rng));
        ASSERT_TRUE(perception::IntersectHeight(cam, a, model.chest_height() + dh(rng), &est));
      }
      sq += (est - p).squaredNorm();
    }
    const double measured = std::sqrt(sq / trials);
    std::printf("(%.1f, %.1f): %d view(s), predicted %.4f m, measured %.4f m\n", xy.x(), xy.y(), c.views, c.error,
                measured);
    EXPECT_NEAR(measured, c.error, 0.15 * c.error) << xy.transpose();
    (c.views >= 2 ? two : one) += 1;
  }
  EXPECT_GE(two, 3);
  EXPECT_GE(one, 1);
}

using testing::SegmentHitsBox;

// A low camera beyond the depositing station: a chest whose line of sight
// crosses the station (its bounding box) is hidden; beside it or above it,
// seen; behind the camera, not.
TEST(Coverage, AStationHidesWhatLiesBehindIt) {
  scenario::ScenarioConfig c = Paper();
  scenario::WatcherConfig w = c.watchers.at(0);
  w.name = "low";
  w.position = Eigen::Vector3d(5.5, 0.0, 0.45);  // beyond ds (at x = 3), below its top
  w.look_at = Eigen::Vector3d(-3.0, 0.0, 1.0);
  c.watchers = {w};
  const CoverageModel model(c, CoverageRequest{});
  const double h = model.chest_height();
  // ds's box: its footprint (the top's square) up to the top at 0.80 m (tools/generate_meshes.cc).
  std::optional<Eigen::AlignedBox3d> ds;
  for (const auto& footprint : model.footprints()) {
    Eigen::AlignedBox3d box;
    for (const auto& q : footprint) box.extend(Eigen::Vector3d(q.x(), q.y(), 0.0)).extend(Eigen::Vector3d(q.x(), q.y(), 0.8));
    if (box.contains(Eigen::Vector3d(3.0, 0.0, 0.4))) ds = box;
  }
  ASSERT_TRUE(ds.has_value());
  EXPECT_NEAR(ds->sizes().x(), 0.7, 1e-6);
  EXPECT_NEAR(ds->sizes().y(), 0.7, 1e-6);
  const Eigen::Vector3d hidden(-1.0, 0.0, h), beside(-1.0, 2.2, h), above(-1.0, 0.0, h + 0.6);
  ASSERT_TRUE(SegmentHitsBox(w.position, hidden, *ds));
  ASSERT_FALSE(SegmentHitsBox(w.position, beside, *ds));
  ASSERT_FALSE(SegmentHitsBox(w.position, above, *ds));
  EXPECT_EQ(model.At(hidden).views, 0) << "behind the station";
  EXPECT_EQ(model.At(beside).views, 1) << "beside it";
  EXPECT_EQ(model.At(above).views, 1) << "above it (the same spot, higher)";
  EXPECT_EQ(model.At(Eigen::Vector3d(7.0, 0.0, h)).views, 0) << "behind the camera";
}

TEST(Coverage, WritesTheMapAndTheTableWhole) {
  CoverageRequest req;
  req.out_dir = (fs::temp_directory_path() / ("safecell_coverage_test_" + std::to_string(getpid()))).string();
  req.cell_m = 0.25;
  const CoverageSummary s = WriteCoverage(Paper(), req);
  const auto j = nlohmann::json::parse(testing::ReadFile(req.out_dir + "/coverage.json"));
  EXPECT_EQ(j["grid"]["nx"].get<int>() * j["grid"]["ny"].get<int>(), static_cast<int>(j["views"].size()));
  EXPECT_EQ(j["views"].size(), j["error_m"].size());
  const auto& sm = j["summary"];
  // The summary's fractions are the map's own counts (recounted here).
  long none = 0, one = 0, more = 0;
  for (const auto& v : j["views"]) {
    const int n = v.get<int>();
    (n == 0 ? none : n == 1 ? one : more) += 1;
  }
  const double cells = static_cast<double>(j["views"].size());
  EXPECT_NEAR(sm["fraction_no_view"].get<double>(), none / cells, 1e-12);
  EXPECT_NEAR(sm["fraction_one_view"].get<double>(), one / cells, 1e-12);
  EXPECT_NEAR(sm["fraction_two_or_more_views"].get<double>(), more / cells, 1e-12);
  EXPECT_GT(none, 0) << "the stations hide some of the floor";
  EXPECT_GT(one, 0);
  for (size_t k = 0; k < j["views"].size(); ++k) {
    EXPECT_EQ(j["views"][k].get<int>() == 0, j["error_m"][k].is_null()) << k;  // unknown is null, never a number
  }
  EXPECT_GT(s.fraction_two_plus, 0.5);  // the paper cell's two corners see most of the floor
  const cv::Mat png = cv::imread(req.out_dir + "/coverage.png");
  ASSERT_FALSE(png.empty());
  EXPECT_GT(png.cols, 2 * 16 * 40);  // two panels of the 16 m floor at 40 px/m
  fs::remove_all(req.out_dir);
}

}  // namespace
}  // namespace safecell::runner
