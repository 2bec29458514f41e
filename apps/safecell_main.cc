// safecell: the command-line program (CLI11). Each verb is a subcommand with
// its own options, types and defaults; `safecell VERB --help` prints them,
// `safecell --version` the version, the commit and the build type, and a
// wrong command line names the option and shows that verb's usage only.
//   run, report, validate, config, sweep, calibrate, snapshot, render,
//   coverage, fields, completion (a bash completion script)
// Exit status: 0 success, 1 the run failed, 2 bad input (usage, scenario, model).

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "runner/coverage.h"
#include "runner/render.h"
#include "runner/run.h"
#include "runner/run_folder.h"
#include "runner/snapshot.h"
#include "safecell_build_info.h"
#include "scenario/field_bounds.h"
#include "scenario/scenario.h"
#include "sim/cell_simulation.h"
#include "sweep/calibrate.h"
#include "sweep/sweep.h"
#include "twin/cell_world.h"
#include "twin/mesh.h"
#include "twin/robot_model.h"
#include "validation/report.h"

namespace {

namespace sc = safecell;

std::string VersionText() {
  const std::string commit = SAFECELL_BUILD_COMMIT;
  return std::string("safecell ") + SAFECELL_BUILD_VERSION + " (commit " +
         (commit.empty() ? std::string("unknown: built without git") : commit) + ", " + SAFECELL_BUILD_TYPE +
         " build)";
}

// A usage error found after parsing: the verb's message and its usage only.
int Usage(const CLI::App& verb, const std::string& problem) {
  std::cerr << "safecell " << verb.get_name() << ": " << problem << "\n\n" << verb.help("safecell");
  return 2;
}

// The options every scenario verb takes.
struct ScenarioArgs {
  std::string scenario;
  std::vector<std::string> sets;
  void Add(CLI::App* verb) {
    verb->add_option("SCENARIO", scenario, "the scenario file (YAML), e.g. scenarios/paper.yaml")->required();
    verb->add_option("--set", sets,
                     "PATH=VALUE: a field in the scenario's own key path, any number of times "
                     "(e.g. --set operator.script[5].speed=1.4)")
        ->type_name("PATH=VALUE");
  }
  std::vector<sc::scenario::FieldOverride> Overrides() const {
    std::vector<sc::scenario::FieldOverride> out;
    for (const std::string& s : sets) out.push_back(sc::scenario::ParseOverride(s));
    return out;
  }
  sc::scenario::ScenarioConfig Load() const { return sc::scenario::LoadScenario(scenario, Overrides()); }
};

const CLI::Validator kPerception = CLI::IsMember({"ideal", "watchers"});
// A finite number above (or from) zero, said in a sentence (CLI11's own
// range check prints the largest double).
CLI::Validator FiniteFrom(bool strict) {
  return CLI::Validator(
      [strict](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool ok = !text.empty() && end && *end == '\0' && std::isfinite(v) && (strict ? v > 0.0 : v >= 0.0);
        return ok ? std::string() : "'" + text + "' is not a finite number " + (strict ? "> 0" : ">= 0");
      },
      strict ? "POSITIVE" : "NON-NEGATIVE");
}
const CLI::Validator kPositive = FiniteFrom(true);
const CLI::Validator kNonNegative = FiniteFrom(false);

void PrintReport(const sc::validation::ReportInfo& info) {
  std::printf("safecell: wrote %s: verdict %s, %d images", info.html.c_str(), info.verdict.c_str(), info.images);
  if (!info.not_recorded.empty()) std::printf(", %zu items not recorded (listed in the page)", info.not_recorded.size());
  std::printf("\n");
}

// ---- run ----
struct RunArgs : ScenarioArgs {
  std::string out;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;
  std::optional<std::string> perception;
  bool report = false;
};

CLI::App* AddRun(CLI::App& app, RunArgs* a) {
  CLI::App* v = app.add_subcommand("run", "runs SCENARIO headless to its end and writes DIR/timeseries.csv, "
                                          "DIR/events.csv, DIR/summary.json (last: a run is complete when it exists)");
  a->Add(v);
  v->add_option("--out", a->out, "the run's folder (replaced whole when the run completes)")->required();
  v->add_option("--seed", a->seed, "the seed of every noise (default: the scenario's)");
  v->add_option("--duration", a->duration, "seconds to simulate (default: the scenario's)")->check(kPositive);
  v->add_option("--perception", a->perception, "the leader's estimate: the watchers' or the truth (default: the "
                                               "scenario's perception.mode)")
      ->check(kPerception);
  v->add_flag("--report", a->report, "then write the safety report DIR/report.html (as `safecell report DIR`)");
  return v;
}

int Run(const RunArgs& a) {
  sc::runner::RunOptions opt;
  opt.out_dir = a.out;
  opt.seed = a.seed;
  opt.duration = a.duration;
  opt.perception = a.perception;
  opt.progress = true;
  const auto config = a.Load();
  const auto s = sc::runner::RunScenario(config, opt);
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
  if (a.report) {
    try {
      PrintReport(sc::validation::WriteReport(opt.out_dir));
    } catch (const std::exception& e) {
      std::cerr << "safecell: the run finished and its outputs are complete in " << opt.out_dir
                << ", but the report failed: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}

// ---- report: exit 2 when RUN_DIR holds no finished run, 1 when the report
// cannot be drawn (gnuplot missing) or written ----
int Report(const std::string& dir) {
  try {
    PrintReport(sc::validation::WriteReport(dir));
  } catch (const sc::validation::ReportInputError& e) {
    std::cerr << "safecell: report: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "safecell: report failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// ---- snapshot ----
struct SnapshotArgs : ScenarioArgs {
  double time = 0.0;
  std::string out;
};

int Snapshot(const SnapshotArgs& a) {
  const auto config = a.Load();
  const auto info = sc::runner::WriteSnapshot(config, a.time, a.out);
  std::printf("safecell: wrote %s: the cell at t = %.3f s, %d bodies, %ld triangles\n", a.out.c_str(), info.time,
              info.bodies, info.triangles);
  return 0;
}

// ---- render ----
struct RenderArgs : ScenarioArgs {
  std::string out;
  std::vector<double> times;
  bool video = false;
  std::optional<double> duration;
};

int Render(const CLI::App& verb, const RenderArgs& a) {
  if (a.times.empty() && !a.video) return Usage(verb, "give --times T1,T2,... or --video");
  sc::runner::RenderRequest req;
  req.out_dir = a.out;
  req.times = a.times;
  req.video = a.video;
  if (a.duration) req.video_duration = *a.duration;
  const auto config = a.Load();
  const auto files = sc::runner::RenderWatchers(config, req);
  std::printf("safecell: wrote %zu files to %s\n", files.size(), req.out_dir.c_str());
  return 0;
}

// ---- coverage ----
struct CoverageArgs : ScenarioArgs {
  sc::runner::CoverageRequest req;
};

int Coverage(const CoverageArgs& a) {
  const auto config = a.Load();
  const auto s = sc::runner::WriteCoverage(config, a.req);
  std::printf("safecell: coverage of '%s' on a %d x %d grid: %.1f %% of the floor seen by two or more watchers, "
              "%.1f %% by one, %.1f %% by none; expected error median %.3f m, 95 %% %.3f m; along her walks %.1f %% "
              "two views, mean error %.3f m\n  outputs: %s/{coverage.png,coverage.json}\n",
              a.scenario.c_str(), s.nx, s.ny, 100 * s.fraction_two_plus, 100 * s.fraction_one, 100 * s.fraction_none,
              s.error_p50, s.error_p95, 100 * s.path_fraction_two_plus, s.path_error_mean, a.req.out_dir.c_str());
  return 0;
}

// ---- validate: building the cell checks what the YAML alone cannot (URDF, reachability) ----
int Validate(const ScenarioArgs& a) {
  const auto config = a.Load();
  sc::control::NullEventSink events;
  sc::sim::CellSimulation sim(config, config.seed, &events);
  std::printf("safecell: '%s' is valid (%zu workers, %zu waypoints, nominal task %.2f s)\n", a.scenario.c_str(),
              config.workers.size(), config.waypoints.size(), sim.path().final_s());
  // What a Z_d calibration of this cell records (perception.z_d.calibration).
  const auto& ssm = config.validation.ssm;
  std::printf("  watchers' fingerprint %s; Z_d = max(%.3f m, %.2f sigma) %s\n", config.perception_fingerprint.c_str(),
              ssm.position_uncertainty, ssm.uncertainty_sigmas,
              ssm.z_d_source.empty() ? "(declared)" : ("(k from " + ssm.z_d_source + ")").c_str());
  return 0;
}

// ---- sweep: exit 2 on a wrong command line, 1 when a run failed (a row with its error) ----
struct SweepArgs : ScenarioArgs {
  sc::sweep::SweepSpec spec;
  std::vector<std::string> varies;
  std::optional<std::string> perception;
  std::optional<double> duration;
};

int Sweep(SweepArgs& a) {
  sc::sweep::SweepSpec& spec = a.spec;
  spec.scenario = a.scenario;
  spec.sets = a.sets;
  spec.perception = a.perception;
  spec.duration = a.duration;
  a.Overrides();  // each PATH=VALUE, else exit 2
  try {
    for (const std::string& v : a.varies) spec.vary.push_back(sc::sweep::ParseVary(v));
    // The scenario with every field set and each varied field at its low end
    // must load: a wrong path or type is found before any run starts.
    std::vector<sc::scenario::FieldOverride> probe = a.Overrides();
    for (const auto& v : spec.vary) probe.push_back({v.path, sc::sweep::FormatValue(v, v.lo)});
    sc::scenario::LoadScenario(spec.scenario, probe);
#ifdef SAFECELL_HAVE_MPI
    if (sc::sweep::LaunchedByMpi()) return sc::sweep::RunSweepMpi(spec);
#endif
    return sc::sweep::RunSweep(spec);
  } catch (const sc::sweep::SweepError& e) {
    std::cerr << "safecell: sweep: " << e.what() << "\n";
    return 2;
  }
}

// ---- calibrate: exit 2 on a wrong command line, 1 when a walk failed ----
struct CalibrateArgs : ScenarioArgs {
  sc::sweep::CalibrateSpec spec;
};

int Calibrate(CalibrateArgs& a) {
  sc::sweep::CalibrateSpec& spec = a.spec;
  spec.scenario = a.scenario;
  spec.sets = a.sets;
  try {
    int status = 0;
    const auto f = sc::sweep::RunCalibration(spec, &status);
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
  } catch (const sc::sweep::SweepError& e) {
    std::cerr << "safecell: calibrate: " << e.what() << "\n";
    return 2;
  }
}

// ---- completion: a bash completion script of the verbs and their options ----
std::string BashCompletion(const CLI::App& app) {
  std::string verbs, cases;
  for (const CLI::App* v : app.get_subcommands([](const CLI::App*) { return true; })) {
    verbs += (verbs.empty() ? "" : " ") + v->get_name();
    std::string opts = "--help";
    for (const CLI::Option* o : v->get_options()) {
      for (const std::string& n : o->get_lnames()) {
        if (n != "help") opts += " --" + n;
      }
    }
    cases += "    " + v->get_name() + ") opts=\"" + opts + "\" ;;\n";
  }
  return "# bash completion for safecell: source it, or install it as\n"
         "# /usr/share/bash-completion/completions/safecell (safecell completion > that file)\n"
         "_safecell() {\n"
         "  local cur=${COMP_WORDS[COMP_CWORD]} verb=${COMP_WORDS[1]} opts\n"
         "  if [[ $COMP_CWORD -eq 1 ]]; then\n"
         "    COMPREPLY=($(compgen -W \"" + verbs + " --help --version\" -- \"$cur\")); return\n"
         "  fi\n"
         "  case $verb in\n" + cases +
         "    *) opts=\"\" ;;\n"
         "  esac\n"
         "  if [[ $cur == -* ]]; then COMPREPLY=($(compgen -W \"$opts\" -- \"$cur\"));\n"
         "  else COMPREPLY=($(compgen -f -- \"$cur\")); fi\n"
         "}\n"
         "complete -o filenames -F _safecell safecell\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"safecell: a digital twin of a multi-robot work cell shared with people (headless runs, the "
               "watchers' images, safety reports, sweeps, calibrations)",
               "safecell"};
  app.set_version_flag("--version", VersionText(), "the version, the git commit and the build type");
  app.require_subcommand(1);
  app.fallthrough(false);
  app.footer("safecell VERB --help: the verb's options. Exit status: 0 done, 1 the run failed, 2 bad input.");

  RunArgs run;
  CLI::App* run_verb = AddRun(app, &run);

  std::string report_dir;
  CLI::App* report = app.add_subcommand("report", "writes RUN_DIR/report.html from a finished run: the verdict, its "
                                                  "criteria, the figures (gnuplot-nox); one self-contained file");
  report->add_option("RUN_DIR", report_dir, "a finished run's folder (it has summary.json)")->required();

  ScenarioArgs validate_args;
  CLI::App* validate = app.add_subcommand("validate", "checks SCENARIO and lists every problem with its field path");
  validate_args.Add(validate);

  ScenarioArgs config_args;
  CLI::App* config = app.add_subcommand("config", "prints SCENARIO as it would run (its base: resolved, every --set "
                                                  "applied, paths absolute)");
  config_args.Add(config);

  SnapshotArgs snap;
  CLI::App* snapshot = app.add_subcommand("snapshot", "exports the posed cell at time T as FILE (.glb, .gltf, .obj "
                                                      "or .dae)");
  snap.Add(snapshot);
  snapshot->add_option("--time", snap.time, "the time of the pose, s")->required()->check(kNonNegative);
  snapshot->add_option("--out", snap.out, "the file to write")->required();

  RenderArgs rend;
  CLI::App* render = app.add_subcommand("render", "writes each watcher's image at the given times (and mask, depth, "
                                                  "the detection drawn); --video each watcher's run as DIR/NAME.avi");
  rend.Add(render);
  render->add_option("--out", rend.out, "the folder to write")->required();
  render->add_option("--times", rend.times, "times, s, separated by commas")->delimiter(',')->check(kNonNegative);
  render->add_flag("--video", rend.video, "each watcher's run (or its first --duration s) as MJPG");
  render->add_option("--duration", rend.duration, "how much of the run --video records, s")->check(kPositive);

  SweepArgs sw;
  CLI::App* sweep = app.add_subcommand("sweep", "K runs with the varied fields sampled (seeded), in parallel: "
                                                "DIR/sweep.csv (a row a run, with the command that replays it), "
                                                "DIR/sweep.html, DIR/runs/NNNN/; the same command resumes. Under "
                                                "`mpirun -np R` the runs are spread over the ranks");
  sw.Add(sweep);
  sweep->add_option("--runs", sw.spec.runs, "how many runs")->required()->check(CLI::Range(1, 1000000));
  sweep->add_option("--vary", sw.varies, "PATH=LO:HI: a field drawn uniformly in [LO, HI] (whole numbers when both "
                                         "ends are), any number of times")
      ->type_name("PATH=LO:HI");
  sweep->add_option("--out", sw.spec.out_dir, "the sweep's folder")->required();
  sweep->add_option("--seed", sw.spec.seed, "the sampling's seed (each run's seed derives from it)")->capture_default_str();
  sweep->add_option("--jobs", sw.spec.jobs, "threads (0: every core)")->capture_default_str()->check(CLI::Range(0, 1024));
  sweep->add_option("--design", sw.spec.design, "uniform, or lhs (a Latin hypercube)")->capture_default_str()
      ->check(CLI::IsMember({"uniform", "lhs"}));
  sweep->add_option("--perception", sw.perception, "every run's perception.mode")->check(kPerception);
  sweep->add_option("--duration", sw.duration, "every run's duration, s")->check(kPositive);
  sweep->add_flag("--keep-series", sw.spec.keep_series, "keep each run's timeseries.csv");

  CalibrateArgs cal;
  CLI::App* calibrate = app.add_subcommand(
      "calibrate", "K seeded random walks (SCENARIO's operator.random_walk) with the watchers: the error over sigma "
                   "(DIR/error_over_sigma.csv), its map over the floor (DIR/floor_map.png, .csv) and "
                   "DIR/calibration.json (k: at most --target of tracked ticks over Z_d = max(floor, k sigma), its "
                   "95 % bound over walks); a scenario takes it with perception.z_d.calibration: FILE");
  cal.Add(calibrate);
  calibrate->add_option("--walks", cal.spec.walks, "how many walks (100 pins k at 1e-4 to about 0.4 sigma)")
      ->required()
      ->check(CLI::Range(1, 100000));
  calibrate->add_option("--out", cal.spec.out_dir, "the calibration's folder")->required();
  calibrate->add_option("--seed", cal.spec.seed, "the walks' draw and the bootstrap's seed")->capture_default_str();
  calibrate->add_option("--jobs", cal.spec.jobs, "threads (0: every core)")->capture_default_str()->check(CLI::Range(0, 1024));
  calibrate->add_option("--target", cal.spec.target, "the share of tracked ticks k may leave over Z_d")->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  calibrate->add_option("--duration", cal.spec.duration, "each walk's duration, s (default: the scenario's)")
      ->check(kPositive);

  CoverageArgs cov;
  CLI::App* coverage = app.add_subcommand("coverage", "maps where the watchers see a standing person "
                                                      "(DIR/coverage.png, DIR/coverage.json): how many watchers see "
                                                      "her vest at each floor point, the expected position error there");
  cov.Add(coverage);
  coverage->add_option("--out", cov.req.out_dir, "the folder to write")->required();
  coverage->add_option("--cell", cov.req.cell_m, "the grid spacing, m")->capture_default_str()->check(CLI::Range(0.01, 1.0));
  coverage->add_option("--detection-noise", cov.req.detection_std_px, "the vest centroid's noise, px")->capture_default_str()
      ->check(kPositive);

  CLI::App* fields = app.add_subcommand("fields", "prints the bounds of every numeric scenario field "
                                                  "(docs/SCENARIO_FIELDS.md)");
  CLI::App* completion = app.add_subcommand("completion", "prints a bash completion script for safecell");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::Success& e) {  // --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // The verb being parsed, if any: its usage only.
    const CLI::App* verb = &app;
    for (const CLI::App* v : app.get_subcommands()) verb = v;
    std::cerr << "safecell" << (verb == &app ? "" : " " + verb->get_name()) << ": " << e.what() << "\n\n"
              << (verb == &app ? app.help() : verb->help("safecell"));
    return 2;
  }
  try {
    if (*run_verb) return Run(run);
    if (*report) return Report(report_dir);
    if (*validate) return Validate(validate_args);
    if (*config) {
      std::cout << config_args.Load().resolved_text;
      return 0;
    }
    if (*snapshot) return Snapshot(snap);
    if (*render) return Render(*render, rend);
    if (*sweep) return Sweep(sw);
    if (*calibrate) return Calibrate(cal);
    if (*coverage) return Coverage(cov);
    if (*fields) {
      std::cout << sc::scenario::FieldBoundsMarkdown();
      return 0;
    }
    if (*completion) {
      std::cout << BashCompletion(app);
      return 0;
    }
    return 2;
  } catch (const sc::scenario::ScenarioError& e) {
    std::cerr << "safecell: " << e.what() << "\n";
    return 2;
  } catch (const sc::twin::MeshError& e) {
    std::cerr << "safecell: " << e.what() << "\n";
    return 2;
  } catch (const sc::twin::ModelError& e) {
    std::cerr << "safecell: " << e.what() << "\n";
    return 2;
  } catch (const sc::runner::OutputFolderError& e) {
    std::cerr << "safecell: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "safecell: run failed: " << e.what() << "\n";
    return 1;
  }
}
