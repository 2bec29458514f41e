#pragma once
// `safecell sweep`: K runs of one scenario with fields sampled from ranges,
// in parallel (threads, or MPI ranks: sweep_mpi.h), each a complete run
// under DIR/runs/NNNN/, collected into
//   DIR/sweep.json   the sweep's definition (a rerun must match it: resume)
//   DIR/sweep.csv    one row per run: sampled values, key figures, verdict,
//                    the `safecell run` command that replays it
//   DIR/sweep.html   distributions, dependence on each field, failing runs
// A run that fails is a row with its error; a rerun of the same command
// skips the runs already complete (their summary.json matches the run).

#include <cstdint>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace safecell::sweep {

// The sweep's command line is wrong (exit 2).
class SweepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `--vary PATH=LO:HI`: uniform in [LO, HI]; whole numbers when LO and HI
// are both written as integers (then LO..HI inclusive).
struct VariedField {
  std::string path;
  double lo = 0.0, hi = 0.0;
  bool integer = false;
};
VariedField ParseVary(const std::string& text);  // throws SweepError
// A value of the field as the text --set gets (6 significant digits, or a
// whole number): the run uses exactly what its replay command says.
std::string FormatValue(const VariedField& field, double v);

struct SweepSpec {
  std::string scenario;             // as given (relative to the working folder)
  std::vector<std::string> sets;    // --set PATH=VALUE, as given
  std::vector<VariedField> vary;
  int runs = 0;
  std::uint64_t seed = 1;           // the sampling's seed; run i's seed derives from it
  std::string design = "uniform";   // or "lhs" (Latin hypercube)
  int jobs = 0;                     // threads (0: every core)
  std::string out_dir;
  bool keep_series = false;         // keep each run's timeseries.csv
  bool error_ratios = false;        // each run writes error_over_sigma.json (`safecell calibrate`)
  std::optional<std::string> perception;
  std::optional<double> duration;
  bool progress = true;             // a progress bar when stderr is a terminal
};

// One run of the sweep and, once run, its figures (NaN / empty: unknown).
struct SweepRun {
  int index = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> values;  // per varied field, the text given to --set
  std::string command;              // `safecell run ...` that replays it
  bool ok = false;                  // finished with a summary
  bool resumed = false;             // complete before this sweep started
  std::string error;                // why it failed (when !ok)
  std::string verdict;              // PASS / FAIL
  std::string failed_criteria;      // the verdict's criteria that failed, ';'-separated
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  double min_clearance = kUnknown;     // m, the minimum human clearance (FCL)
  double ssm_margin = kUnknown;        // m, the worst ISO/TS 15066 margin
  double completion_time = kUnknown;   // s
  double completion_delay = kUnknown;  // s, beyond the nominal task (completed runs)
  double efficiency = kUnknown;        // nominal task time / completion time (completed runs)
  double f_min_observed = kUnknown;
  double perception_rmse = kUnknown;   // m (watchers)
  double wall_time = kUnknown;         // s
  long ssm_violations = 0;
  // Contact episodes with the person: critical (a moving robot or carried
  // load) and standing (she walked into one at standstill); and the robots'
  // and carried load's with the furniture beyond the plan (docs/CONTACTS.md).
  long critical_contacts = 0, standing_contacts = 0, furniture_contacts = 0;
  long unknown_clearance_ticks = 0;  // ticks whose clearance neither backend could answer
  // With the watchers: tracked ticks, those with the error over Z_d, and of
  // those, with the true SSM margin below the error (-1: unknown, ideal perception).
  long tracked_ticks = -1, over_z_d = -1, over_z_d_uncovered = -1;
  // ... within her script's time (a random walk's: until she reaches its exit; -1: unknown, an older summary)
  long tracked_ticks_on_script = -1, over_z_d_on_script = -1;
  // With the watchers: the estimate's plan NEES (validation/estimate_consistency.h):
  // its samples (-1 unknown), mean and effective sample count.
  long nees_samples = -1;
  double nees_mean = kUnknown, nees_n_eff = kUnknown;
  long nees_moving_samples = -1;  // ... and of the moving ticks alone
  double nees_moving_mean = kUnknown, nees_moving_n_eff = kUnknown;
  bool completed = false;
};

// The scenario with every --set and each varied field at its low end must
// load: a wrong path or type is found before any run starts. Throws
// scenario::ScenarioError (the loader's message).
void CheckSweepLoads(const SweepSpec& spec);
// The runs of `spec`, sampled (deterministic in spec.seed).
std::vector<SweepRun> PlanSweep(const SweepSpec& spec);
// Checks DIR (new, empty, or this very sweep) and writes DIR/sweep.json; throws SweepError.
void PrepareSweepFolder(const SweepSpec& spec);
// Runs one run into DIR/runs/NNNN (or reads it back when complete) and fills its figures.
void ExecuteRun(const SweepSpec& spec, SweepRun* run);
// DIR/sweep.csv and DIR/sweep.html from the runs.
// A run's figures from its summary.json (sweep_rows.cc); what the summary
// lacks stays unknown.
void ReadRunFigures(const nlohmann::json& summary, SweepRun* run);
void WriteSweepResults(const SweepSpec& spec, const std::vector<SweepRun>& runs);
std::string SweepCsv(const SweepSpec& spec, const std::vector<SweepRun>& runs, bool with_wall_time = true);
// One row of sweep.csv (no header) and back: how MPI ranks send rows to rank 0.
std::string EncodeRun(const SweepRun& run);
SweepRun DecodeRun(const std::string& text);

// Progress on stderr: a bar on a terminal, nothing otherwise.
class SweepProgress {
 public:
  SweepProgress(int total, int already_done, bool enabled);
  void Done(bool ok);  // thread-safe
  void Finish();
 private:
  void Draw();
  std::mutex mutex_;
  int total_, done_, failed_ = 0, ran_ = 0;
  bool enabled_;
  double start_;
};

// The threaded sweep: the whole command; returns the exit status (0 every
// run ran, even when a verdict is FAIL; 1 some run failed).
int RunSweep(const SweepSpec& spec);
// The end of every sweep (threads, or rank 0 of MPI with `ranks` ranks; 0:
// threads): sweep.csv and sweep.html written, one summary line; the exit status.
int FinishSweep(const SweepSpec& spec, const std::vector<SweepRun>& runs, int ranks);

#ifdef SAFECELL_HAVE_MPI
// Under mpirun (sweep_mpi.cc): true when this process is one of several MPI
// ranks; then RunSweepMpi spreads the runs over them (rank 0 hands out run
// indices one at a time and gathers the rows; every rank runs).
bool LaunchedByMpi();
int RunSweepMpi(const SweepSpec& spec);
#endif

// The html page (sweep_html.cc).
void WriteSweepHtml(const SweepSpec& spec, const std::vector<SweepRun>& runs, const std::string& path);

}  // namespace safecell::sweep
