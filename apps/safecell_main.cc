// safecell: the command-line program.
//   safecell run SCENARIO --out DIR [--seed N] [--duration T] [--report]
//   safecell report RUN_DIR
//   safecell validate SCENARIO
//   safecell config SCENARIO
//   safecell sweep SCENARIO --runs K --vary PATH=LO:HI --out DIR
//   safecell calibrate SCENARIO --walks K --out DIR
//   safecell snapshot, render, coverage, fields (kUsage below says each)
// Exit status: 0 success, 1 the run failed, 2 bad input (usage, scenario, model).

#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "runner/coverage.h"
#include "safecell_build_info.h"
#include "runner/render.h"
#include "runner/run.h"
#include "scenario/scenario.h"
#include "sim/cell_simulation.h"
#include "runner/snapshot.h"
#include "twin/cell_world.h"
#include "twin/mesh.h"
#include "twin/robot_model.h"
#include "runner/run_folder.h"
#include "sweep/calibrate.h"
#include "sweep/sweep.h"
#include "scenario/field_bounds.h"
#include "validation/report.h"

namespace {

constexpr const char* kUsage =
    "usage: (safecell --version: the version, the git commit and the build type)\n"
    "  (run, validate, config, snapshot and render take --set PATH=VALUE, any number of times:\n"
    "   a field in the scenario's own key path, e.g. --set operator.script[5].speed=1.4)\n"
    "  safecell run SCENARIO --out DIR [--seed N] [--duration T] [--perception ideal|watchers] [--report]\n"
    "      runs SCENARIO (YAML) headless and writes DIR/timeseries.csv, DIR/events.csv,\n"
    "      DIR/summary.json (summary.json last: a run is complete when it exists);\n"
    "      --report then writes the safety report DIR/report.html (as `safecell report DIR`)\n"
    "  safecell report RUN_DIR\n"
    "      writes RUN_DIR/report.html from a finished run: verdict, criteria, figures (gnuplot-nox),\n"
    "      one self-contained file to read and forward\n"
    "  safecell snapshot SCENARIO --time T --out FILE\n"
    "      exports the posed cell at time T (s) as FILE: .glb (glTF 2.0), .gltf, .obj or .dae\n"
    "  safecell render SCENARIO --out DIR --times T1,T2,... [--video [--duration T]]\n"
    "      writes each watcher's image at those times (and mask, depth, detection overlay);\n"
    "      --video also writes each watcher's run (or its first T s) as DIR/NAME.avi\n"
    "  safecell validate SCENARIO\n"
    "      checks SCENARIO and lists every problem with its field path\n"
    "  safecell config SCENARIO\n"
    "      prints SCENARIO as it would run (its `base:` resolved, every --set applied)\n"
    "  safecell sweep SCENARIO --runs K --vary PATH=LO:HI [--vary ...] --out DIR [--seed S] [--jobs J]\n"
    "                 [--design uniform|lhs] [--perception ideal|watchers] [--duration T] [--keep-series]\n"
    "      K runs with the varied fields sampled (seeded), in parallel; DIR/sweep.csv (a row a run, with the\n"
    "      command that replays it), DIR/sweep.html, DIR/runs/NNNN/; rerun the same command to resume.\n"
    "      Under `mpirun -np R safecell sweep ...` the runs are spread over the ranks\n"
    "  safecell calibrate SCENARIO --walks K --out DIR [--seed S] [--jobs J] [--target P] [--duration T]\n"
    "      K seeded random walks (SCENARIO's operator.random_walk, its seed drawn) with the watchers: the\n"
    "      distribution of the position error over sigma (DIR/error_over_sigma.csv), its map over the floor\n"
    "      (DIR/floor_map.png, .csv) and DIR/calibration.json: k, the least inflation with at most P (1e-4) of\n"
    "      tracked ticks over k sigma; a scenario takes it as Z_d with perception.z_d.calibration: FILE\n"
    "  safecell coverage SCENARIO --out DIR [--cell M] [--detection-noise PX]\n"
    "      maps where the watchers see a standing person (DIR/coverage.png, DIR/coverage.json): how many\n"
    "      watchers see her vest at each floor point (stations and occluders occlude), and the expected position error\n"
    "      there from the rays' geometry and the detection noise (default 0.5 px; grid 0.1 m)\n"
    "  safecell fields\n"
    "      prints the bounds of every numeric scenario field (docs/SCENARIO_FIELDS.md)\n";

int Usage(const std::string& problem) {
  std::cerr << "safecell: " << problem << "\n" << kUsage;
  return 2;
}

bool ParseU64(const std::string& s, std::uint64_t* out) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return false;
  try {
    *out = std::stoull(s);
  } catch (...) {
    return false;
  }
  return true;
}

bool ParseDouble(const std::string& s, double* out) {
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(*out);  // inf and nan are no number of seconds
}

// A command line: one SCENARIO and options, `valued` ones taking a value;
// `--set PATH=VALUE` may be given any number of times.
struct Args {
  std::string scenario;
  std::map<std::string, std::string> values;
  std::set<std::string> switches;
  std::vector<std::string> sets, varies;

  std::vector<safecell::scenario::FieldOverride> Overrides() const {
    std::vector<safecell::scenario::FieldOverride> out;
    for (const std::string& s : sets) out.push_back(safecell::scenario::ParseOverride(s));
    return out;
  }
};

// Returns "" or what is wrong with the command line.
std::string ParseArgs(const std::vector<std::string>& args, const std::set<std::string>& valued,
                      const std::set<std::string>& switches, Args* out, bool vary = false) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--set") {
      if (i + 1 >= args.size()) return "--set needs PATH=VALUE (e.g. --set network.drop_probability=0.1)";
      out->sets.push_back(args[++i]);
    } else if (vary && a == "--vary") {
      if (i + 1 >= args.size()) return "--vary needs PATH=LO:HI (e.g. --vary operator.script[5].speed=0.8:2.0)";
      out->varies.push_back(args[++i]);
    } else if (valued.count(a)) {
      if (i + 1 >= args.size()) return a + " needs a value";
      if (out->values.count(a)) return a + " given twice";
      out->values[a] = args[++i];
    } else if (switches.count(a)) {
      out->switches.insert(a);
    } else if (!a.empty() && a[0] == '-') {
      return "unknown option '" + a + "'";
    } else if (out->scenario.empty()) {
      out->scenario = a;
    } else {
      return "more than one scenario given ('" + out->scenario + "', '" + a + "')";
    }
  }
  return out->scenario.empty() ? "a SCENARIO file is needed" : "";
}

void PrintReport(const safecell::validation::ReportInfo& info) {
  std::printf("safecell: wrote %s: verdict %s, %d images", info.html.c_str(), info.verdict.c_str(), info.images);
  if (!info.not_recorded.empty()) std::printf(", %zu items not recorded (listed in the page)", info.not_recorded.size());
  std::printf("\n");
}

int Run(const std::vector<std::string>& args) {
  Args a;
  const std::string problem = ParseArgs(args, {"--out", "--seed", "--duration", "--perception"}, {"--report"}, &a);
  if (!problem.empty()) return Usage("run: " + problem);
  safecell::runner::RunOptions opt;
  if (!a.values.count("--out")) return Usage("run needs --out DIR");
  opt.out_dir = a.values["--out"];
  if (a.values.count("--seed")) {
    std::uint64_t seed = 0;
    if (!ParseU64(a.values["--seed"], &seed)) return Usage("--seed needs a non-negative integer");
    opt.seed = seed;
  }
  if (a.values.count("--duration")) {
    double d = 0.0;
    if (!ParseDouble(a.values["--duration"], &d) || !(d > 0.0)) return Usage("--duration needs a positive number of seconds");
    opt.duration = d;
  }
  if (a.values.count("--perception")) {
    const std::string& p = a.values["--perception"];
    if (p != "ideal" && p != "watchers") return Usage("--perception needs 'ideal' or 'watchers'");
    opt.perception = p;
  }
  opt.progress = true;

  const auto config = safecell::scenario::LoadScenario(a.scenario, a.Overrides());
  const auto s = safecell::runner::RunScenario(config, opt);
  std::printf("safecell: ran '%s' (seed %llu) for %.2f s simulated in %.2f s wall (%.0fx real time)\n",
              s.scenario.c_str(), static_cast<unsigned long long>(s.seed), s.duration_s, s.wall_time_s,
              s.real_time_factor);
  for (const auto& p : s.phases) std::printf("  %-9s %7.3f s -> %7.3f s\n", p.state.c_str(), p.t_start, p.t_end);
  std::printf("  f_min %.3f, min f %.4f (scaling: %.6f), task %s", s.f_min, s.f_min_observed,
              s.f_min_observed_scaling, s.task_completed ? "completed" : "NOT completed");
  if (s.completion_time_s >= 0.0) {
    std::printf(" at %.2f s (nominal %.2f s, started at %.2f s)", s.completion_time_s, s.nominal_completion_time_s,
                s.task_start_s);
  }
  std::printf("\n  task error final %.2e, observer error %.2e -> %.2e\n", s.task_error_final,
              s.observer_error_initial, s.observer_error_final);
  std::printf("  gain condition (15): k_sigma = %.3g %s k_o lambda_L / (2 N^2) = %.3g (lambda_L = %.4f)%s\n",
              s.gain_condition.k_sigma, s.gain_condition.satisfied ? "<" : ">=", s.gain_condition.bound,
              s.gain_condition.lambda_L, s.gain_condition.satisfied ? "" : ": not satisfied (sufficient only)");
  if (s.world_enabled) {
    std::printf("  contacts:");
    for (const auto& [kind, n] : s.contacts) {
      if (kind == "robot-human" || kind == "load-human") {
        std::printf(" %s %ld (critical %ld)", kind.c_str(), n.count, n.critical);
      } else {
        std::printf(" %s %ld", kind.c_str(), n.count);
      }
    }
    std::printf("\n");
  }
  if (s.perception.mode == "watchers") {
    std::printf("  perception (watchers): position RMSE %.3f m (max %.3f), velocity RMSE %.3f m/s, mean latency %.3f s, "
                "lost %.2f s\n",
                s.perception.position_rmse(), s.perception.max_position_error, s.perception.velocity_rmse(),
                s.perception.mean_latency(), s.perception.lost_s);
    for (const auto& [name, c] : s.perception.cameras) {
      if (c.dropped + c.dark + c.frozen == 0) continue;
      std::printf("  watcher %s: blind %.2f s (%ld frames dropped, %ld dark), frozen %.2f s\n", name.c_str(), c.blind_s,
                  c.dropped, c.dark, c.frozen_s);
    }
    if (s.perception.link_dropped > 0) {
      std::printf("  link to the leader: %ld of %ld estimates lost\n", s.perception.link_dropped, s.perception.link_sent);
    }
  }
  std::printf("  outputs: %s/{timeseries.csv,events.csv,summary.json}\n", opt.out_dir.c_str());
  if (a.switches.count("--report")) {
    try {
      PrintReport(safecell::validation::WriteReport(opt.out_dir));
    } catch (const std::exception& e) {
      std::cerr << "safecell: the run finished and its outputs are complete in " << opt.out_dir
                << ", but the report failed: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}

// safecell report RUN_DIR: exit 2 when RUN_DIR holds no finished run, 1 when
// the report cannot be drawn (gnuplot missing) or written.
int Report(const std::vector<std::string>& args) {
  if (args.size() != 1 || (!args[0].empty() && args[0][0] == '-')) return Usage("report needs exactly one RUN_DIR");
  try {
    PrintReport(safecell::validation::WriteReport(args[0]));
  } catch (const safecell::validation::ReportInputError& e) {
    std::cerr << "safecell: report: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "safecell: report failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int Snapshot(const std::vector<std::string>& args) {
  Args a;
  const std::string problem = ParseArgs(args, {"--time", "--out"}, {}, &a);
  if (!problem.empty()) return Usage("snapshot: " + problem);
  double time = -1.0;
  if (!a.values.count("--time") || !ParseDouble(a.values["--time"], &time) || time < 0.0) {
    return Usage("snapshot needs --time T, a non-negative number of seconds");
  }
  if (!a.values.count("--out")) return Usage("snapshot needs --out FILE");
  const std::string out = a.values["--out"];
  const auto config = safecell::scenario::LoadScenario(a.scenario, a.Overrides());
  const auto info = safecell::runner::WriteSnapshot(config, time, out);
  std::printf("safecell: wrote %s: the cell at t = %.3f s, %d bodies, %ld triangles\n", out.c_str(), info.time,
              info.bodies, info.triangles);
  return 0;
}

int Render(const std::vector<std::string>& args) {
  Args a;
  const std::string problem = ParseArgs(args, {"--out", "--times", "--duration"}, {"--video"}, &a);
  if (!problem.empty()) return Usage("render: " + problem);
  safecell::runner::RenderRequest req;
  req.video = a.switches.count("--video") > 0;
  if (!a.values.count("--out")) return Usage("render needs --out DIR");
  req.out_dir = a.values["--out"];
  if (a.values.count("--times")) {
    std::stringstream list(a.values["--times"]);
    for (std::string item; std::getline(list, item, ',');) {
      double t = 0.0;
      if (!ParseDouble(item, &t)) return Usage("--times needs numbers separated by commas");
      req.times.push_back(t);
    }
  }
  if (a.values.count("--duration") &&
      (!ParseDouble(a.values["--duration"], &req.video_duration) || !(req.video_duration > 0.0))) {
    return Usage("--duration needs a positive number of seconds (how much of the run --video records)");
  }
  if (req.times.empty() && !req.video) return Usage("render needs --times T1,T2,... or --video");
  const auto config = safecell::scenario::LoadScenario(a.scenario, a.Overrides());
  const auto files = safecell::runner::RenderWatchers(config, req);
  std::printf("safecell: wrote %zu files to %s\n", files.size(), req.out_dir.c_str());
  return 0;
}

// safecell coverage SCENARIO --out DIR [--cell M] [--detection-noise PX]
int Coverage(const std::vector<std::string>& args) {
  Args a;
  const std::string problem = ParseArgs(args, {"--out", "--cell", "--detection-noise"}, {}, &a);
  if (!problem.empty()) return Usage("coverage: " + problem);
  safecell::runner::CoverageRequest req;
  if (!a.values.count("--out")) return Usage("coverage needs --out DIR");
  req.out_dir = a.values["--out"];
  if (a.values.count("--cell") && (!ParseDouble(a.values["--cell"], &req.cell_m) || !(req.cell_m >= 0.01 && req.cell_m <= 1.0))) {
    return Usage("--cell needs the grid spacing in metres, in [0.01, 1]");
  }
  if (a.values.count("--detection-noise") &&
      (!ParseDouble(a.values["--detection-noise"], &req.detection_std_px) || !(req.detection_std_px > 0.0))) {
    return Usage("--detection-noise needs the vest centroid's noise in pixels (> 0)");
  }
  const auto config = safecell::scenario::LoadScenario(a.scenario, a.Overrides());
  const auto s = safecell::runner::WriteCoverage(config, req);
  std::printf("safecell: coverage of '%s' on a %d x %d grid: %.1f %% of the floor seen by two or more watchers, "
              "%.1f %% by one, %.1f %% by none; expected error median %.3f m, 95 %% %.3f m; along her walks %.1f %% "
              "two views, mean error %.3f m\n  outputs: %s/{coverage.png,coverage.json}\n",
              a.scenario.c_str(), s.nx, s.ny, 100 * s.fraction_two_plus, 100 * s.fraction_one, 100 * s.fraction_none,
              s.error_p50, s.error_p95, 100 * s.path_fraction_two_plus, s.path_error_mean, req.out_dir.c_str());
  return 0;
}

int Validate(const std::vector<std::string>& args) {
  Args a;
  const std::string problem = ParseArgs(args, {}, {}, &a);
  if (!problem.empty()) return Usage("validate: " + problem);
  const auto config = safecell::scenario::LoadScenario(a.scenario, a.Overrides());
  // Building the cell checks what the YAML alone cannot (URDF, reachability).
  safecell::control::NullEventSink events;
  safecell::sim::CellSimulation sim(config, config.seed, &events);
  std::printf("safecell: '%s' is valid (%zu workers, %zu waypoints, nominal task %.2f s)\n", a.scenario.c_str(),
              config.workers.size(), config.waypoints.size(), sim.path().final_s());
  // What a Z_d calibration of this cell records (perception.z_d.calibration).
  std::printf("  watchers' fingerprint %s; Z_d = max(%.3f m, %.2f sigma)%s\n", config.perception_fingerprint.c_str(),
              config.validation.ssm.position_uncertainty, config.validation.ssm.uncertainty_sigmas,
              config.validation.ssm.z_d_source.empty() ? " (declared)"
                                                       : (" (k from " + config.validation.ssm.z_d_source + ")").c_str());
  return 0;
}

// safecell sweep SCENARIO --runs K --vary PATH=LO:HI ... --out DIR: exit 2
// on a wrong command line, 1 when a run failed (a row with its error).
int Sweep(const std::vector<std::string>& args) {
  Args a;
  const std::string problem =
      ParseArgs(args, {"--runs", "--seed", "--jobs", "--design", "--out", "--perception", "--duration"},
                {"--keep-series"}, &a, /*vary=*/true);
  if (!problem.empty()) return Usage("sweep: " + problem);
  safecell::sweep::SweepSpec spec;
  spec.scenario = a.scenario;
  spec.sets = a.sets;
  for (const std::string& s : a.sets) safecell::scenario::ParseOverride(s);  // PATH=VALUE, else exit 2
  std::uint64_t n = 0;
  if (!a.values.count("--runs") || !ParseU64(a.values["--runs"], &n) || n < 1 || n > 1000000) {
    return Usage("sweep needs --runs K, a whole number in 1..1000000");
  }
  spec.runs = static_cast<int>(n);
  if (!a.values.count("--out")) return Usage("sweep needs --out DIR");
  spec.out_dir = a.values["--out"];
  if (a.values.count("--seed") && !ParseU64(a.values["--seed"], &spec.seed)) {
    return Usage("--seed needs a non-negative integer");
  }
  if (a.values.count("--jobs")) {
    if (!ParseU64(a.values["--jobs"], &n) || n < 1 || n > 1024) return Usage("--jobs needs a whole number in 1..1024");
    spec.jobs = static_cast<int>(n);
  }
  if (a.values.count("--design")) {
    spec.design = a.values["--design"];
    if (spec.design != "uniform" && spec.design != "lhs") return Usage("--design needs 'uniform' or 'lhs'");
  }
  if (a.values.count("--perception")) {
    const std::string& p = a.values["--perception"];
    if (p != "ideal" && p != "watchers") return Usage("--perception needs 'ideal' or 'watchers'");
    spec.perception = p;
  }
  if (a.values.count("--duration")) {
    double d = 0.0;
    if (!ParseDouble(a.values["--duration"], &d) || !(d > 0.0)) return Usage("--duration needs a positive number of seconds");
    spec.duration = d;
  }
  spec.keep_series = a.switches.count("--keep-series") > 0;
  try {
    for (const std::string& v : a.varies) spec.vary.push_back(safecell::sweep::ParseVary(v));
    // The scenario with every field set and each varied field at its low end
    // must load: a wrong path or type is found before any run starts.
    std::vector<safecell::scenario::FieldOverride> probe = a.Overrides();
    for (const auto& v : spec.vary) probe.push_back({v.path, safecell::sweep::FormatValue(v, v.lo)});
    safecell::scenario::LoadScenario(spec.scenario, probe);
#ifdef SAFECELL_HAVE_MPI
    if (safecell::sweep::LaunchedByMpi()) return safecell::sweep::RunSweepMpi(spec);
#endif
    return safecell::sweep::RunSweep(spec);
  } catch (const safecell::sweep::SweepError& e) {
    std::cerr << "safecell: sweep: " << e.what() << "\n";
    return 2;
  }
}

// safecell calibrate SCENARIO --walks K --out DIR: exit 2 on a wrong command
// line, 1 when a walk failed.
int Calibrate(const std::vector<std::string>& args) {
  Args a;
  const std::string problem =
      ParseArgs(args, {"--walks", "--seed", "--jobs", "--out", "--target", "--duration"}, {}, &a);
  if (!problem.empty()) return Usage("calibrate: " + problem);
  safecell::sweep::CalibrateSpec spec;
  spec.scenario = a.scenario;
  spec.sets = a.sets;
  std::uint64_t n = 0;
  if (!a.values.count("--walks") || !ParseU64(a.values["--walks"], &n) || n < 1 || n > 100000) {
    return Usage("calibrate needs --walks K, a whole number in 1..100000 (100 gives k at 1e-4 to about 0.1 sigma)");
  }
  spec.walks = static_cast<int>(n);
  if (!a.values.count("--out")) return Usage("calibrate needs --out DIR");
  spec.out_dir = a.values["--out"];
  if (a.values.count("--seed") && !ParseU64(a.values["--seed"], &spec.seed)) {
    return Usage("--seed needs a non-negative integer");
  }
  if (a.values.count("--jobs")) {
    if (!ParseU64(a.values["--jobs"], &n) || n < 1 || n > 1024) return Usage("--jobs needs a whole number in 1..1024");
    spec.jobs = static_cast<int>(n);
  }
  if (a.values.count("--target") &&
      (!ParseDouble(a.values["--target"], &spec.target) || !(spec.target > 0.0 && spec.target < 1.0))) {
    return Usage("--target needs the share of tracked ticks k may leave over, in (0, 1) (default 1e-4)");
  }
  if (a.values.count("--duration")) {
    double d = 0.0;
    if (!ParseDouble(a.values["--duration"], &d) || !(d > 0.0)) return Usage("--duration needs a positive number of seconds");
    spec.duration = d;
  }
  try {
    int status = 0;
    const auto f = safecell::sweep::RunCalibration(spec, &status);
    if (status != 0) {
      std::cerr << "safecell: calibrate: a walk failed (its row in " << spec.out_dir
                << "/walks/sweep.csv says why); no calibration written\n";
      return status;
    }
    std::printf("safecell: calibration of '%s' over %ld walks, %ld tracked ticks: Z_d = max(%.2f m, k sigma) with "
                "k = %.2f (the 95 %% bound over walks; %ld ticks over it, in %d walks); the pooled ticks alone give "
                "k = %.2f at %.0e (k sigma without the floor: %.2f); the declared k = %.1f leaves %.1e over; error "
                "over sigma: median %.2f, 99.9 %% %.2f, max %.2f\n  outputs: %s/{calibration.json,"
                "error_over_sigma.csv,floor_map.png,floor_map.csv,walks/}\n",
                spec.scenario.c_str(), f.walks, f.tracked_ticks, f.z_d_floor, f.k, f.ticks_over_k, f.walks_over_k,
                f.k_point, spec.target, f.k_sigma_only, f.declared_k, f.exceedance_at_declared, f.median, f.q999,
                f.max, spec.out_dir.c_str());
    return 0;
  } catch (const safecell::sweep::SweepError& e) {
    std::cerr << "safecell: calibrate: " << e.what() << "\n";
    return 2;
  }
}

// safecell config SCENARIO [--set ...]: the scenario as it would run.
int Config(const std::vector<std::string>& args) {
  Args a;
  const std::string problem = ParseArgs(args, {}, {}, &a);
  if (!problem.empty()) return Usage("config: " + problem);
  std::cout << safecell::scenario::LoadScenario(a.scenario, a.Overrides()).resolved_text;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "-h" || args[0] == "--help") {
    std::cout << kUsage;
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    const std::string commit = SAFECELL_BUILD_COMMIT;
    std::printf("safecell %s (commit %s, %s build)\n", SAFECELL_BUILD_VERSION,
                commit.empty() ? "unknown: built without git" : commit.c_str(), SAFECELL_BUILD_TYPE);
    return 0;
  }
  const std::string cmd = args[0];
  args.erase(args.begin());
  try {
    if (cmd == "run") return Run(args);
    if (cmd == "validate") return Validate(args);
    if (cmd == "config") return Config(args);
    if (cmd == "sweep") return Sweep(args);
    if (cmd == "snapshot") return Snapshot(args);
    if (cmd == "render") return Render(args);
    if (cmd == "coverage") return Coverage(args);
    if (cmd == "calibrate") return Calibrate(args);
    if (cmd == "report") return Report(args);
    if (cmd == "fields") {
      if (!args.empty()) return Usage("fields takes no arguments");
      std::cout << safecell::scenario::FieldBoundsMarkdown();
      return 0;
    }
    return Usage("unknown command '" + cmd + "'");
  } catch (const safecell::scenario::ScenarioError& e) {
    std::cerr << "safecell: " << e.what() << "\n";
    return 2;
  } catch (const safecell::twin::MeshError& e) {
    std::cerr << "safecell: " << e.what() << "\n";
    return 2;
  } catch (const safecell::twin::ModelError& e) {
    std::cerr << "safecell: " << e.what() << "\n";
    return 2;
  } catch (const safecell::runner::OutputFolderError& e) {
    std::cerr << "safecell: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "safecell: run failed: " << e.what() << "\n";
    return 1;
  }
}
