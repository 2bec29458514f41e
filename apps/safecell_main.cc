// safecell: the command-line program (CLI11). Each verb is a subcommand with
// its own options, types and defaults; `safecell VERB --help` prints them,
// `safecell --version` the version, the commit and the build type, and a
// wrong command line names the option and shows that verb's usage only.
//   run, report, replay, validate, config, sweep, calibrate, snapshot, render,
//   coverage, fields, completion (a bash completion script), manpage (safecell(1))
// The verbs' work is in cli_verbs.cc.
// Exit status: 0 success, 1 the run failed, 2 bad input (usage, scenario, model).

#include <CLI/CLI.hpp>

#include <iostream>
#include <string>

#include "cli_verbs.h"
#include "runner/run_folder.h"
#include "safecell_build_info.h"
#include "scenario/field_bounds.h"
#include "twin/mesh.h"
#include "twin/robot_model.h"

namespace {

using namespace safecell::cli;

std::string VersionText() {
  const std::string commit = SAFECELL_BUILD_COMMIT;
  return std::string("safecell ") + SAFECELL_BUILD_VERSION + " (commit " +
         (commit.empty() ? std::string("unknown: built without git") : commit) + ", " + SAFECELL_BUILD_TYPE +
         " build)";
}

CLI::App* AddRun(CLI::App& app, RunArgs* a) {
  CLI::App* v = app.add_subcommand("run", "runs SCENARIO headless to its end and writes DIR/timeseries.csv, "
                                          "DIR/events.csv, DIR/summary.json (last: a run is complete when it exists)");
  a->Add(v);
  v->add_option("--out", a->out, "the run's folder (replaced whole when the run completes)")->required();
  v->add_option("--seed", a->seed, "the seed of every noise (default: the scenario's)");
  v->add_option("--duration", a->duration, "seconds to simulate (default: the scenario's)")->check(Positive());
  v->add_option("--perception", a->perception, "the leader's estimate: the watchers' or the truth (default: the "
                                               "scenario's perception.mode)")
      ->check(PerceptionMode());
  v->add_flag("--report", a->report, "then write the safety report DIR/report.html (as `safecell report DIR`)");
  return v;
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

  safecell::runner::ReplayRequest replay_req;
  bool no_html = false;
  CLI::App* replay = app.add_subcommand("replay", "writes a finished run as one animated glTF 2.0 file (every body, "
                                                  "the markers of its worst clearance and critical contacts) and "
                                                  "replay.html beside it, a page that plays it offline");
  replay->add_option("RUN_DIR", replay_req.run_dir, "a finished run's folder (summary.json, scenario.resolved.yaml; "
                                                    "its timeseries.csv is checked against the replay)")
      ->required();
  replay->add_option("--out", replay_req.out, "the .glb file to write (replay.html goes beside it)")->required();
  replay->add_option("--rate", replay_req.rate, "keyframes per second (a whole number of ticks apart)")
      ->capture_default_str()
      ->check(Positive());
  replay->add_flag("--no-html", no_html, "write the .glb only");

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
  snapshot->add_option("--time", snap.time, "the time of the pose, s")->required()->check(NonNegative());
  snapshot->add_option("--out", snap.out, "the file to write")->required();

  RenderArgs rend;
  CLI::App* render = app.add_subcommand("render", "writes each watcher's image at the given times (and mask, depth, "
                                                  "the detection drawn); --video each watcher's run as DIR/NAME.avi");
  rend.Add(render);
  render->add_option("--out", rend.out, "the folder to write")->required();
  render->add_option("--times", rend.times, "times, s, separated by commas")->delimiter(',')->check(NonNegative());
  render->add_flag("--video", rend.video, "each watcher's run (or its first --duration s) as MJPG");
  render->add_option("--duration", rend.duration, "how much of the run --video records, s")->check(Positive());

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
  sweep->add_option("--perception", sw.perception, "every run's perception.mode")->check(PerceptionMode());
  sweep->add_option("--duration", sw.duration, "every run's duration, s")->check(Positive());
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
      ->check(Positive());

  CoverageArgs cov;
  CLI::App* coverage = app.add_subcommand("coverage", "maps where the watchers see a standing person "
                                                      "(DIR/coverage.png, DIR/coverage.json): how many watchers see "
                                                      "her vest at each floor point, the expected position error there");
  cov.Add(coverage);
  coverage->add_option("--out", cov.req.out_dir, "the folder to write")->required();
  coverage->add_option("--cell", cov.req.cell_m, "the grid spacing, m")->capture_default_str()->check(CLI::Range(0.01, 1.0));
  coverage->add_option("--detection-noise", cov.req.detection_std_px, "the vest centroid's noise, px")->capture_default_str()
      ->check(Positive());

  CLI::App* fields = app.add_subcommand("fields", "prints the bounds of every numeric scenario field "
                                                  "(docs/SCENARIO_FIELDS.md)");
  CLI::App* completion = app.add_subcommand("completion", "prints a bash completion script for safecell");
  CLI::App* manpage = app.add_subcommand("manpage", "prints the manual page safecell(1) (roff), made from every "
                                                    "verb's --help");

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
    if (*replay) {
      replay_req.html = !no_html;
      return Replay(replay_req);
    }
    if (*validate) return Validate(validate_args);
    if (*config) return Config(config_args);
    if (*snapshot) return Snapshot(snap);
    if (*render) return Render(*render, rend);
    if (*sweep) return Sweep(sw);
    if (*calibrate) return Calibrate(cal);
    if (*coverage) return Coverage(cov);
    if (*fields) {
      std::cout << safecell::scenario::FieldBoundsMarkdown();
      return 0;
    }
    if (*completion) {
      std::cout << BashCompletion(app);
      return 0;
    }
    if (*manpage) {
      std::cout << ManPage(app, VersionText());
      return 0;
    }
    return 2;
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
