// Benchmarks of the controller and the kinematics.
//   BM_ControlTick/N      one control tick of the whole cell (N agents, ring
//                         graph, leader safety layer), kinematics given
//   BM_ShieldTick/N/P     the shield's part of a tick, averaged over an encounter
//                         of N workers with P persons
//   BM_Kinematics*        one robot's FK + J + J_dot q_dot (fast path, KDL)
//   BM_SimulationTick/V   one tick of scenarios/paper.yaml (kinematics,
//                         control, world, integration; V = 1: with the
//                         validation stage), no logging
//   BM_WorldTick/T        one world tick (poses + Bullet collision detection)
//                         of the paper cell at its state at t = T s
//   BM_PaperScenario/W/V  the whole paper scenario with its outputs (W = 1:
//                         with the watchers; V = 1: with the validation stage,
//                         FCL clearances); reports real_time_factor and peak RSS
//   BM_RenderFrame, BM_DetectAndFuse   the watchers' frame costs
//   BM_EstimateCovariance/F  the delivered estimate's covariance at the
//                         leader's tick (F = 1: the whole filter predicted
//                         and its block taken; 0: the position block's own prediction)
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "control/cell_controller.h"
#include "control/load_transport_path.h"
#include "runner/run.h"
#include "scenario/scenario.h"
#include "sim/cell_simulation.h"
#include <opencv2/core.hpp>
#include "twin/robot_model.h"
#include "perception/watcher_observer.h"

#ifndef SAFECELL_SOURCE_DIR
#error "SAFECELL_SOURCE_DIR must point at the project root"
#endif

namespace {

using namespace safecell;

std::string Source(const std::string& rel) { return std::string(SAFECELL_SOURCE_DIR) + "/" + rel; }

// A ring of N workers around a load carried along x, with fixed synthetic
// Jacobians (well conditioned) and end-effector poses on the nominal path.
struct RingCell {
  explicit RingCell(int n, control::SafetyMethod method = control::SafetyMethod::kPaper)
      : task(n), graph(n, RingEdges(n)), path(task, Waypoints(), Grasps(n)) {
    std::mt19937_64 rng(1);
    std::normal_distribution<double> g(0.0, 1.0);
    Eigen::VectorXd x0, dx, ddx;
    path.PosesAt(0.0, &x0, &dx, &ddx);
    std::vector<control::AgentMessage> init;
    std::vector<Eigen::VectorXd> postures, weights;
    for (int i = 0; i < n; ++i) {
      control::AgentSensors s;
      s.x = x0.segment<6>(6 * i);
      s.J = Eigen::MatrixXd::Identity(6, 8);
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 8; ++c) s.J(r, c) += 0.3 * g(rng);
      s.Jdot_qdot.setZero();
      s.q = Eigen::VectorXd::Zero(8);
      s.q_dot = Eigen::VectorXd::Zero(8);
      sensors.push_back(s);
      init.push_back(control::MakeInitialAgentState(task, x0, 10.0));
      postures.push_back(Eigen::VectorXd::Zero(8));
      Eigen::VectorXd w = Eigen::VectorXd::Ones(8);
      w.head(2).setZero();
      weights.push_back(w);
    }
    control::CellControllerConfig cfg;
    cfg.gains.local.null_space_gain = 1.0;
    cfg.method = method;
    if (method != control::SafetyMethod::kPaper) {
      cfg.envelope = Envelope(n);
      for (double x : {-3.0, 3.0}) {
        cfg.obstacles.boxes.push_back({Eigen::Vector2d(x, 0.0), Eigen::Vector2d(0.35, 0.35), 0.0, 0.8});
        cfg.obstacles.names.push_back("station");
      }
    }
    controller = std::make_unique<control::CellController>(task, graph, path, cfg, init, postures, weights);
    op[0].p_WO = Eigen::Vector3d(0.0, 4.0, 1.3);
  }
  // The paper cell's envelope shape: per worker a base disc 1.45 m out and
  // an arm capsule to its grasp, plus the load.
  static control::FormationEnvelope Envelope(int n) {
    std::vector<control::EnvelopePart> parts;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * M_PI * i / n;
      const Eigen::Vector2d u(std::cos(a), std::sin(a));
      parts.push_back({"base", 1.45 * u, 1.45 * u, 0.55, 0.0, 1.2, false});
      parts.push_back({"arm", 1.45 * u, 0.5 * u, 0.3, -0.2, 1.0, true});
    }
    parts.push_back({"load", Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), 0.65, -0.15, 0.1, true});
    return control::FormationEnvelope(parts);
  }
  static std::vector<std::pair<int, int>> RingEdges(int n) {
    std::vector<std::pair<int, int>> e;
    for (int i = 0; i < n; ++i) e.emplace_back(i, (i + 1) % n);
    if (n == 2) e.pop_back();
    return e;
  }
  static std::vector<control::LoadWaypoint> Waypoints() {
    return {{Eigen::Vector3d(-3, 0, 1.1), 0.0, 0.0, 1.0}, {Eigen::Vector3d(3, 0, 1.1), 0.3, 10.0, 1.0}};
  }
  static std::vector<control::GraspFrame> Grasps(int n) {
    std::vector<control::GraspFrame> g;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * M_PI * i / n;
      g.push_back({Eigen::Vector3d(0.5 * std::cos(a), 0.5 * std::sin(a), 0.0), Eigen::Vector3d(a, 0.0, 0.0)});
    }
    return g;
  }
  control::TaskFunction task;
  control::CommGraph graph;
  control::LoadTransportPath path;
  std::vector<control::AgentSensors> sensors;
  std::unique_ptr<control::CellController> controller;
  std::vector<control::OperatorEstimate> op = std::vector<control::OperatorEstimate>(1);
};

void BM_ControlTick(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  RingCell cell(n);
  std::vector<Eigen::VectorXd> y;
  control::NullEventSink events;
  long tick = 0;
  for (auto _ : state) {
    const double t = 2.0 + 1e-3 * static_cast<double>(tick % 5000);  // stay inside the move
    cell.controller->Step(tick, t, 1e-3, cell.sensors, cell.op, &y, &events);
    benchmark::DoNotOptimize(y.data());
    ++tick;
  }
  state.counters["workers"] = n;
  state.SetComplexityN(n);
}
BENCHMARK(BM_ControlTick)->Arg(3)->Arg(6)->Arg(12)->Arg(24)->Arg(48)->Unit(benchmark::kMicrosecond)->Complexity();

// The same tick with the protective layer (safety.method: protective); the
// person 4 m beside the path, so the rule is evaluated but does not bind.
void BM_ControlTickProtective(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  RingCell cell(n, control::SafetyMethod::kProtective);
  std::vector<Eigen::VectorXd> y;
  control::NullEventSink events;
  long tick = 0;
  for (auto _ : state) {
    const double t = 2.0 + 1e-3 * static_cast<double>(tick % 5000);
    cell.op[0].t_capture = t;
    cell.controller->Step(tick, t, 1e-3, cell.sensors, cell.op, &y, &events);
    benchmark::DoNotOptimize(y.data());
    ++tick;
  }
  state.counters["workers"] = n;
}
BENCHMARK(BM_ControlTickProtective)->Arg(3)->Arg(6)->Unit(benchmark::kMicrosecond);

// The shield's part of a control tick (Shield::Step alone), averaged over a
// whole encounter: N workers carry the load 6 m along x in 10 s while P
// persons walk at the formation and through it at 1.6 m/s (the first head-on,
// the others from beside), so the ticks include the far ones (one bound
// answers), the verified scaling (intervals, bisection), the failsafe, the
// standstill and the resume. s_per_tick is the mean over the encounter's
// 12,000 ticks.
void BM_ShieldTick(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int persons = static_cast<int>(state.range(1));
  control::TaskFunction task(n);
  control::LoadTransportPath path(task, RingCell::Waypoints(), RingCell::Grasps(n));
  control::SafetyLayerParams params;
  control::Shield shield(path, params, RingCell::Envelope(n));
  control::NullEventSink events;
  std::vector<control::OperatorEstimate> op(static_cast<size_t>(persons));
  const long ticks = 12000;
  const double dt = 1e-3;
  for (auto _ : state) {
    control::Shield s = shield;  // a fresh run each iteration
    for (long k = 0; k < ticks; ++k) {
      const double t = k * dt;
      for (int p = 0; p < persons; ++p) {
        auto& e = op[static_cast<size_t>(p)];
        e.t_capture = t;
        const double y0 = p == 0 ? 0.0 : 3.0 + p;
        const Eigen::Vector2d v = p == 0 ? Eigen::Vector2d(-1.6, 0.0) : Eigen::Vector2d(0.0, -1.6);
        const Eigen::Vector2d start = p == 0 ? Eigen::Vector2d(8.0, y0) : Eigen::Vector2d(0.5 * p, y0);
        e.p_WO.head<2>() = start + v * t;
        e.p_WO.z() = 1.3;
        e.v_WO.head<2>() = v;
      }
      s.Step(t, op, dt, &events);
      benchmark::DoNotOptimize(s.sigma_r().data());
    }
  }
  state.counters["workers"] = n;
  state.counters["persons"] = persons;
  state.counters["s_per_tick"] =
      benchmark::Counter(static_cast<double>(ticks), benchmark::Counter::kIsIterationInvariantRate |
                                                                  benchmark::Counter::kInvert);
}
BENCHMARK(BM_ShieldTick)->Args({3, 1})->Args({5, 2})->Args({3, 0})->Unit(benchmark::kMillisecond);

void BM_KinematicsFast(benchmark::State& state) {
  const auto model = twin::RobotModel::FromUrdfFile(Source("assets/worker/smart5six_worker.urdf"));
  auto ws = model.MakeWorkspace();
  Eigen::VectorXd q = Eigen::VectorXd::Constant(8, 0.3), qd = Eigen::VectorXd::Constant(8, 0.2);
  twin::EndEffectorKinematics k;
  for (auto _ : state) {
    q(0) += 1e-12;
    model.CalcEndEffectorKinematics(q, qd, Eigen::Vector3d::Zero(), ws.get(), &k);
    benchmark::DoNotOptimize(k.Jdot_qdot.data());
  }
}
BENCHMARK(BM_KinematicsFast)->Unit(benchmark::kMicrosecond);

void BM_KinematicsKdlReference(benchmark::State& state) {
  const auto model = twin::RobotModel::FromUrdfFile(Source("assets/worker/smart5six_worker.urdf"));
  auto ws = model.MakeWorkspace();
  Eigen::VectorXd q = Eigen::VectorXd::Constant(8, 0.3), qd = Eigen::VectorXd::Constant(8, 0.2);
  twin::Matrix6X J;
  twin::Vector6 jdq;
  for (auto _ : state) {
    q(0) += 1e-12;
    benchmark::DoNotOptimize(model.CalcEndEffectorPose(q, ws.get()));
    model.CalcReferenceKinematics(q, qd, ws.get(), &J, &jdq);
    benchmark::DoNotOptimize(jdq.data());
  }
}
BENCHMARK(BM_KinematicsKdlReference)->Unit(benchmark::kMicrosecond);

void BM_SimulationTick(benchmark::State& state) {
  auto config = scenario::LoadScenario(Source("scenarios/paper.yaml"));
  config.perception.mode = safecell::scenario::PerceptionMode::kIdeal;  // the watchers have their own benchmarks
  config.validation.enabled = state.range(0) != 0;
  control::NullEventSink events;
  auto sim = std::make_unique<sim::CellSimulation>(config, config.seed, &events);
  for (auto _ : state) {
    sim->Evaluate();
    sim->Advance();
    if (sim->time() > config.duration) {
      state.PauseTiming();
      sim = std::make_unique<sim::CellSimulation>(config, config.seed, &events);
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_SimulationTick)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One world tick of the paper cell (all link, load and body-part poses, then
// Bullet's collision detection), at a few states of the run.
void BM_WorldTick(benchmark::State& state) {
  auto config = scenario::LoadScenario(Source("scenarios/paper.yaml"));
  config.perception.mode = safecell::scenario::PerceptionMode::kIdeal;
  control::NullEventSink events;
  sim::CellSimulation sim(config, config.seed, &events);
  const double t_state = static_cast<double>(state.range(0));
  while (sim.time() < t_state) {
    sim.Evaluate();
    sim.Advance();
  }
  sim.Evaluate();
  for (auto _ : state) sim.UpdateWorld();
  state.counters["bodies"] = static_cast<double>(sim.world()->bodies().size());
  state.counters["t_s"] = t_state;
}
BENCHMARK(BM_WorldTick)->Arg(1)->Arg(8)->Arg(36)->Unit(benchmark::kMicrosecond);

// The watchers: one 640 x 480 frame of the paper cell at t = 8 s (render,
// then render + noise), and detection + fusion of the two views.
std::unique_ptr<sim::CellSimulation> WatcherCell(double t, const std::vector<scenario::FieldOverride>& set = {}) {
  auto config = scenario::LoadScenario(Source("scenarios/paper.yaml"), set);
  config.perception.mode = safecell::scenario::PerceptionMode::kWatchers;
  static control::NullEventSink events;
  auto sim = std::make_unique<sim::CellSimulation>(config, config.seed, &events);
  while (sim->time() < t) {
    sim->Evaluate();
    sim->Advance();
  }
  sim->Evaluate();
  return sim;
}

void BM_RenderFrame(benchmark::State& state) {
  auto sim = WatcherCell(8.0);
  perception::RenderedImage img;
  const bool noisy = state.range(0) != 0;
  long frame = 0;
  for (auto _ : state) sim->watchers()->RenderView(0, noisy, frame++, &img);
  state.counters["noise"] = noisy;
}
BENCHMARK(BM_RenderFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A frame with motion blur (perception/motion_blur.h): the paper cell at
// t = 8 s, she walks at 0.8 m/s; arg 0: the default lighting (about 3 ms
// exposures), 1: a dim cell (500 photons/ms from white, 30 ms exposures).
void BM_RenderFrameBlurred(benchmark::State& state) {
  const bool dim = state.range(0) != 0;
  auto sim = WatcherCell(8.0, dim ? std::vector<scenario::FieldOverride>{{"perception.z_d", "~"},
                                                                          {"perception.sensor.photons_white_per_ms", "500"}}
                                  : std::vector<scenario::FieldOverride>{});
  perception::WatcherObserver& w = *sim->watchers();
  perception::RenderedImage img;
  for (auto _ : state) w.RenderView(0, false, 0, &img);
  state.counters["subframes"] = w.last_blur(0).subframes;
  state.counters["motion_px"] = w.last_blur(0).motion_px;
  state.counters["exposure_ms"] = w.exposure_ms(0);
  state.counters["bodies"] = w.last_blur(0).bodies;
  state.counters["footprint_px"] = w.last_blur(0).footprint.area();
}
BENCHMARK(BM_RenderFrameBlurred)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The same frame drawn as the watchers draw it while tracking: the
// search window round the vest (its box + 24 px, grown by the PSF) and the metering grid.
void BM_RenderFrameWindow(benchmark::State& state) {
  auto sim = WatcherCell(8.0);
  perception::WatcherObserver& w = *sim->watchers();
  perception::RenderedImage whole, img;
  w.RenderView(0, false, 0, &whole);
  const perception::VestDetection vest = perception::VestDetector().Detect(whole.bgr);
  perception::RenderRegion region;
  region.rect = perception::ImageNoise::Footprint(perception::WatcherObserver::SearchWindow(vest),
                                                  w.camera(0).config().psf_sigma_px, whole.bgr.size());
  for (auto _ : state) w.RenderView(0, false, 0, &img, &region);
  state.counters["found"] = vest.found;
}
BENCHMARK(BM_RenderFrameWindow)->Unit(benchmark::kMillisecond);

void BM_DetectAndFuse(benchmark::State& state) {
  auto sim = WatcherCell(8.0);
  perception::RenderedImage a, b;
  sim->watchers()->RenderView(0, true, 0, &a);
  sim->watchers()->RenderView(1, true, 0, &b);
  perception::VestDetector detector;
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  // Arg 0: search the whole images; 1: the watchers' search window round the last detection.
  const bool windowed = state.range(0) != 0;
  const auto first_a = detector.Detect(a.bgr), first_b = detector.Detect(b.bgr);
  const cv::Rect wa = perception::WatcherObserver::SearchWindow(first_a);
  const cv::Rect wb = perception::WatcherObserver::SearchWindow(first_b);
  for (auto _ : state) {
    std::vector<perception::VestDetection> det = {detector.Detect(a.bgr, windowed ? &wa : nullptr),
                                                  detector.Detect(b.bgr, windowed ? &wb : nullptr)};
    benchmark::DoNotOptimize(sim->watchers()->Fuse(sim->time(), det, &p, &R));
  }
}
BENCHMARK(BM_DetectAndFuse)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_EstimateCovariance(benchmark::State& state) {
  // A track after two seconds of a walk, as a pending estimate holds it.
  perception::ChestTracker tracker;
  perception::BiasConsider consider;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 0.01);
  const Eigen::Matrix3d R = 1e-4 * Eigen::Matrix3d::Identity(), B = 0.3 * R;
  for (int k = 0; k <= 60; ++k) {
    const double t = k / 30.0;
    tracker.Update(t, Eigen::Vector3d(1.2 * t + n(rng), 0.4 * t + n(rng), 1.3 + n(rng)), R);
    consider.Update(perception::ChestTracker::Matrix9::Identity(), tracker.gain(), B, 0.04);
  }
  const bool whole = state.range(0) != 0;
  double age = 0.05;
  for (auto _ : state) {
    const double t = tracker.time() + age;
    age = age < 0.083 ? age + 0.001 : 0.05;  // the leader's ticks over one estimate's age
    if (whole) {
      perception::ChestTracker::Vector9 x;
      perception::ChestTracker::Matrix9 P;
      tracker.PredictTo(t, &x, &P);
      benchmark::DoNotOptimize(P);
    } else {
      benchmark::DoNotOptimize(perception::WatcherObserver::EstimateCovariance(tracker, consider, t));
    }
  }
}
BENCHMARK(BM_EstimateCovariance)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_PaperScenario(benchmark::State& state) {
  auto config = scenario::LoadScenario(Source("scenarios/paper.yaml"));
  config.perception.mode = state.range(0) ? safecell::scenario::PerceptionMode::kWatchers : safecell::scenario::PerceptionMode::kIdeal;
  config.validation.enabled = state.range(1) != 0;
  config.perception.render_windows = state.range(2) != 0;  // 0: every watcher frame drawn whole (the numbers are the same)
  config.perception.sensor.motion_blur = state.range(4) != 0;  // 0: no motion blur (what it costs)

  const auto dir = std::filesystem::temp_directory_path() / "safecell_bench_paper";
  runner::RunSummary s;
  for (auto _ : state) {
    runner::RunOptions opt;
    opt.out_dir = dir.string();
    opt.parallel_cameras = state.range(3) != 0;  // 0: the cameras one after another (one core)
    s = runner::RunScenario(config, opt);
  }
  std::filesystem::remove_all(dir);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["real_time_factor"] = s.real_time_factor;
  state.counters["simulated_s"] = s.duration_s;
  state.counters["peak_rss_MB"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
  state.counters["watchers"] = static_cast<double>(state.range(0));
  state.counters["validation"] = static_cast<double>(state.range(1));
  state.counters["render_windows"] = static_cast<double>(state.range(2));
  state.counters["parallel_cameras"] = static_cast<double>(state.range(3));
  state.counters["motion_blur"] = static_cast<double>(state.range(4));
  state.counters["clearance_queries"] = static_cast<double>(s.clearance.ticks_checked);
}
// Args: watchers, validation, render_windows, parallel_cameras, motion_blur.
BENCHMARK(BM_PaperScenario)
    ->Args({0, 0, 1, 1, 1})
    ->Args({0, 1, 1, 1, 1})
    ->Args({1, 0, 0, 1, 1})
    ->Args({1, 0, 1, 1, 1})
    ->Args({1, 1, 0, 1, 1})
    ->Args({1, 1, 1, 1, 1})
    ->Args({1, 1, 1, 1, 0})
    ->Args({1, 1, 0, 0, 1})
    ->Args({1, 1, 1, 0, 1})
    ->Args({1, 1, 1, 0, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
