// The verbs of `safecell`, once their command line is parsed (cli_verbs.h).
#include "cli_verbs.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "runner/render.h"
#include "runner/run.h"
#include "runner/snapshot.h"
#include "sim/cell_simulation.h"
#include "validation/report.h"

namespace safecell::cli {

// A usage error found after parsing: the verb's message and its usage only.
int Usage(const CLI::App& verb, const std::string& problem) {
  std::cerr << "safecell " << verb.get_name() << ": " << problem << "\n\n" << verb.help("safecell");
  return 2;
}

namespace {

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

void PrintReport(const validation::ReportInfo& info) {
  std::printf("safecell: wrote %s: verdict %s, %d images", info.html.c_str(), info.verdict.c_str(), info.images);
  if (!info.not_recorded.empty()) std::printf(", %zu items not recorded (listed in the page)", info.not_recorded.size());
  std::printf("\n");
}

}  // namespace

const CLI::Validator& Positive() {
  static const CLI::Validator v = FiniteFrom(true);
  return v;
}
const CLI::Validator& NonNegative() {
  static const CLI::Validator v = FiniteFrom(false);
  return v;
}
const CLI::Validator& PerceptionMode() {
  static const CLI::Validator v = CLI::IsMember({"ideal", "watchers"});
  return v;
}

void ScenarioArgs::Add(CLI::App* verb) {
  verb->add_option("SCENARIO", scenario, "the scenario file (YAML), e.g. scenarios/paper.yaml")->required();
  verb->add_option("--set", sets,
                   "PATH=VALUE: a field in the scenario's own key path, any number of times "
                   "(e.g. --set operator.script[5].speed=1.4)")
      ->type_name("PATH=VALUE");
}

std::vector<scenario::FieldOverride> ScenarioArgs::Overrides() const {
  std::vector<scenario::FieldOverride> out;
  for (const std::string& s : sets) out.push_back(scenario::ParseOverride(s));
  return out;
}

scenario::ScenarioConfig ScenarioArgs::Load() const { return scenario::LoadScenario(scenario, Overrides()); }

int Config(const ScenarioArgs& a) {
  std::cout << a.Load().resolved_text;
  return 0;
}

// ---- run ----


int Run(const RunArgs& a) {
  runner::RunOptions opt;
  opt.out_dir = a.out;
  opt.seed = a.seed;
  opt.duration = a.duration;
  if (a.perception) opt.perception = scenario::ParsePerceptionMode(*a.perception);  // checked by PerceptionMode()
  opt.progress = true;
  const auto config = a.Load();
  const auto s = runner::RunScenario(config, opt);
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
      if (kind == twin::ContactKind::kRobotHuman || kind == twin::ContactKind::kLoadHuman) {
        std::printf(" %s %ld (critical %ld)", twin::ToString(kind), n.count, n.critical);
      } else {
        std::printf(" %s %ld", twin::ToString(kind), n.count);
      }
    }
    std::printf("\n");
  }
  if (s.perception.mode == scenario::PerceptionMode::kWatchers) {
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
      PrintReport(validation::WriteReport(opt.out_dir));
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
    PrintReport(validation::WriteReport(dir));
  } catch (const validation::ReportInputError& e) {
    std::cerr << "safecell: report: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "safecell: report failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// ---- snapshot ----

int Snapshot(const SnapshotArgs& a) {
  const auto config = a.Load();
  const auto info = runner::WriteSnapshot(config, a.time, a.out);
  std::printf("safecell: wrote %s: the cell at t = %.3f s, %d bodies, %ld triangles\n", a.out.c_str(), info.time,
              info.bodies, info.triangles);
  return 0;
}

// ---- render ----

int Render(const CLI::App& verb, const RenderArgs& a) {
  if (a.times.empty() && !a.video) return Usage(verb, "give --times T1,T2,... or --video");
  runner::RenderRequest req;
  req.out_dir = a.out;
  req.times = a.times;
  req.video = a.video;
  if (a.duration) req.video_duration = *a.duration;
  const auto config = a.Load();
  const auto files = runner::RenderWatchers(config, req);
  std::printf("safecell: wrote %zu files to %s\n", files.size(), req.out_dir.c_str());
  return 0;
}

// ---- replay ----

int Replay(const runner::ReplayRequest& req) {
  try {
    const runner::ReplayInfo r = runner::WriteReplay(req);
    std::printf("safecell: replayed %s: %.2f s at %.1f frames/s (%ld frames), %d bodies (%d animated), %ld triangles, "
                "%zu markers; %ld timeseries rows equal to the recorded run's\n  wrote %s (%.1f MB)",
                req.run_dir.c_str(), r.duration, r.rate, r.frames, r.bodies, r.animated, r.triangles,
                r.markers.size(), r.rows_checked, r.glb_path.c_str(), 1e-6 * static_cast<double>(r.glb_bytes));
    if (!r.html_path.empty()) {
      std::printf(" and %s (%.1f MB)", r.html_path.c_str(), 1e-6 * static_cast<double>(r.html_bytes));
    }
    std::printf("\n");
    if (r.rows_checked == 0) {
      std::printf("  note: the folder has no timeseries.csv, so the replay could not be checked against the run\n");
    }
    for (size_t i = 0; i < r.markers.size() && i < 8; ++i) std::printf("  %s\n", r.markers[i].name.c_str());
    if (r.markers.size() > 8) std::printf("  ... and %zu more markers\n", r.markers.size() - 8);
  } catch (const runner::ReplayError& e) {
    std::cerr << "safecell: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

// ---- coverage ----

int Coverage(const CoverageArgs& a) {
  const auto config = a.Load();
  const auto s = runner::WriteCoverage(config, a.req);
  std::printf("safecell: coverage of '%s' on a %d x %d grid: %.1f %% of the floor seen by two or more watchers, "
              "%.1f %% by one, %.1f %% by none; expected error median %.3f m, 95 %% %.3f m; along her walks %.1f %% "
              "two views, mean error %.3f m\n  outputs: %s/{coverage.png,coverage.json}\n",
              a.scenario.c_str(), s.nx, s.ny, 100 * s.fraction_two_plus, 100 * s.fraction_one, 100 * s.fraction_none,
              s.error_p50, s.error_p95, 100 * s.path_fraction_two_plus, s.path_error_mean, a.req.out_dir.c_str());
  return 0;
}

// ---- validate: building the cell checks what the YAML alone cannot (URDF, reachability) ----
// Building the cell checks what the YAML alone cannot (URDF, reachability).
int Validate(const ScenarioArgs& a) {
  const auto config = a.Load();
  control::NullEventSink events;
  sim::CellSimulation sim(config, config.seed, &events);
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

int Sweep(SweepArgs& a) {
  sweep::SweepSpec& spec = a.spec;
  spec.scenario = a.scenario;
  spec.sets = a.sets;
  spec.perception = a.perception;
  spec.duration = a.duration;
  a.Overrides();  // each PATH=VALUE, else exit 2
  try {
    for (const std::string& v : a.varies) spec.vary.push_back(sweep::ParseVary(v));
    sweep::CheckSweepLoads(spec);  // a wrong path or type before any run starts
#ifdef SAFECELL_HAVE_MPI
    if (sweep::LaunchedByMpi()) return sweep::RunSweepMpi(spec);
#endif
    return sweep::RunSweep(spec);
  } catch (const sweep::SweepError& e) {
    std::cerr << "safecell: sweep: " << e.what() << "\n";
    return 2;
  }
}

// ---- calibrate: exit 2 on a wrong command line, 1 when a walk failed ----

int Calibrate(CalibrateArgs& a) {
  sweep::CalibrateSpec& spec = a.spec;
  spec.scenario = a.scenario;
  spec.sets = a.sets;
  try {
    int status = 0;
    const auto f = sweep::RunCalibration(spec, &status);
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
  } catch (const sweep::SweepError& e) {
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

namespace {
// A line of --help as roff text: backslashes and hyphens escaped, a leading
// dot or quote kept from being read as a request.
std::string RoffLine(const std::string& line) {
  std::string out;
  if (!line.empty() && (line[0] == '.' || line[0] == '\'')) out = "\\&";
  for (const char c : line) {
    if (c == '\\') out += "\\e";
    else if (c == '-') out += "\\-";
    else out += c;
  }
  return out;
}
// A line of --help longer than a terminal, wrapped at spaces, each further
// line indented to where the line's description starts (after the option
// column's run of spaces, else its own indent).
std::vector<std::string> WrapHelpLine(const std::string& line, size_t width = 92) {
  if (line.size() <= width) return {line};
  size_t indent = line.find_first_not_of(' ');
  const size_t gap = line.find("  ", indent);
  if (gap != std::string::npos) {
    const size_t desc = line.find_first_not_of(' ', gap);
    if (desc != std::string::npos && desc < width / 2) indent = desc;
  }
  std::vector<std::string> out;
  std::string rest = line;
  while (rest.size() > width) {
    size_t cut = rest.rfind(' ', width);
    if (cut == std::string::npos || cut <= indent) cut = rest.find(' ', width);
    if (cut == std::string::npos) break;
    out.push_back(rest.substr(0, cut));
    rest = std::string(indent, ' ') + rest.substr(rest.find_first_not_of(' ', cut));
  }
  out.push_back(rest);
  return out;
}

std::string RoffBlock(const std::string& text) {
  std::string out = ".nf\n";
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    for (const std::string& part : WrapHelpLine(line)) out += RoffLine(part) + "\n";
  }
  return out + ".fi\n";
}
}  // namespace

// The program's description without its leading "safecell: ".
std::string Tagline(const CLI::App& app) {
  const std::string d = app.get_description(), prefix = app.get_name() + ": ";
  return d.rfind(prefix, 0) == 0 ? d.substr(prefix.size()) : d;
}

std::string ManPage(const CLI::App& app, const std::string& version) {
  std::string page = ".TH SAFECELL 1 \"\" \"" + RoffLine(version) + "\" \"User Commands\"\n"
                     ".SH NAME\nsafecell \\- " + RoffLine(Tagline(app)) + "\n"
                     ".SH SYNOPSIS\n.B safecell\n.I VERB\n[\\fIOPTIONS\\fR]\n"
                     ".br\n.B safecell \\-\\-version\n"
                     ".SH DESCRIPTION\n" +
                     // The formatter, not app.help(): that delegates to the selected verb (this one).
                     RoffBlock(app.get_formatter()->make_help(&app, app.get_name(), CLI::AppFormatMode::Normal)) +
                     ".SH VERBS\n";
  for (const CLI::App* v : app.get_subcommands([](const CLI::App*) { return true; })) {
    page += ".SS " + RoffLine(v->get_name()) + "\n" + RoffBlock(v->help("safecell"));
  }
  page += ".SH FILES\n"
          "The installed package keeps the example scenarios and their assets in\n"
          ".IR PREFIX /share/safecell/scenarios\n"
          "and\n"
          ".IR PREFIX /share/safecell/assets .\n"
          ".SH SEE ALSO\n"
          "The project's README.md and docs/ (outputs, scenarios, validation, the shield, perception, testing).\n";
  return page;
}

}  // namespace safecell::cli
