#include "scenario/field_bounds.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>

namespace safecell::scenario {

namespace {

constexpr bool kInt = true, kReal = false;
constexpr double kBig = 1e6;  // the upper bound of a gain: far above any tuned one, far below a typo or an attack

const std::vector<FieldBound> kBounds = {
    // The run.
    {"seed", 0, 9.2e18, "", kInt, "a 64-bit seed"},
    {"duration", 0, 86400, "s", kReal, "one day simulated at most (the longest scenario is an hour-long shift)"},
    {"time_step", 1e-5, 0.01, "s", kReal, "the control loop runs at 100 Hz or faster"},
    {"log_period", 1e-4, 60, "s", kReal, "one row per 0.1 ms .. per minute"},
    // The cell.
    {"cell.floor_size[]", 2, 200, "m", kReal, "a floor from 2 x 2 m to a hall"},
    {"cell.stations[].position[]", -100, 100, "m", kReal, "within a 200 m hall"},
    {"cell.occluders[].position[]", -100, 100, "m", kReal, "within a 200 m hall"},
    {"cell.occluders[].size[]", 0.01, 50, "m", kReal, "a box from 1 cm to a 50 m wall"},
    {"cell.occluders[].yaw_deg", -360, 360, "deg", kReal, "an angle"},
    // The robots.
    {"robots.workers[].base_start[]", -100, 100, "m", kReal, "within a 200 m hall"},
    {"robots.workers[].arm_seed_deg[]", -360, 360, "deg", kReal, "a joint angle"},
    {"robots.workers[].grasp.position[]", -5, 5, "m", kReal, "a grasp point on the load, in its frame"},
    {"robots.workers[].grasp.ypr_deg[]", -360, 360, "deg", kReal, "an angle"},
    {"robots.formation.count", 2, 24, "", kInt, "a team of 2 to 24 workers (the worker guard)"},
    {"robots.formation.radius", 0.5, 5, "m", kReal, "bases around the load, within the arm's reach of it"},
    {"robots.formation.grasp_radius", 0.05, 2, "m", kReal, "grasp points on the load"},
    {"robots.formation.start_deg", -360, 360, "deg", kReal, "the first worker's angle in the load frame"},
    {"robots.formation.arm_seed_deg[]", -360, 360, "deg", kReal, "a joint angle"},
    {"network.delay_ticks", 0, 1000, "ticks", kInt, "one second at 1 kHz; every message in flight is buffered"},
    {"network.drop_probability", 0, 1, "", kReal, "a probability"},
    // The controller.
    {"control.k1", 0, kBig, "", kReal, "a gain (> 0)"},
    {"control.k2", 0, kBig, "", kReal, "a gain (> 0)"},
    {"control.k_o", 0, kBig, "", kReal, "a gain (> 0)"},
    {"control.k_sigma", 0, kBig, "", kReal, "a gain (> 0)"},
    {"control.lambda_sigma", 0, kBig, "", kReal, "a gain (> 0)"},
    {"control.damping_threshold", 0, 1, "", kReal, "a singular value of the Jacobian"},
    {"control.damping_max", 0, 1, "", kReal, "a damping factor"},
    {"control.null_space_gain", 0, 1e3, "", kReal, "a gain (0 = off)"},
    {"control.initial_estimate_error.position", 0, 1, "m", kReal, "a prior's std"},
    {"control.initial_estimate_error.orientation", 0, 3.2, "rad", kReal, "a prior's std, at most pi"},
    {"control.start_hold.tolerance", 0, 0.1, "m", kReal, "each agent's residual that opens the start gate"},
    {"control.start_hold.timeout", 0, 3600, "s", kReal, "when a still-closed start gate is reported"},
    // The safety layer.
    {"safety.f_min", 0, 1e3, "", kReal, "the paper requires f_min >= 0"},
    {"safety.weights.g1", 0, 1e3, "", kReal, "a weight (> 0)"},
    {"safety.weights.g2", 0, 1e3, "", kReal, "a weight (> 0)"},
    {"safety.weights.g3", 0, 1e3, "", kReal, "a weight (> 0)"},
    {"safety.weights.k_a1", 0, 1e3, "", kReal, "a weight (> 0)"},
    {"safety.weights.k_a2", 0, 1e3, "", kReal, "a weight (> 0)"},
    {"safety.weights.a0", 0, 1e3, "", kReal, "a weight (>= 0)"},
    {"safety.scaling.k_d", 0, 1e3, "", kReal, "a gain (> 0)"},
    {"safety.scaling.k_p", 0, 1e3, "", kReal, "a gain (> 0)"},
    {"safety.scaling.max_rate", 1, 10, "", kReal, "the path rate's catch-up bound, >= the nominal rate 1 (the paper's law, the protective layer; the shield's: safety.shield.catch_up_rate)"},
    {"safety.scaling.max_accel", 0, 100, "1/s", kReal, "a path acceleration (> 0; the catch-up's of the paper's law and the protective layer; the shield's: safety.shield.catch_up_accel)"},
    {"safety.scaling.max_path_accel", 0, 1000, "1/s^2", kReal, "a path acceleration (> 0)"},
    {"safety.scaling.return_tol", 0, 1, "s", kReal, "a tolerance (> 0)"},
    {"safety.impedance.M[]", 0, kBig, "kg", kReal, "a positive-definite diagonal"},
    {"safety.impedance.D[]", 0, kBig, "N s/m", kReal, "a positive-definite diagonal"},
    {"safety.impedance.K[]", 0, kBig, "N/m", kReal, "a positive-definite diagonal"},
    {"safety.impedance.k_r1", 0, 1e4, "", kReal, "a gain (> 0)"},
    {"safety.impedance.k_r2", 0, 1e4, "", kReal, "a gain (> 0)"},
    {"safety.impedance.delta_d", 0, 20, "m", kReal, "a distance"},
    {"safety.impedance.beta1_width", 0, 10, "m", kReal, "a width (> 0)"},
    {"safety.impedance.beta2_width", 0, 10, "m/s", kReal, "a width (> 0)"},
    {"safety.impedance.return_tol_p", 0, 1, "m", kReal, "a tolerance (> 0)"},
    {"safety.impedance.return_tol_v", 0, 1, "m/s", kReal, "a tolerance (> 0)"},
    {"safety.protective.v_human", 1.6, 5, "m/s", kReal, "ISO 13855's 1.6 m/s is the least; 5 m/s is a sprint"},
    {"safety.protective.t_reaction", 0, 5, "s", kReal, "a reaction time (> 0)"},
    {"safety.protective.brake_accel", 0, 100, "1/s^2", kReal, "a path deceleration (> 0)"},
    {"safety.protective.intrusion", 0, 2, "m", kReal, "ISO 13855's C"},
    {"safety.protective.body_radius", 0, 2, "m", kReal, "a body's half width"},
    {"safety.protective.sigma_k", 0, 10, "", kReal, "sigmas of the estimate"},
    {"safety.protective.z_d_min", 0, 2, "m", kReal, "a distance"},
    {"safety.protective.switch_margin", 0, 10, "m", kReal, "a distance"},
    {"safety.protective.release_margin", 0, 10, "m", kReal, "a distance"},
    {"safety.protective.release_hold", 0, 60, "s", kReal, "a time"},
    {"safety.protective.release_horizon", 0, 60, "s", kReal, "nominal seconds of path"},
    {"safety.protective.evade_speed", 0, 5, "m/s", kReal, "a speed (> 0)"},
    {"safety.protective.evade_accel", 0, 50, "m/s^2", kReal, "an acceleration (> 0)"},
    {"safety.protective.evade_gain", 0, 100, "1/s", kReal, "a gain (> 0)"},
    {"safety.protective.response_time", 0, 10, "s", kReal, "a time (> 0)"},
    {"safety.protective.return_speed", 0, 5, "m/s", kReal, "a speed (> 0)"},
    {"safety.protective.return_gain", 0, 100, "1/s", kReal, "a gain (> 0)"},
    {"safety.protective.return_tol", 0, 1, "m", kReal, "a tolerance (> 0)"},
    {"safety.protective.obstacle_clearance", 0, 2, "m", kReal, "a distance"},
    {"safety.protective.obstacle_rate", 0, 100, "1/s", kReal, "a barrier rate (> 0)"},
    {"safety.protective.envelope_margin", 0, 2, "m", kReal, "a distance"},
    {"safety.protective.base_drift_margin", 0, 2, "m", kReal, "a distance"},
    {"safety.shield.human_speed", 0, 10, "m/s", kReal, "a walking or running speed (>= 1.6)"},
    {"safety.shield.human_speed_near", 0, 10, "m/s", kReal, "a speed (>= 2.0)"},
    {"safety.shield.limb_speed", 0, 10, "m/s", kReal, "a hand's speed (>= 1.6)"},
    {"safety.shield.reach_radius", 0, 3, "m", kReal, "a distance"},
    {"safety.shield.sigma_k", 0, 10, "", kReal, "a number of standard deviations"},
    {"safety.shield.z_d_min", 0, 2, "m", kReal, "a distance"},
    {"safety.shield.t_reaction", 0, 5, "s", kReal, "a latency"},
    {"safety.shield.intrusion", 0, 2, "m", kReal, "a distance"},
    {"safety.shield.stop_decel", 0, 100, "1/s^2", kReal, "a path-rate deceleration (> 0)"},
    {"safety.shield.stop_time_min", 0, 10, "s", kReal, "a time (> 0)"},
    {"safety.shield.brake_accel", 0, 100, "1/s^2", kReal, "a path-rate deceleration (> 0)"},
    {"safety.shield.interval", 0, 1, "s", kReal, "a time step of the verification (> 0)"},
    {"safety.shield.reserve_margin", 0, 5, "m", kReal, "a distance"},
    {"safety.shield.crawl_rate", 0, 1, "", kReal, "a path rate (1 = nominal)"},
    {"safety.shield.resume_margin", 0, 5, "m", kReal, "a distance"},
    {"safety.shield.resume_hold", 0, 60, "s", kReal, "a time"},
    {"safety.shield.catch_up_rate", 1, 10, "", kReal, "the catch-up's path rate bound, >= the nominal rate 1"},
    {"safety.shield.catch_up_joint_fraction", 0, 1, "", kReal, "a share of a joint's velocity limit, in (0, 1]"},
    {"safety.shield.catch_up_accel", 0, 100, "1/s", kReal, "a path acceleration (> 0, <= scaling.max_path_accel)"},
    {"safety.shield.envelope_margin", 0, 2, "m", kReal, "a distance"},
    {"safety.shield.base_drift_margin", 0, 2, "m", kReal, "a distance"},
    // The task.
    {"task.loads[].at[]", -100, 100, "m", kReal, "within a 200 m hall"},
    {"task.loads[].height", 0, 3, "m", kReal, "above the floor, within the arms' reach"},
    {"task.loads[].yaw_deg", -360, 360, "deg", kReal, "an angle"},
    {"task.waypoints[].at[]", -100, 100, "m", kReal, "within a 200 m hall"},
    {"task.waypoints[].height", 0, 3, "m", kReal, "above the floor, within the arms' reach"},
    {"task.waypoints[].yaw_deg", -360, 360, "deg", kReal, "an angle"},
    {"task.waypoints[].move", 0, 3600, "s", kReal, "a leg of at most an hour"},
    {"task.waypoints[].dwell", 0, 3600, "s", kReal, "a dwell of at most an hour"},
    // The persons (operator: and each of operators:).
    {"operator.start[]", -100, 100, "m", kReal, "within a 200 m hall"},
    {"operator.stature", 1.0, 2.2, "m", kReal, "the body's proportions are those of an adult"},
    {"operator.repeat", 1, 10000, "", kInt, "the script run again and again (a shift)"},
    {"operator.ramp_time", 0, 10, "s", kReal, "a time to reach walking speed (> 0)"},
    {"operator.random_walk.seed", 0, 9.0e15, "", kInt, "a seed (a sweep varies it to draw walks)"},
    {"operator.random_walk.legs", 0, 1000, "", kInt, "walks between drawn points"},
    {"operator.random_walk.start_pause[]", 0, 3600, "s", kReal, "a wait of at most an hour"},
    {"operator.random_walk.speed[]", 0.1, 10, "m/s", kReal, "a walking or running speed"},
    {"operator.random_walk.pause[]", 0, 3600, "s", kReal, "a pause of at most an hour"},
    {"operator.random_walk.area_min[]", -100, 100, "m", kReal, "within a 200 m hall"},
    {"operator.random_walk.area_max[]", -100, 100, "m", kReal, "within a 200 m hall"},
    {"operator.random_walk.clearance", 0, 5, "m", kReal, "a distance"},
    {"operator.random_walk.min_leg", 0, 50, "m", kReal, "a distance"},
    {"operator.random_walk.exit[]", -100, 100, "m", kReal, "within a 200 m hall"},
    {"operator.gestures[].reach[]", -100, 100, "m", kReal, "a point within the hall"},
    {"operator.gestures[].at", 0, 86400, "s", kReal, "within a day"},
    {"operator.gestures[].duration", 0, 600, "s", kReal, "a reach of at most 10 min (> 0)"},
    {"operator.script[].walk_to[]", -100, 100, "m", kReal, "within a 200 m hall"},
    {"operator.script[].speed", 0, 3, "m/s", kReal, "a walk or a run (ISO 13855 assumes 1.6, a run 2.0)"},
    {"operator.script[].pause", 0, 86400, "s", kReal, "within a day"},
    // The world and the validation.
    {"world.margin", 0, 0.01, "m", kReal, "Bullet inflates every hull by it (> 0)"},
    {"world.period", 1e-4, 1, "s", kReal, "contacts at least once a second"},
    {"validation.min_human_clearance", 0, 10, "m", kReal, "a distance"},
    {"validation.ssm.human_speed", 0, 5, "m/s", kReal, "a speed (> 0)"},
    {"validation.ssm.human_speed_near", 0, 5, "m/s", kReal, "ISO 13855's K within 0.5 m (>= human_speed)"},
    {"validation.ssm.limb_speed", 0, 10, "m/s", kReal, "a limb's least speed (> 0; SaRA: 2 m/s)"},
    {"validation.ssm.reaction_time", 0, 5, "s", kReal, "a time"},
    {"validation.ssm.robot_deceleration", 0, 100, "m/s^2", kReal, "a deceleration (> 0)"},
    {"validation.ssm.intrusion", 0, 2, "m", kReal, "ISO 13855's C"},
    {"validation.ssm.position_uncertainty", 0, 5, "m", kReal, "a distance"},
    {"validation.ssm.uncertainty_sigmas", 0, 10, "", kReal, "sigmas (> 0)"},
    {"validation.ssm.robot_uncertainty", 0, 1, "m", kReal, "a distance"},
    // Perception and the watchers.
    {"perception.latency", 0, 10, "s", kReal, "a delay"},
    {"perception.measurement.detection_sigma_px", 0, 100, "px", kReal, "the detector's centroid noise"},
    {"perception.measurement.height_std", 0, 1, "m", kReal, "the chest-height prior's std"},
    {"perception.measurement.min_fill", 0, 1, "", kReal, "a share of the predicted footprint"},
    {"perception.measurement.bias_fraction", 0, 1, "", kReal, "a share of the vest's image radius"},
    {"perception.measurement.bias_per_loss", 0, 1, "", kReal, "the radius's share per share of footprint lost"},
    {"perception.measurement.bias_fraction_v", 0, 1, "", kReal, "a share of the vest's image radius, up her body"},
    {"perception.measurement.bias_per_loss_v", 0, 1, "", kReal, "the radius's share per share of footprint lost, up her body"},
    {"perception.measurement.bias_per_height_loss_v", 0, 1, "", kReal, "the half height's share per share of the vest's height missing, up her body"},
    {"perception.measurement.bias_floor_px", 0, 100, "px", kReal, "the vest centroid's least bias"},
    {"perception.tracker.accel_psd", 0, 100, "m^2/s^3", kReal, "the constant-velocity model's white acceleration (> 0)"},
    {"perception.tracker.jerk_psd", 0, 1e4, "m^2/s^5", kReal, "the constant-acceleration model's white jerk (> 0)"},
    {"perception.tracker.mean_sojourn_s", 0, 60, "s", kReal, "the IMM's mean time in one model (> 0)"},
    {"perception.lost_after", 0, 60, "s", kReal, "a time (> 0)"},
    {"perception.sensor.quantum_efficiency", 0, 1, "e-/photon", kReal, "EMVA 1288's eta"},
    {"perception.sensor.dark_noise_e", 0, 1000, "e-", kReal, "EMVA 1288's sigma_d"},
    {"perception.sensor.saturation_e", 1, 1e7, "e-", kReal, "EMVA 1288's mu_e,sat (the full well)"},
    {"perception.sensor.bit_depth", 8, 16, "bit", kInt, "the ADC's bits"},
    {"perception.sensor.gain_db", -20, 48, "dB", kReal, "an analogue gain"},
    {"perception.sensor.black_level_dn", 0, 255, "DN", kReal, "8-bit output values"},
    {"perception.sensor.photons_white_per_ms", 0, 1e9, "photons/ms", kReal, "the lighting (> 0)"},
    {"perception.sensor.exposure_ms", 0, 1000, "ms", kReal, "an exposure (> 0)"},
    {"perception.sensor.ae_target", 0, 1, "", kReal, "a fraction of full scale"},
    {"perception.sensor.ae_time_constant_s", 0, 60, "s", kReal, "a lag (> 0)"},
    {"perception.sensor.exposure_min_ms", 0, 1000, "ms", kReal, "an exposure (> 0)"},
    {"perception.sensor.exposure_max_ms", 0, 1000, "ms", kReal, "an exposure (> 0)"},
    {"perception.sensor.motion_blur_step_px", 0.05, 4, "px", kReal, "the image motion between sub-frames"},
    {"perception.link.jitter", 0, 10, "s", kReal, "a delay"},
    {"perception.link.drop_probability", 0, 1, "", kReal, "a probability"},
    {"watchers[].position[]", -1000, 1000, "m", kReal, "near the cell"},
    {"watchers[].look_at[]", -1000, 1000, "m", kReal, "near the cell"},
    {"watchers[].resolution[]", 16, 4096, "px", kInt, "a sensor's width and height"},
    {"watchers[].fov_y_deg", 5, 150, "deg", kReal, "a lens"},
    {"watchers[].fps", 0.1, 1000, "Hz", kReal, "a camera's frame rate"},
    {"watchers[].distortion[]", -10, 10, "", kReal, "OpenCV's k1 k2 p1 p2 k3"},
    {"watchers[].psf_sigma_px", 0, 5, "px", kReal, "the lens's blur (0: a perfect lens)"},
    {"watchers[].pixel_samples", 1, 4, "", kInt, "samples per pixel along each axis (anti-aliasing)"},
    {"watchers[].drop_probability", 0, 1, "", kReal, "a probability"},
    {"watchers[].faults[].from", 0, 86400, "s", kReal, "within a day"},
    {"watchers[].faults[].to", 0, 86400, "s", kReal, "within a day"},
};

std::mutex& SeenMutex() {
  static std::mutex m;
  return m;
}
std::set<std::string>& Unbounded() {
  static std::set<std::string> s;
  return s;
}
std::set<std::string>& Bounded() {
  static std::set<std::string> s;
  return s;
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g", v);
  return b;
}

}  // namespace

const std::vector<FieldBound>& FieldBounds() { return kBounds; }

std::string FieldPattern(const std::string& path) {
  // Every list index "[12]" becomes "[]" (one pass; read for every number).
  std::string p;
  p.reserve(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i] == '[') {
      std::size_t j = i + 1;
      while (j < path.size() && path[j] >= '0' && path[j] <= '9') ++j;
      if (j > i + 1 && j < path.size() && path[j] == ']') {
        p += "[]";
        i = j;
        continue;
      }
    }
    p += path[i];
  }
  if (p.rfind("operators[].", 0) == 0) p = "operator." + p.substr(12);
  return p;
}

const FieldBound* FindFieldBound(const std::string& path) {
  static const std::map<std::string, const FieldBound*> by_path = [] {
    std::map<std::string, const FieldBound*> m;
    for (const FieldBound& b : kBounds) m[b.path] = &b;
    return m;
  }();
  const auto it = by_path.find(FieldPattern(path));
  return it == by_path.end() ? nullptr : it->second;
}

bool CheckFieldBound(const std::string& path, double v, std::vector<std::string>* problems) {
  const FieldBound* b = FindFieldBound(path);
  {
    std::lock_guard<std::mutex> lock(SeenMutex());
    (b ? Bounded() : Unbounded()).insert(b ? std::string(b->path) : FieldPattern(path));
  }
  if (!b) return true;
  const std::string unit = *b->unit ? std::string(" ") + b->unit : "";
  if (b->integer && v != std::floor(v)) {
    problems->push_back(path + ": must be an integer, got " + Num(v) + " (it would be truncated)");
    return false;
  }
  if (!(v >= b->lo && v <= b->hi)) {
    problems->push_back(path + ": must be in [" + Num(b->lo) + ", " + Num(b->hi) + "]" + unit + ", got " + Num(v) +
                        " (" + b->why + ")");
    return false;
  }
  return true;
}

std::set<std::string> UnboundedFieldsSeen() {
  std::lock_guard<std::mutex> lock(SeenMutex());
  return Unbounded();
}

std::set<std::string> BoundedFieldsSeen() {
  std::lock_guard<std::mutex> lock(SeenMutex());
  return Bounded();
}

std::string FieldBoundsMarkdown() {
  std::string s =
      "# Scenario fields: the bounds of every number\n\n"
      "Generated from `scenario/field_bounds.cc` by `safecell fields`; a test keeps this page equal to it.\n"
      "A number outside its range, or a non-integer where an integer is due, is refused: `safecell validate`\n"
      "and `safecell run` exit with status 2 and name the field, the range and the reason. `[]` stands for\n"
      "any list index; `operator.` also stands for each person of `operators:`. Where a field must also be\n"
      "strictly positive (a gain), the loader says so separately.\n\n"
      "| field | min | max | unit | integer | why |\n|---|---|---|---|---|---|\n";
  for (const FieldBound& b : kBounds) {
    s += std::string("| `") + b.path + "` | " + Num(b.lo) + " | " + Num(b.hi) + " | " + b.unit + " | " +
         (b.integer ? "yes" : "") + " | " + b.why + " |\n";
  }
  s += "\nBeyond single fields, `safecell validate` refuses before anything runs: more than 1e8 ticks\n"
       "(duration / time_step), more than 5e6 log rows (duration / log_period), more than 24 workers, 8\n"
       "watchers or 8 persons, and two robots whose bases start closer than 1.15 m (their chassis would overlap).\n";
  return s;
}

}  // namespace safecell::scenario
