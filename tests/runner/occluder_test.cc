// Static occluders (cell.occluders: pillars, racks): boxes that the world,
// the evasion's obstacles and the cameras all see. Checked against the
// test's own geometry (a segment against an oriented box), on two layouts:
// a pillar that hides the operator from wa2 while she works at BS1, and a
// yawed rack that hides her from wa2 where she steps towards the load.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "runner/coverage.h"
#include "runner/run.h"
#include "scenario/scenario.h"
#include "sim/cell_model.h"
#include "sim/formation_geometry.h"
#include "sim/perception_stage.h"
#include "sim/world_stage.h"
#include "tests/geometry_util.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

using testing::Event;
using testing::ReadEvents;

// Whether the segment p0 -> p1 passes through the occluder (the slab test in its frame).
bool SegmentHits(const scenario::OccluderConfig& oc, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(oc.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d c(oc.position.x(), oc.position.y(), 0.5 * oc.size.z());
  const Eigen::AlignedBox3d box(-0.5 * oc.size, 0.5 * oc.size);
  return testing::SegmentHitsBox(R.transpose() * (p0 - c), R.transpose() * (p1 - c), box);
}

struct Layout {
  const char* name;
  scenario::OccluderConfig occluder;
};

void PrintTo(const Layout& l, std::ostream* os) { *os << l.name; }

scenario::ScenarioConfig WithOccluder(const scenario::OccluderConfig& oc) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("tests/scenarios/pillar_at_bs1.yaml"));
  c.occluders = {oc};
  return c;
}

class Occluders : public ::testing::TestWithParam<Layout> {};

// For every row: the chest's line of sight from each watcher through the
// occluder (the summary's hidden time and the view_blocked / view_clear
// events follow it within a frame), and the vest as a whole (the chest
// point +- 0.25 m across the line of sight, +- 0.2 m up and down): hidden
// whole, the watcher detects nothing; clear whole, it detects her.
TEST_P(Occluders, HideThePersonFromAWatcherAsTheGeometrySaysAndTheLogsTellIt) {
  const Layout& layout = GetParam();
  const scenario::ScenarioConfig c = WithOccluder(layout.occluder);
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_occluder_test_" + std::string(layout.name) + "_" +
                                              std::to_string(getpid())))
                    .string();
  opt.duration = 20.0;
  opt.perception = safecell::scenario::PerceptionMode::kWatchers;
  const RunSummary s = RunScenario(c, opt);
  const auto ts = testing::ReadCsv(opt.out_dir + "/timeseries.csv");
  const auto events = ReadEvents(opt.out_dir + "/events.csv");
  const auto j = nlohmann::json::parse(testing::ReadFile(opt.out_dir + "/summary.json"));
  const double frame = 1.0 / 30.0, row = c.log_period;
  long hidden_whole_rows = 0;
  for (const auto& w : c.watchers) {
    SCOPED_TRACE(w.name);
    const perception::CameraModel cam(sim::CameraConfigOf(w));
    double hidden_geom = 0.0;
    std::vector<double> transitions;  // rows where the chest's line of sight enters or leaves the occluder
    bool was = false;
    long clear_rows = 0, clear_detected = 0;
    for (size_t r = 0; r < ts.rows(); ++r) {
      const double t = ts["t"][r];
      const Eigen::Vector3d chest(ts["p_o_true_x"][r], ts["p_o_true_y"][r], ts["p_o_true_z"][r]);
      const bool hidden = SegmentHits(layout.occluder, w.position, chest);
      if (r > 0 && hidden != was) transitions.push_back(t);
      was = hidden;
      if (hidden && r + 1 < ts.rows()) hidden_geom += row;
      // The vest as a whole.
      const Eigen::Vector3d sight = chest - w.position;
      const Eigen::Vector3d across = Eigen::Vector3d(-sight.y(), sight.x(), 0.0).normalized();
      int hits = 0;
      for (const Eigen::Vector3d& off : {Eigen::Vector3d::Zero().eval(), (0.25 * across).eval(), (-0.25 * across).eval(),
                                         Eigen::Vector3d(0, 0, 0.2), Eigen::Vector3d(0, 0, -0.2)}) {
        hits += SegmentHits(layout.occluder, w.position, chest + off);
      }
      // The row shows the latest frame, up to a frame old.
      const bool settled = std::none_of(transitions.begin(), transitions.end(),
                                        [&](double tt) { return t >= tt && t - tt < 2.0 * frame; });
      if (!settled || t < 0.5) continue;
      const double det = ts["det_" + w.name][r];
      if (hits == 5) {
        ++hidden_whole_rows;
        EXPECT_EQ(det, 0.0) << "t " << t << ": detected behind " << layout.occluder.name;
      }
      const Eigen::Vector2d uv = cam.ProjectWorld(chest);
      const bool in_image = (cam.X_CW() * chest).z() > 0 && uv.x() > 20 && uv.y() > 20 &&
                            uv.x() < w.width - 20 && uv.y() < w.height - 20;
      if (hits == 0 && in_image) {
        ++clear_rows;
        clear_detected += det > 0.5;
      }
    }
    ASSERT_GT(clear_rows, 100);
    EXPECT_GE(static_cast<double>(clear_detected) / static_cast<double>(clear_rows), 0.95)
        << clear_detected << " of " << clear_rows << " rows in clear view";
    // The summary's hidden time: the geometry's, within a frame per transition.
    const double hidden_s = j["perception"]["watchers"][w.name]["time_hidden_s"]["operator"].get<double>();
    EXPECT_NEAR(hidden_s, hidden_geom, frame * (1.0 + static_cast<double>(transitions.size())) + row)
        << transitions.size() << " transitions";
    // The events: one per transition, within a frame of it, naming the occluder.
    std::vector<Event> mine;
    for (const auto& e : events) {
      if ((e.kind == "view_blocked" || e.kind == "view_clear") && e.detail.rfind(w.name + ":", 0) == 0) {
        EXPECT_NE(e.detail.find("'" + layout.occluder.name + "'"), std::string::npos) << e.detail;
        mine.push_back(e);
      }
    }
    const bool hidden_at_start = SegmentHits(
        layout.occluder, w.position, Eigen::Vector3d(ts["p_o_true_x"][0], ts["p_o_true_y"][0], ts["p_o_true_z"][0]));
    std::string seen;
    for (const auto& e : mine) seen += " " + e.kind + "@" + std::to_string(e.t);
    for (double tt : transitions) seen += " geometry@" + std::to_string(tt);
    ASSERT_EQ(mine.size(), transitions.size() + (hidden_at_start ? 1 : 0)) << seen;
    for (size_t k = 0; k < mine.size(); ++k) {
      const bool blocked = (k % 2 == 0) == true;
      EXPECT_EQ(mine[k].kind, blocked ? "view_blocked" : "view_clear") << k;
      const double expected = hidden_at_start ? (k == 0 ? 0.0 : transitions[k - 1]) : transitions[k];
      // A frame (the check runs on frames) plus a row, plus a frame for the
      // edge: the render samples pixel centres (+-0.5 px, about 1.2 cm where
      // she stands), which takes her up to a frame when she sets off slowly.
      EXPECT_NEAR(mine[k].t, expected, 2.0 * frame + row) << mine[k].kind << " " << mine[k].detail;
    }
  }
  EXPECT_GT(hidden_whole_rows, 100) << "the layout must hide her whole for a while";
  // The world sees the occluder too: no contact with it, the task goes on.
  ASSERT_FALSE(s.contacts.empty());
  for (const auto& [kind, n] : s.contacts) {
    // The loads' planned contacts with their stations at pick-up and put-down aside.
    EXPECT_EQ(n.count - n.planned, 0) << twin::ToString(kind);
  }
  ASSERT_TRUE(j["cell"]["occluders"].is_array());
  EXPECT_EQ(j["cell"]["occluders"][0]["name"], layout.occluder.name);
  fs::remove_all(opt.out_dir);
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, Occluders,
    ::testing::Values(Layout{"pillar", {"pillar", {1.75, 3.0}, {0.4, 0.4, 3.0}, 0.0}},
                      Layout{"rack", {"rack", {0.9, 3.0}, {0.6, 0.3, 2.5}, 30.0 * M_PI / 180.0}}),
    [](const ::testing::TestParamInfo<Layout>& p) { return std::string(p.param.name); });

// An occluder is a solid of the world (its mesh scaled and turned as
// declared) and a box the evasion keeps clear of (the world-axis box round
// its turned footprint).
TEST(Occluders, AreSolidsOfTheWorldAndObstaclesOfTheEvasion) {
  const scenario::OccluderConfig rack{"rack", {0.9, 3.0}, {0.6, 0.3, 2.5}, 30.0 * M_PI / 180.0};
  const scenario::ScenarioConfig c = WithOccluder(rack);
  const std::unique_ptr<sim::CellModel> model_ptr = sim::BuildCellModel(c);
  const sim::CellModel& model = *model_ptr;
  const twin::WorldSpec spec = sim::MakeWorldSpec(model);
  const twin::StationSpec* found = nullptr;
  for (const auto& st : spec.stations)
    if (st.name == "rack") found = &st;
  ASSERT_NE(found, nullptr);
  sim::WorldStage world(model);
  const twin::WorldBody* body = nullptr;
  for (const auto& b : world.world().bodies())
    if (b.name == "rack") body = &b;
  ASSERT_NE(body, nullptr);
  EXPECT_EQ(body->kind, twin::BodyKind::kStation);
  // Its corners where a turned 0.6 x 0.3 x 2.5 m box stands.
  const Eigen::AlignedBox3d box = body->mesh.Transformed(body->X_WB).BoundingBox();
  const double cs = std::cos(rack.yaw), sn = std::sin(rack.yaw);
  const Eigen::Vector2d half(0.5 * (cs * 0.6 + sn * 0.3), 0.5 * (sn * 0.6 + cs * 0.3));
  EXPECT_LT((box.min() - Eigen::Vector3d(0.9 - half.x(), 3.0 - half.y(), 0.0)).norm(), 1e-9);
  EXPECT_LT((box.max() - Eigen::Vector3d(0.9 + half.x(), 3.0 + half.y(), 2.5)).norm(), 1e-9);
  const control::CellObstacles obstacles = sim::BuildCellObstacles(model);
  bool listed = false;
  for (size_t k = 0; k < obstacles.boxes.size(); ++k) {
    if (obstacles.names[k] != "rack") continue;
    listed = true;
    EXPECT_LT((obstacles.boxes[k].center - Eigen::Vector2d(0.9, 3.0)).norm(), 1e-12);
    EXPECT_LT((obstacles.boxes[k].half - half).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(obstacles.boxes[k].z_hi, 2.5);
  }
  EXPECT_TRUE(listed);
}

// `safecell coverage` sees occluders as the cameras do: a point behind the
// pillar on wa2's line of sight loses wa2's view (and only that one).
TEST(Occluders, CastAShadowOnTheCoverageMap) {
  const scenario::OccluderConfig pillar{"pillar", {1.75, 3.0}, {0.4, 0.4, 3.0}, 0.0};
  scenario::ScenarioConfig without = WithOccluder(pillar);
  without.occluders.clear();
  const CoverageModel bare(without, CoverageRequest{}), with(WithOccluder(pillar), CoverageRequest{});
  const Eigen::Vector3d wa2 = without.watchers.at(1).position;
  const double h = with.chest_height();
  // BS1, behind the pillar from wa2; and 1.5 m west of it, in clear view.
  const Eigen::Vector3d behind(0.5, 4.8, h), beside(-1.0, 4.8, h);
  ASSERT_TRUE(SegmentHits(pillar, wa2, behind));
  ASSERT_FALSE(SegmentHits(pillar, wa2, beside));
  EXPECT_EQ(bare.At(behind).views, 2);
  EXPECT_EQ(with.At(behind).views, 1);
  EXPECT_EQ(with.At(beside).views, bare.At(beside).views);
}

// A robot's base that starts inside an occluder touches it, and the run says so.
TEST(Occluders, ARobotInsideOneIsAContact) {
  const scenario::ScenarioConfig c = WithOccluder({"crate", {-3.0, 3.25}, {0.5, 0.5, 0.5}, 0.0});  // wo1's base
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_occluder_contact_" + std::to_string(getpid()))).string();
  opt.duration = 0.5;
  opt.perception = safecell::scenario::PerceptionMode::kIdeal;
  const RunSummary s = RunScenario(c, opt);
  EXPECT_GE(s.contacts_of(twin::ContactKind::kRobotStation), 1);
  EXPECT_GE(s.contacts.at(twin::ContactKind::kRobotStation).unplanned, 1);
  EXPECT_FALSE(s.verdict.pass) << "a robot in the furniture fails the run";
  const auto events = ReadEvents(opt.out_dir + "/events.csv");
  bool named = false;
  for (const auto& e : events) named = named || (e.kind == "contact_robot-station" && e.detail.find("crate") != std::string::npos);
  EXPECT_TRUE(named);
  fs::remove_all(opt.out_dir);
}

}  // namespace
}  // namespace safecell::runner
