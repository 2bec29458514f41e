#pragma once
// A scenario: the whole cell as plain config structs, parsed from YAML by
// scenario_loader.cc (yaml-cpp stays inside scenario/), with overrides
// (scenario_overrides.cc), and validated as a whole (scenario_validation.cc).

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "control/cell_controller.h"
#include "perception/chest_tracker.h"
#include "perception/sensor_params.h"
#include "twin/human_avatar.h"
#include "twin/operator_script.h"
#include "validation/ssm.h"

namespace safecell::scenario {

// Every problem found in a scenario, each with its field path; what() lists
// them all, one per line.
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(const std::string& source, std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

struct StationConfig {
  enum class Kind { kPicking, kDepositing, kOperatorBase, kWaypoint };  // base and waypoint: no solid
  std::string name;
  Kind kind = Kind::kPicking;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // on the floor, m
};

// A static occluder: a box standing on the floor (a pillar, a rack) that the
// world (contacts, clearances, the evasion's obstacles) and the cameras see.
struct OccluderConfig {
  std::string name;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // its footprint's centre on the floor, m
  Eigen::Vector3d size = Eigen::Vector3d::Ones();      // m: along its own x, y and up
  double yaw = 0.0;                                    // rad, about the floor's normal
};

struct WorkerConfig {
  std::string name;
  Eigen::Vector2d base_start = Eigen::Vector2d::Zero();  // base joints at t0, m
  Eigen::VectorXd arm_seed;                              // IK seed for the arm joints, rad
  Eigen::Vector3d grasp_p_L = Eigen::Vector3d::Zero();   // grasp point in the load frame
  Eigen::Vector3d grasp_o = Eigen::Vector3d::Zero();     // tool ZYX Euler in the load frame, rad
};

struct LoadConfig {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // load frame (top face centre) at t0
  double yaw = 0.0;
};

struct WaypointConfig {
  std::string grasp, release;                      // load picked up / put down during the dwell, or empty
  std::string at;                                  // station name, or empty
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // resolved load position, m
  double yaw = 0.0;                                // rad
  double move = 0.0;                               // s
  double dwell = 0.0;                              // s
};

// One person: her walk, her body, her vest (the watchers tell persons apart by it).
struct PersonConfig {
  std::string name = "operator";
  twin::OperatorScriptConfig script;
  double stature = 1.75;  // m
  std::vector<twin::ReachGesture> gestures;
  twin::Vest vest = twin::Vest::kOrange;
  bool random_walk = false;  // her actions were drawn (random_walk:), not written (script:)
};

struct WatcherConfig {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d look_at = Eigen::Vector3d::Zero();
  int width = 640, height = 480;
  double fov_y_deg = 60.0;
  double fps = 30.0;
  Eigen::Matrix<double, 5, 1> distortion = Eigen::Matrix<double, 5, 1>::Zero();  // k1 k2 p1 p2 k3
  // The lens's PSF, a Gaussian std in px. 0.6 px: a focused lens whose blur
  // spot (about 2.4 sigma across at half maximum) spans about one and a half
  // pixels, as a machine-vision lens on a 5-6 um pixel does (an assumption,
  // to be replaced by a measured MTF).
  double psf_sigma_px = 0.6;
  // Samples per pixel along each axis (a pixel reads the mean of S x S
  // samples over its area: anti-aliased edges). 1 by default: with the PSF
  // the edges are mixed already; 2 costs about half a frame's render more.
  int pixel_samples = 1;
  // Faults, declared: the camera goes dark (black frames) or freezes (it
  // sends its last image again, with fresh timestamps) over [from, to) s.
  struct Fault {
    std::string kind;  // "dark" or "freeze"
    double from = 0.0, to = 0.0;
  };
  std::vector<Fault> faults;
  double drop_probability = 0.0;  // each frame is lost with this probability (seeded)
};

// What the leader learns of the persons: the watcher cameras' estimates, or
// the truth (an ideal observer).
enum class PerceptionMode { kIdeal, kWatchers };
const char* ToString(PerceptionMode mode);  // "ideal", "watchers" (the file's words)
// The file's word for a mode; nullopt for anything else.
std::optional<PerceptionMode> ParsePerceptionMode(const std::string& text);

struct PerceptionConfig {
  PerceptionMode mode = PerceptionMode::kWatchers;
  double latency = 0.05;          // s
  double lost_after = 0.5;        // s
  perception::SensorParams sensor;  // every watcher's sensor (EMVA 1288 terms; defaults and source there)
  // The link from the watchers to the leader: each estimate is late by
  // latency plus a uniform draw in [0, link_jitter] s, and lost with
  // link_drop_probability (seeded); the leader keeps the newest it has.
  double link_jitter = 0.0;
  double link_drop_probability = 0.0;
  // The measurement model (perception/watcher_observer.h's WatcherParams):
  // `perception.measurement: {covariance: geometric | constant,
  // detection_sigma_px, height_std, min_fill, bias_fraction, bias_per_loss,
  // bias_fraction_v, bias_per_loss_v, bias_per_height_loss_v, bias_floor_px}` (the centroid bias
  // along the image's u and v: perception/view_footprint.h's CentroidBias).
  std::string covariance = "geometric";
  double detection_sigma_px = 0.03;
  double height_std = 0.01;
  double min_fill = 0.2;
  double bias_fraction = 0.036;
  double bias_per_loss = 0.54;
  double bias_fraction_v = 0.038;
  double bias_per_loss_v = 0.0;
  double bias_per_height_loss_v = 1.0;
  double bias_floor_px = 0.0;
  // The chest tracker's motion models (perception/chest_tracker.h's
  // TrackerParams): `perception.tracker: {accel_psd, jerk_psd, mean_sojourn_s}`.
  perception::TrackerParams tracker;
  // `perception.z_d: {calibration: FILE}` (absolute): Z_d's sigmas from
  // `safecell calibrate`'s calibration.json, for this cell's watchers only
  // (its cell_fingerprint must be this scenario's perception_fingerprint).
  std::string z_d_calibration;
  // How a run computes, not what: the cameras due at one tick render on
  // threads of their own (false: one after another, as a sweep runs them, its
  // parallelism being the runs). Not a scenario field; the numbers are the same.
  bool parallel_cameras = true;
  bool render_windows = true;  // not a scenario field: WatcherParams::render_windows (false for its test and benchmark)
  int full_search_every = 10;  // not a scenario field: WatcherParams::full_search_every (1 for its test)
};

// Stage 8: the truth checked against the beliefs (needs world.enabled).
struct ValidationConfig {
  bool enabled = true;
  std::string backend = "fcl";         // the clearance reference: "fcl", or "bullet" (the cross-check)
  double min_human_clearance = 0.1;    // m, the verdict's threshold on the true human clearance
  bool every_tick = false;             // query every tick instead of when a motion bound says it can matter
  validation::SsmParams ssm;           // ISO/TS 15066 parameters (defaults and sources in validation/ssm.h)
};

struct ScenarioConfig {
  std::string source;  // file it came from (for messages)
  // The scenario as it runs, as YAML: `base:` resolved, --set applied, paths
  // absolute (safecell config prints it; a run records it, with its SHA-256).
  std::string resolved_text;
  // The watchers' fingerprint (SHA-256 of the cameras, the perception section
  // without mode and z_d, the cell's layout): what a Z_d calibration was made for.
  std::string perception_fingerprint;
  std::string name;
  std::uint64_t seed = 1;
  double duration = 0.0;    // s
  double time_step = 1e-3;  // s
  double log_period = 1e-2; // s

  Eigen::Vector2d floor_size = Eigen::Vector2d(14.0, 10.0);
  std::vector<StationConfig> stations;
  std::vector<OccluderConfig> occluders;

  std::string urdf_path;  // resolved
  std::string root_link = "world", arm_root_link = "base_link", tool_link = "tool";
  std::vector<WorkerConfig> workers;

  std::vector<std::pair<int, int>> edges;  // 0-based worker indices
  int leader = 0;

  control::CellControllerConfig controller;  // incl. safety.method (default shield)
  // Whether safety.shield.sigma_k / z_d_min were written: when not, they
  // follow the verdict's Z_d (validation.ssm.uncertainty_sigmas, a
  // calibration's k, and position_uncertainty); when written, they may not
  // be below it (the shield verifies against at least what it is judged by).
  bool shield_sigma_k_declared = false, shield_z_d_min_declared = false;
  double envelope_margin = 0.1;  // m: added to every part of the formation's declared envelope (tracking error)
  double base_drift_margin = 0.35;  // m: added to each base disc: a base lags its grasp by up to 0.33 m at
                                    // 1.25x nominal speed in the paper cell (tests/sim/formation_geometry_test.cc)
  double initial_error_position = 0.0;     // m, std of each agent's prior on x
  double initial_error_orientation = 0.0;  // rad

  std::vector<WaypointConfig> waypoints;
  std::vector<LoadConfig> loads;
  // The persons in the cell (at least one): `operator:` is one, `operators:`
  // a list. The first is "the operator" of the logs' p_o columns.
  std::vector<PersonConfig> persons;

  std::string mesh_dir;        // resolved: cell/ and human/ meshes
  bool world_enabled = true;   // the Bullet world (contacts); off: kinematics only
  double world_margin = 0.001; // m, Bullet collision margin of every hull
  double world_period = 0.001; // s, how often contacts are detected
  PerceptionConfig perception;
  std::vector<WatcherConfig> watchers;
  ValidationConfig validation;
};

// One field set from outside the file: `path` in the scenario's own key
// notation (`operator.script[5].speed`), `value` as YAML text (`1.4`, `[1, 2]`).
struct FieldOverride {
  std::string path, value;
};
// Parses "PATH=VALUE"; throws ScenarioError when there is no '='.
FieldOverride ParseOverride(const std::string& text);

// Reads and validates `path`, with `overrides` applied to its fields first
// (each then checked as if the file said so; a wrong path names the keys
// valid at that level). Relative paths inside (the URDF) are resolved
// against the scenario's folder. Throws ScenarioError listing every problem.
ScenarioConfig LoadScenario(const std::string& path, const std::vector<FieldOverride>& overrides = {});
// Same, from YAML text; `source` names it in messages, `base_dir` resolves paths.
ScenarioConfig LoadScenarioFromString(const std::string& yaml, const std::string& source,
                                      const std::string& base_dir,
                                      const std::vector<FieldOverride>& overrides = {});

// Semantic checks of a parsed (or hand-built) scenario; appends problems.
void ValidateScenario(const ScenarioConfig& config, std::vector<std::string>* problems);

}  // namespace safecell::scenario
