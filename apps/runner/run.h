#pragma once
// `safecell run`: a scenario, headless, to completion, with its outputs
//   DIR/timeseries.csv   one row per logged tick
//   DIR/events.csv       t, kind, detail
//   DIR/scenario.yaml    the scenario text as run
//   DIR/worst_clearance.png  the cell at the minimum human clearance (when known)
//   DIR/summary.json     the run's figures and verdict; written last
//   DIR/.safecell-run    the marker of a run's folder
// written atomically: into a partial folder beside DIR, each file as
// NAME.part renamed when complete, summary.json last, and the folder swapped
// in for DIR at the end (run_folder.h). A run is complete exactly when
// DIR/summary.json exists; earlier outputs in DIR survive until then, and a
// failing run leaves them as they were.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "control/graph.h"
#include "control/safety_governor.h"
#include "validation/run_statistics.h"
#include "validation/ssm.h"
#include "validation/verdict.h"
#include "scenario/scenario.h"
#include "twin/cell_world.h"

namespace safecell::runner {

struct RunOptions {
  std::string out_dir;
  std::optional<std::uint64_t> seed;    // overrides the scenario's
  std::optional<double> duration;       // overrides the scenario's, s
  bool progress = false;                // progress line on stderr
  std::optional<scenario::PerceptionMode> perception;  // overrides the scenario's perception.mode
  bool parallel_cameras = true;          // false: one thread per run (a sweep's runs)
  // DIR/error_over_sigma.json: every tracked tick's error over sigma, binned
  // over the run and over the floor (validation/error_calibration.h), for
  // `safecell calibrate`. Watchers only (ideal perception has no error).
  bool error_ratios = false;
};

using validation::PhaseRecord;

// The run's figures: the statistics of the tick (validation::RunFigures:
// phases, f, the method's invariant, the shield's standstill, the task's
// completion) and the rest below.
struct RunSummary : validation::RunFigures {
  std::string scenario;
  std::uint64_t seed = 0;
  double duration_s = 0.0;
  double f_min = 0.0;
  double nominal_completion_time_s = 0.0;
  double task_start_s = 0.0;               // the start gate's opening (control/start_gate.h); -1 if it never opened
  control::GainCondition gain_condition;
  long limit_hits = 0, damping_events = 0, messages_dropped = 0, messages_delivered = 0;
  double joint_speed_share_max = 0.0;  // the largest |q_dot| / v_max of any joint over the run (from the plant)
  std::map<std::string, long> event_counts;  // events.csv's rows by kind (every kind listed, 0 too)
  std::optional<control::SafetyMethod> safety_method;  // nullopt: off (safety.enabled: false)
  // summary.json's safety_method: the method's name, or "off".
  std::string safety_method_name() const { return safety_method ? control::ToString(*safety_method) : "off"; }
  // The world's contacts by kind (twin::ToString(ContactKind): every kind
  // listed), with their classes (sim/world_stage.h, docs/CONTACTS.md).
  struct Contacts {
    long count = 0, ticks = 0;  // onsets (episodes), control ticks in contact
    long critical = 0, standing = 0;  // robot-human, load-human: a moving robot or load / she walked into it
    long planned = 0, unplanned = 0;  // furniture kinds: the carry's own support / anything else
  };
  std::map<twin::ContactKind, Contacts> contacts;  // every kind, when the world ran
  struct PersonContacts {
    long critical = 0, standing = 0;
  };
  std::vector<std::pair<std::string, PersonContacts>> person_contacts;  // in the scenario's order
  long contacts_of(twin::ContactKind kind) const {
    const auto it = contacts.find(kind);
    return it == contacts.end() ? 0 : it->second.count;
  }
  bool world_enabled = false;
  // The estimates' error against the truth (validation::EstimateErrors:
  // position_sq ..., consistency, position_rmse()), and the watchers' figures.
  struct Perception : validation::EstimateErrors {
    scenario::PerceptionMode mode = scenario::PerceptionMode::kIdeal;
    long fused_two = 0, fused_one = 0;
    long partial_views = 0, dropped_views = 0;  // blobs smaller than the vest's predicted footprint: widened, or not used
    long bias_excess_dropped = 0;  // estimates sent with the filter's own covariance (the bias analysis's would not be positive)
    std::map<std::string, double> detection_rate;  // per watcher: frames with a detection / frames (over every person's vest)
    std::map<std::string, long> frames;            // per watcher: frames taken
    // Per watcher: what it failed to deliver (perception/watcher_observer.h's
    // CameraStats) and its exposure at the end (the auto-exposure's state).
    struct Camera {
      long dropped = 0, dark = 0, frozen = 0;
      double blind_s = 0.0, frozen_s = 0.0, exposure_ms = 0.0;
      std::map<std::string, double> hidden_s;  // per person: her chest behind a fixed solid in its frames
      long searched_whole = 0, searched_predicted = 0;  // frames searched whole; lost frames searched only where predicted
      long blurred = 0, subframes = 0;  // frames drawn with motion blur, and their sub-frames
      double max_motion_px = 0.0;       // the largest image motion over an exposure
    };
    std::map<std::string, Camera> cameras;
    long link_sent = 0, link_dropped = 0;  // estimates to the leader, and those the link lost
    long track_births = 0, id_swaps = 0;   // persons in look-alike vests: tracks born, identity swaps
  } perception;
  // The validation (stage 8): true clearances and the SSM margin. Unknown
  // values are empty optionals (null in summary.json).
  struct Extreme {
    std::optional<double> value, t;  // m, s
    std::string body_a, body_b;      // the pair: robot link or load, body part or station
    Eigen::Vector3d p_WA = Eigen::Vector3d::Zero(), p_WB = Eigen::Vector3d::Zero();
  };
  struct Clearance {
    bool ran = false;
    std::string backend;
    Extreme human, human_moving, load, station, load_station;  // human_moving: movers that moved
    std::map<std::string, Extreme> per_robot;
    std::vector<std::pair<std::string, Extreme>> per_person;  // in the scenario's order
    long unknown_ticks = 0, ticks_checked = 0, ticks_bounded = 0;
    // Failed shape-pair queries by backend ("fcl", "bullet") and reason
    // (twin::ToString(ClearanceFailure)); those the fallback answered, and
    // those neither did.
    std::map<std::string, std::map<std::string, long>> failures;
    std::string fallback;  // the second backend
    long rescued = 0, unanswered = 0;
  } clearance;
  struct Ssm {
    std::optional<double> worst_margin, worst_t, worst_sp;
    long violations = 0;
    double violation_time_s = 0.0;
    validation::SsmParams params;
    std::string z_d;  // how Z_d was set
  } ssm;
  // With the watchers (validation on): per person and tick, her estimate
  // farther from her chest than Z_d, and of those, with the true SSM margin
  // below the error (sim::ValidationTotals).
  struct ZdCheck {
    long over = 0, uncovered = 0;
    long over_on_script = 0;  // of over, within her script's time
    double worst_excess = 0.0;  // m (inf: a margin unknown)
  } z_d_check;
  long belief_events = 0;
  double belief_time_s = 0.0;
  validation::Verdict verdict;
  std::string scenario_file, scenario_sha256;
  std::string date;  // when the run finished, UTC (ISO 8601)
  double wall_time_s = 0.0, real_time_factor = 0.0;
  long ticks = 0;
};

RunSummary RunScenario(const scenario::ScenarioConfig& config, const RunOptions& options);

}  // namespace safecell::runner
