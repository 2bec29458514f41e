// Benchmarks of the link-level clearances on the paper cell (3 workers on
// their start bases with their arm seeds, 3 stations, 2 loads on the picking
// stations, the operator), 64 frames per scene cycled so that every tick
// moves every robot link and body part:
//   BM_CellClearance/B/S       one tick: the world's poses into the query
//                              (Update) and every clearance (Compute) with
//                              backend B (0 FCL, 1 Bullet) in scene S
//   BM_CellClearanceBruteForce/S  the same clearances by FCL without a
//                              broadphase: every link, load, body-part and
//                              station part its own body, every pair queried
// Scenes: 0 the operator at work at BS1 (about 3 m from the formation),
// 1 walking past wo1 (0.3 .. 1 m from its links), 2 reaching into wo1's arm
// (overlapping). Counters: exact (shape-pair queries per tick), clearance_m
// (the operator's minimum clearance in frame 0: the same for every method),
// failures (queries that came back unknown, over the whole run),
// overlap_path (of the exact queries per tick, those FCL answered by its
// separating-axis path: touching or overlapping shapes, such as the loads
// resting on their stations; 0 for Bullet).
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <memory>
#include <tuple>

#include "twin/cell_clearance.h"
#include "twin/cell_world.h"
#include "twin/human_avatar.h"
#include "twin/robot_model.h"
#include "twin/shape_builder.h"

#ifndef SAFECELL_SOURCE_DIR
#error "SAFECELL_SOURCE_DIR must point at the project root"
#endif

namespace {

using namespace safecell;
using Eigen::Isometry3d;

std::string Source(const std::string& rel) { return std::string(SAFECELL_SOURCE_DIR) + "/" + rel; }

constexpr int kFrames = 64;

// The paper cell (scenarios/paper.yaml) and kFrames poses of it.
struct PaperCell {
  explicit PaperCell(int scene) : model(twin::RobotModel::FromUrdfFile(Source("assets/worker/smart5six_worker.urdf"))) {
    twin::WorldSpec spec;
    spec.floor_mesh = Source("assets/meshes/cell/floor.glb");
    spec.human_mesh_dir = Source("assets/meshes/human");
    for (const auto& [name, x, y] : {std::tuple{"ps1", -3.0, 1.8}, {"ps2", -3.0, -1.8}, {"ds", 3.0, 0.0}}) {
      spec.stations.push_back({name, Source("assets/meshes/cell/station.glb"), twin::Translation(x, y, 0.0)});
    }
    spec.loads = {{"load1", Source("assets/meshes/cell/load.glb"), twin::Translation(-3.0, 1.8, 0.85)},
                  {"load2", Source("assets/meshes/cell/load.glb"), twin::Translation(-3.0, -1.8, 0.85)}};
    world = std::make_unique<twin::CellWorld>(model, std::vector<std::string>{"wo1", "wo2", "wo3"}, spec);

    // The workers on their start bases, arms about their seeds (deg).
    const double bases[3][2] = {{-3.0, 3.25}, {-4.2557, 1.075}, {-1.7443, 1.075}};
    const double seeds[3][6] = {{90, 50, -110, 0, -60, 0}, {-150, 50, -110, 0, -60, 0}, {-30, 50, -110, 0, -60, 0}};
    // The operator: at BS1; walking past wo1; reaching into its upper arm.
    twin::OperatorScriptConfig script;
    std::vector<twin::ReachGesture> gestures;
    double t0 = 0.0, t1 = 0.0;
    if (scene == 0) {
      script.start = Eigen::Vector2d(0.5, 4.8);
      script.actions = {{twin::OperatorAction::Kind::kPause, {}, 1.0, 10.0, "work"}};
      t1 = 2.0;
    } else if (scene == 1) {
      script.start = Eigen::Vector2d(-1.2, 4.4);
      script.actions = {{twin::OperatorAction::Kind::kWalk, Eigen::Vector2d(-4.6, 4.0), 1.0, 0.0, "past wo1"}};
      t0 = 1.0;
      t1 = 3.5;
    } else {
      script.start = Eigen::Vector2d(-3.0, 4.25);
      script.actions = {{twin::OperatorAction::Kind::kPause, {}, 1.0, 10.0, "stand"}};
      gestures = {{0.0, 4.0, Eigen::Vector3d(-3.0, 3.55, 1.1)}};
      t0 = 0.6;
      t1 = 3.4;
    }
    const twin::HumanAvatar avatar(script, 1.75, gestures);
    auto ws = model.MakeWorkspace();
    for (int k = 0; k < kFrames; ++k) {
      Frame f;
      const double phase = 2.0 * M_PI * k / kFrames;
      for (int r = 0; r < 3; ++r) {
        Eigen::VectorXd q(8);
        q(0) = bases[r][0];
        q(1) = bases[r][1];
        for (int j = 0; j < 6; ++j) q(2 + j) = seeds[r][j] * M_PI / 180.0 + 0.15 * std::sin(phase + j + r);
        std::vector<Isometry3d> X;
        model.CalcLinkPoses(q, ws.get(), &X);
        f.links.push_back(X);
      }
      f.human = avatar.Pose(t0 + (t1 - t0) * k / kFrames);
      frames.push_back(f);
    }
  }
  // Poses the world as frame k.
  void Pose(int k) {
    const Frame& f = frames[static_cast<size_t>(k % kFrames)];
    for (int r = 0; r < 3; ++r) world->SetRobotLinkPoses(r, f.links[static_cast<size_t>(r)]);
    world->SetHumanPose(f.human);
  }

  struct Frame {
    std::vector<std::vector<Isometry3d>> links;  // [robot][segment]
    twin::HumanPose human;
  };
  twin::RobotModel model;
  std::unique_ptr<twin::CellWorld> world;
  std::vector<Frame> frames;
};

void BM_CellClearance(benchmark::State& state) {
  const auto backend = state.range(0) == 0 ? twin::ClearanceBackend::kFcl : twin::ClearanceBackend::kBullet;
  PaperCell cell(static_cast<int>(state.range(1)));
  twin::CellClearanceQuery query(*cell.world, backend);
  const long exact0 = query.query().pair_queries(), overlap0 = query.query().overlap_queries();
  twin::CellClearance c;
  int k = 0;
  for (auto _ : state) {
    cell.Pose(k++);
    query.Update();
    c = query.Compute();
    benchmark::DoNotOptimize(c.human.distance);
  }
  state.counters["exact"] =
      static_cast<double>(query.query().pair_queries() - exact0) / static_cast<double>(state.iterations());
  state.counters["overlap_path"] =
      static_cast<double>(query.query().overlap_queries() - overlap0) / static_cast<double>(state.iterations());
  cell.Pose(0);
  query.Update();
  c = query.Compute();
  state.counters["clearance_m"] = c.human.distance;
  state.counters["failures"] = static_cast<double>(query.query().failures());
  state.SetLabel(twin::ToString(backend));
}
BENCHMARK(BM_CellClearance)
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->ArgNames({"backend", "scene"})
    ->Unit(benchmark::kMicrosecond);

// The same clearances, every part pair through FCL's narrow phase.
void BM_CellClearanceBruteForce(benchmark::State& state) {
  PaperCell cell(static_cast<int>(state.range(0)));
  auto query = twin::MakeClearanceQuery(twin::ClearanceBackend::kFcl);
  struct Part {
    int world_body, id;
  };
  std::vector<std::vector<Part>> robot_parts(3), load_parts(2);
  std::vector<Part> human_parts, station_parts, all;
  const auto& bodies = cell.world->bodies();
  for (size_t w = 0; w < bodies.size(); ++w) {
    const twin::WorldBody& b = bodies[w];
    if (b.kind == twin::BodyKind::kFloor) continue;
    for (size_t p = 0; p < b.mesh.parts.size(); ++p) {
      const Part part{static_cast<int>(w),
                      query->AddBody(b.name + "#" + std::to_string(p),
                                     {{twin::ConvexShape::Hull(b.mesh.parts[p]), Isometry3d::Identity()}})};
      all.push_back(part);
      if (b.kind == twin::BodyKind::kRobotLink) robot_parts[static_cast<size_t>(b.robot)].push_back(part);
      if (b.kind == twin::BodyKind::kLoad) load_parts[static_cast<size_t>(b.index)].push_back(part);
      if (b.kind == twin::BodyKind::kHuman) human_parts.push_back(part);
      if (b.kind == twin::BodyKind::kStation) station_parts.push_back(part);
    }
  }
  auto minimum = [&](const std::vector<Part>& a, const std::vector<Part>& b) {
    double d = std::numeric_limits<double>::infinity();
    for (const Part& x : a)
      for (const Part& y : b) d = std::min(d, query->ComputePair(x.id, y.id).distance);
    return d;
  };
  long pairs = 0;
  double human = 0.0;
  int k = 0;
  for (auto _ : state) {
    cell.Pose(k++);
    for (const Part& p : all) query->SetPose(p.id, bodies[static_cast<size_t>(p.world_body)].X_WB);
    human = std::numeric_limits<double>::infinity();
    for (const auto* group : {&robot_parts[0], &robot_parts[1], &robot_parts[2], &load_parts[0], &load_parts[1]}) {
      human = std::min(human, minimum(*group, human_parts));
      benchmark::DoNotOptimize(minimum(*group, station_parts));
      pairs += static_cast<long>(group->size() * (human_parts.size() + station_parts.size()));
    }
  }
  state.counters["exact"] = static_cast<double>(pairs) / static_cast<double>(state.iterations());
  cell.Pose(0);
  for (const Part& p : all) query->SetPose(p.id, bodies[static_cast<size_t>(p.world_body)].X_WB);
  human = std::numeric_limits<double>::infinity();
  for (const auto* group : {&robot_parts[0], &robot_parts[1], &robot_parts[2], &load_parts[0], &load_parts[1]}) {
    human = std::min(human, minimum(*group, human_parts));
  }
  state.counters["clearance_m"] = human;
}
BENCHMARK(BM_CellClearanceBruteForce)->Arg(0)->Arg(1)->Arg(2)->ArgName("scene")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
