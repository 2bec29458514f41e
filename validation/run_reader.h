#pragma once
// A finished run's folder, read back for the report (`safecell report`).
//
//   DIR/summary.json          the run's figures (required: a run is complete
//                             exactly when it exists)
//   DIR/timeseries.csv        one row per logged tick
//   DIR/events.csv            t, kind, detail
//   DIR/worst_clearance.png   the cell at the worst-clearance moment
//   DIR/scenario.resolved.yaml  the scenario as run (base resolved, --set applied)
//
// Everything but summary.json may be absent, and any field of summary.json
// may be missing or null: each is a std::optional (or an empty list) here, and
// the report says "not recorded" for it. A field that is present but of the
// wrong type is "not recorded" too, and listed in SummaryRecord::problems.
// In the CSV files an empty field means unknown (never zero).

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "validation/phase_record.h"

namespace safecell::validation {

// The run folder cannot be read: missing, or without a (readable) summary.json.
class ReportInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A CSV file with a header row, its fields kept as text. Quoted fields
// ("a, b") are unquoted; a row shorter than the header has unknown fields.
struct CsvTable {
  bool present = false;                        // the file exists
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // (rows x <= header.size())

  // Index of `column` in the header, -1 when absent.
  int Find(const std::string& column) const;
  bool Has(const std::string& column) const { return Find(column) >= 0; }
  // The field of `row` in `column`; "" when the column or the field is absent.
  const std::string& Field(size_t row, int column) const;
  // The column as numbers, NaN where a field is empty (unknown) or not a
  // number; empty when the column is absent.
  std::vector<double> Numbers(const std::string& column) const;
  // The column as text; empty when the column is absent.
  std::vector<std::string> Texts(const std::string& column) const;
};

// Splits one CSV line into fields (RFC 4180 quoting: "a,b" and "" for ").
std::vector<std::string> SplitCsvLine(const std::string& line);
// The file at `path` as a table; `present` false when it cannot be opened.
CsvTable ReadCsv(const std::filesystem::path& path);

// The smallest distance over the run between two bodies and where it was.
struct ClearanceMinimum {
  std::optional<double> min_m;                              // m
  std::optional<double> t_s;                                // s
  std::optional<std::array<std::string, 2>> pair;           // (robot or load body, human or station body)
};

struct StationRecord {
  std::string name, kind;
  double x = 0.0, y = 0.0;   // m, world frame
  std::optional<double> size;  // m, side of the square top; nullopt: no solid (operator base, waypoint)
};

struct OccluderRecord {
  std::string name;
  double x = 0.0, y = 0.0;            // m, its footprint's centre, world frame
  double size_x = 0.0, size_y = 0.0;  // m, along its own axes
  double yaw_deg = 0.0;
};

struct WatcherRecord {
  std::string name;
  double x = 0.0, y = 0.0, z = 0.0;  // m, world frame
};

struct CriterionRecord {
  std::string name, threshold, value;  // as recorded (numbers formatted with %g)
  std::optional<bool> pass;            // nullopt: not applicable or unknown (never shown as PASS)
  bool judged = true;                  // false: a reported row ("judged": false), not a criterion
};

struct SummaryRecord {
  // Provenance.
  std::optional<std::string> scenario, scenario_file, scenario_sha256;
  std::optional<std::string> program_name, program_version, program_git;
  std::optional<std::string> date;          // when the run was made ("date"), if recorded
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  std::optional<long> ticks;
  std::optional<double> wall_time_s, real_time_factor;

  // The controller (the paper's figures).
  std::optional<std::vector<PhaseRecord>> phases;
  std::optional<double> f_min, f_min_observed_scaling, worst_scaling_undershoot;
  std::optional<bool> task_completed;
  std::optional<double> completion_time_s, nominal_completion_time_s;   // completion -1: never
  std::optional<double> task_start_s;  // the start gate's opening; null: never opened (or an older run)
  std::optional<double> task_error_final, observer_error_final;

  // The Bullet world: contact onsets and ticks in contact, by kind.
  struct ContactCount {
    std::optional<long> count, ticks;
    // The classes (absent in runs from before them, and for kinds they do not apply to).
    std::optional<long> critical, standing;  // robot-human, load-human
    std::optional<long> unplanned;           // robot-station, robot-load, load-station, load-load
  };
  std::optional<std::map<std::string, ContactCount>> contacts;

  struct Perception {
    std::optional<std::string> mode;
    std::optional<double> position_rmse_m, max_position_error_m;
    // The watchers' faults (summary.json's perception.watchers): per watcher.
    struct Watcher {
      std::optional<double> time_blind_s, time_frozen_s;
      std::optional<long> frames_dropped;
      std::map<std::string, double> time_hidden_s;  // per person: behind a fixed solid (a station, an occluder)
      // Motion blur: frames blurred, their mean sub-frames and the largest image motion (px).
      std::optional<long> frames_motion_blurred;
      std::optional<double> subframes_per_blurred_frame, max_image_motion_px;
    };
    std::map<std::string, Watcher> watchers;
    std::optional<long> link_sent, link_dropped, id_swaps;
    // The estimate's consistency (summary.json's perception.consistency; null in ideal mode).
    struct Consistency {
      std::optional<double> nees_mean, n_eff;
      std::optional<double> samples, standing_samples, standing_spots, nees_mean_standing;
      std::optional<double> nees_mean_moving, n_eff_moving;  // the moving samples alone
      std::optional<std::array<double, 2>> band_moving;
      std::optional<bool> inside_band_moving;
      std::optional<std::array<double, 2>> band;
      std::optional<bool> inside_band;
      std::array<std::optional<double>, 3> exceed, gaussian;  // k = 1, 2, 3
    };
    std::optional<Consistency> consistency;
  } perception;

  struct Cell {
    bool recorded = false;
    std::optional<std::array<double, 2>> floor_size;  // m (x, y), centred at the world origin
    std::vector<StationRecord> stations;
    std::vector<OccluderRecord> occluders;
    std::vector<WatcherRecord> watchers;
    std::vector<std::string> workers;
  } cell;

  // True link-level clearances (the validation stage).
  struct Clearance {
    bool recorded = false;
    std::optional<std::string> backend;
    ClearanceMinimum human;                                 // operator vs any robot link or load
    std::optional<std::array<double, 3>> witness_robot_W;   // m, closest point on the robot/load side
    std::optional<std::array<double, 3>> witness_human_W;   // m, closest point on the operator
    std::map<std::string, ClearanceMinimum> per_robot;      // by worker name
    std::map<std::string, ClearanceMinimum> per_person;     // by person name (robots and the carried load)
    std::optional<ClearanceMinimum> load;
    ClearanceMinimum station;
    std::optional<long> unknown_ticks, ticks_checked;
  } clearance;

  // Speed and separation monitoring (ISO/TS 15066).
  struct Ssm {
    bool recorded = false;
    std::optional<double> worst_margin_m, worst_t_s, worst_sp_m;
    std::optional<long> violations;
    std::optional<double> violation_time_s;
    std::vector<std::pair<std::string, std::string>> params;  // name, value as text
  } ssm;

  struct BeliefVsTruth {
    bool recorded = false;
    std::optional<long> events;
    std::optional<double> time_s;
  } belief_vs_truth;

  struct Verdict {
    bool recorded = false;
    std::optional<std::string> result;  // "PASS" or "FAIL" as recorded
    std::vector<CriterionRecord> criteria;
  } verdict;

  // Fields present in the file but not of the expected type ("clearance.min_human_m: expected a number, got \"x\"").
  std::vector<std::string> problems;
};

// Parses summary.json's text; throws ReportInputError (naming `source`) when
// it is not JSON or not an object.
SummaryRecord ParseSummary(const std::string& json_text, const std::string& source);

struct RunFolder {
  std::filesystem::path dir;
  SummaryRecord summary;
  CsvTable timeseries, events;
  std::optional<std::string> worst_clearance_png;  // the file's bytes
  std::optional<std::string> scenario_yaml;        // the file's text
  std::optional<std::string> summary_written_utc;  // summary.json's modification time, "YYYY-MM-DD HH:MM:SS UTC"
};

// Reads DIR; throws ReportInputError when DIR or DIR/summary.json is missing
// or summary.json cannot be parsed (the message names the folder and the fix).
RunFolder ReadRunFolder(const std::filesystem::path& dir);

}  // namespace safecell::validation
