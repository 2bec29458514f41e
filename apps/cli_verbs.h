#pragma once
// The verbs of `safecell` (cli_verbs.cc): what each does once its command
// line is parsed (safecell_main.cc defines the command line, CLI11), and the
// options they share. Exit status: 0 done, 1 the run failed, 2 bad input.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "runner/coverage.h"
#include "runner/replay.h"
#include "scenario/scenario.h"
#include "sweep/calibrate.h"
#include "sweep/sweep.h"

namespace CLI {
class App;
class Validator;
}  // namespace CLI

namespace safecell::cli {

// A usage error found after parsing: the verb's message and its usage only (exit 2).
int Usage(const CLI::App& verb, const std::string& problem);
// Checks of a number: finite and > 0 (strict) or >= 0, said in a sentence.
const CLI::Validator& Positive();
const CLI::Validator& NonNegative();
const CLI::Validator& PerceptionMode();  // ideal | watchers

// The options every scenario verb takes: SCENARIO and --set PATH=VALUE.
struct ScenarioArgs {
  std::string scenario;
  std::vector<std::string> sets;
  void Add(CLI::App* verb);
  std::vector<scenario::FieldOverride> Overrides() const;
  scenario::ScenarioConfig Load() const;
};

struct RunArgs : ScenarioArgs {
  std::string out;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;
  std::optional<std::string> perception;
  bool report = false;
};
struct SnapshotArgs : ScenarioArgs {
  double time = 0.0;
  std::string out;
};
struct RenderArgs : ScenarioArgs {
  std::string out;
  std::vector<double> times;
  bool video = false;
  std::optional<double> duration;
};
struct CoverageArgs : ScenarioArgs {
  runner::CoverageRequest req;
};
struct SweepArgs : ScenarioArgs {
  sweep::SweepSpec spec;
  std::vector<std::string> varies;
  std::optional<std::string> perception;
  std::optional<double> duration;
};
struct CalibrateArgs : ScenarioArgs {
  sweep::CalibrateSpec spec;
};

int Run(const RunArgs& a);
int Report(const std::string& run_dir);
int Replay(const runner::ReplayRequest& req);
int Validate(const ScenarioArgs& a);
int Config(const ScenarioArgs& a);
int Snapshot(const SnapshotArgs& a);
int Render(const CLI::App& verb, const RenderArgs& a);
int Coverage(const CoverageArgs& a);
int Sweep(SweepArgs& a);
int Calibrate(CalibrateArgs& a);
// A bash completion script of the program's verbs and their options.
std::string BashCompletion(const CLI::App& app);
// The manual page safecell(1) in roff, made from the same text as --help:
// the program's, then each verb's, verbatim (installed as man1/safecell.1).
std::string ManPage(const CLI::App& app, const std::string& version);

}  // namespace safecell::cli
