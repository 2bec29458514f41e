// The scenario's `perception:` section (the mode, the latency, the
// watchers' sensor: EMVA 1288 terms, the link to the leader, Z_d from a
// calibration file: `perception.z_d.calibration`) and its `watchers:` list
// (each camera: pose, optics, rate, faults). Every problem named by its
// field path.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "scenario/scenario.h"
#include "scenario/yaml_reader.h"
#include "validation/sha256.h"

namespace safecell::scenario {

const char* ToString(PerceptionMode mode) {
  return mode == PerceptionMode::kIdeal ? "ideal" : "watchers";
}

std::optional<PerceptionMode> ParsePerceptionMode(const std::string& text) {
  if (text == "ideal") return PerceptionMode::kIdeal;
  if (text == "watchers") return PerceptionMode::kWatchers;
  return std::nullopt;
}

}  // namespace safecell::scenario

namespace safecell::scenario::internal {

void ReadPerceptionSection(const YAML::Node &n, const std::string &path,
                           ScenarioConfig *config,
                           std::vector<std::string> *problems) {
  if (!n)
    return;
  MapReader m(n, path, problems);
  auto &p = config->perception;
  std::string mode = ToString(p.mode);
  if (m.String("mode", &mode, true)) {
    if (const auto parsed = ParsePerceptionMode(mode)) {
      p.mode = *parsed;
    } else {
      m.Problem("mode", "must be 'watchers' (camera estimates) or 'ideal' "
                        "(ground truth), got '" +
                            mode + "'");
    }
  }
  if (m.Number("latency", &p.latency, false) && p.latency < 0.0)
    m.Problem("latency", "must be >= 0 (s)");
  Positive(m, "lost_after", &p.lost_after, false);
  if (m.Has("noise")) {
    m.Child("noise", false); // known: the problem below says what replaced it
    m.Problem("noise",
              "was replaced by perception.sensor (EMVA 1288 terms: "
              "quantum_efficiency, dark_noise_e, "
              "saturation_e, bit_depth, gain_db, ...; "
              "docs/SCENARIO_FIELDS.md); delete it to use the defaults");
  }
  YAML::Node mn = m.Child("measurement", false);
  if (mn) {
    MapReader r(mn, m.PathOf("measurement"), problems);
    if (r.String("covariance", &p.covariance, false) && p.covariance != "geometric" && p.covariance != "constant") {
      r.Problem("covariance", "must be 'geometric' (from the rays and each blob's completeness) or 'constant' "
                              "(2 cm with two views, 8 cm with one), got '" + p.covariance + "'");
    }
    Positive(r, "detection_sigma_px", &p.detection_sigma_px, false);
    Positive(r, "height_std", &p.height_std, false);
    if (r.Number("min_fill", &p.min_fill, false) && !(p.min_fill >= 0.0 && p.min_fill < 1.0))
      r.Problem("min_fill", "must be in [0, 1) (the share of the vest's predicted footprint a blob needs)");
    // The centroid bias's terms, in [0, 1]: shares of the vest's image radius
    // (bias_per_height_loss_v: of its image half height).
    auto share = [&r](const char* key, double* v, const std::string& what) {
      if (r.Number(key, v, false) && !(*v >= 0.0 && *v <= 1.0)) r.Problem(key, "must be in [0, 1] (" + what + ")");
    };
    share("bias_fraction", &p.bias_fraction, "the vest centroid's bias, a share of its image radius");
    share("bias_per_loss", &p.bias_per_loss,
          "the centroid bias's growth, a share of the vest's image radius per share of its footprint lost");
    share("bias_fraction_v", &p.bias_fraction_v, "the vest centroid's bias up her body, a share of its image radius");
    share("bias_per_loss_v", &p.bias_per_loss_v,
          "the centroid bias's growth up her body, a share of the vest's image radius per share of the footprint lost");
    share("bias_per_height_loss_v", &p.bias_per_height_loss_v,
          "the centroid bias up her body, a share of the vest's image half height per share of that height missing");
    if (r.Number("bias_floor_px", &p.bias_floor_px, false) && p.bias_floor_px < 0.0)
      r.Problem("bias_floor_px", "must be >= 0 (px)");
  }
  YAML::Node tn = m.Child("tracker", false);
  if (tn) {
    MapReader r(tn, m.PathOf("tracker"), problems);
    auto &k = p.tracker;
    Positive(r, "accel_psd", &k.accel_psd, false);
    Positive(r, "jerk_psd", &k.jerk_psd, false);
    Positive(r, "mean_sojourn_s", &k.mean_sojourn_s, false);
  }
  YAML::Node sn = m.Child("sensor", false);
  if (sn) {
    MapReader r(sn, m.PathOf("sensor"), problems);
    auto &q = p.sensor;
    if (r.Number("quantum_efficiency", &q.quantum_efficiency, false) &&
        !(q.quantum_efficiency > 0.0 && q.quantum_efficiency <= 1.0)) {
      r.Problem("quantum_efficiency",
                "must be in (0, 1] (electrons per photon)");
    }
    if (r.Number("dark_noise_e", &q.dark_noise_e, false) &&
        q.dark_noise_e < 0.0)
      r.Problem("dark_noise_e", "must be >= 0 (e-)");
    Positive(r, "saturation_e", &q.saturation_e, false);
    long bits = 0;
    if (r.Integer("bit_depth", &bits, false)) {
      if (bits < 8 || bits > 16)
        r.Problem("bit_depth", "must be in 8..16 (the ADC's bits)");
      q.bit_depth = static_cast<int>(bits);
    }
    r.Number("gain_db", &q.gain_db, false);
    if (r.Number("black_level_dn", &q.black_level_dn, false) &&
        q.black_level_dn < 0.0)
      r.Problem("black_level_dn", "must be >= 0 (DN)");
    Positive(r, "photons_white_per_ms", &q.photons_white_per_ms, false);
    Positive(r, "exposure_ms", &q.exposure_ms, false);
    r.Bool("auto_exposure", &q.auto_exposure, false);
    if (r.Number("ae_target", &q.ae_target, false) &&
        !(q.ae_target > 0.0 && q.ae_target < 1.0))
      r.Problem("ae_target", "must be in (0, 1) (a fraction of full scale)");
    Positive(r, "ae_time_constant_s", &q.ae_time_constant_s, false);
    Positive(r, "exposure_min_ms", &q.exposure_min_ms, false);
    Positive(r, "exposure_max_ms", &q.exposure_max_ms, false);
    r.Bool("motion_blur", &q.motion_blur, false);
    if (r.Number("motion_blur_step_px", &q.motion_blur_step_px, false) &&
        !(q.motion_blur_step_px >= 0.05 && q.motion_blur_step_px <= 4.0))
      r.Problem("motion_blur_step_px",
                "must be in [0.05, 4] px (the image motion between sub-frames)");
    if (q.exposure_max_ms < q.exposure_min_ms) {
      r.Problem("exposure_max_ms",
                "(" + std::to_string(q.exposure_max_ms) +
                    " ms, 30 unless given) must be >= exposure_min_ms (" +
                    std::to_string(q.exposure_min_ms) + " ms)");
    }
  }
  YAML::Node zn = m.Child("z_d", false);
  if (zn) {
    MapReader r(zn, m.PathOf("z_d"), problems);
    r.String("calibration", &p.z_d_calibration, true);
  }
  YAML::Node ln = m.Child("link", false);
  if (ln) {
    MapReader r(ln, m.PathOf("link"), problems);
    if (r.Number("jitter", &p.link_jitter, false) && p.link_jitter < 0.0)
      r.Problem("jitter", "must be >= 0 (s)");
    if (r.Number("drop_probability", &p.link_drop_probability, false) &&
        !(p.link_drop_probability >= 0.0 && p.link_drop_probability < 1.0)) {
      r.Problem("drop_probability", "must be a probability in [0, 1)");
    }
  }
}

std::string PerceptionFingerprint(const ScenarioConfig &c) {
  // What makes the watchers' errors what they are, as read (defaults filled
  // in, so a file that states a default and one that leaves it out agree):
  // the cameras, the perception settings (but its mode, which --perception
  // sets, and z_d, which is the calibration's use), the cell's solids (its
  // floor, stations, occluders). Not the persons (their vests and statures),
  // the robots, nor the floor marks (operator bases, waypoints). A test sets every
  // bounded field of these sections and checks the fingerprint moves.
  std::ostringstream o;
  o.precision(17);
  auto vec = [&](const auto &m) {
    for (int i = 0; i < m.size(); ++i)
      o << m(i) << ' ';
  };
  o << "floor ";
  vec(c.floor_size);
  o << '\n';
  for (const StationConfig &st : c.stations) {
    // Operator bases and waypoints are floor marks, no solid: no camera sees them.
    if (st.kind == StationConfig::Kind::kOperatorBase || st.kind == StationConfig::Kind::kWaypoint)
      continue;
    o << "station " << st.name << ' ' << static_cast<int>(st.kind) << ' ';
    vec(st.position);
    o << '\n';
  }
  for (const OccluderConfig &oc : c.occluders) {
    o << "occluder " << oc.name << ' ';
    vec(oc.position);
    vec(oc.size);
    o << oc.yaw << '\n';
  }
  for (const WatcherConfig &w : c.watchers) {
    o << "watcher " << w.name << ' ';
    vec(w.position);
    vec(w.look_at);
    o << w.width << ' ' << w.height << ' ' << w.fov_y_deg << ' ' << w.fps << ' ';
    vec(w.distortion);
    o << w.psf_sigma_px << ' ' << w.pixel_samples << ' ' << w.drop_probability;
    for (const auto &f : w.faults)
      o << " fault " << f.kind << ' ' << f.from << ' ' << f.to;
    o << '\n';
  }
  const PerceptionConfig &p = c.perception;
  o << "perception " << p.latency << ' ' << p.lost_after << ' ' << p.link_jitter << ' '
    << p.link_drop_probability << ' ' << p.covariance << ' ' << p.detection_sigma_px << ' '
    << p.height_std << ' ' << p.min_fill << ' ' << p.bias_fraction << ' ' << p.bias_per_loss << ' ' << p.bias_fraction_v << ' ' << p.bias_per_loss_v << ' ' << p.bias_per_height_loss_v << ' '
    << p.bias_floor_px << '\n';
  // The estimator's own version: bumped when the code changes what an
  // estimate's covariance means (2: carried over the estimate's age).
  o << "estimator 2 tracker " << static_cast<int>(p.tracker.motion) << ' ' << p.tracker.accel_psd << ' '
    << p.tracker.jerk_psd << ' ' << p.tracker.mean_sojourn_s << '\n';
  const auto &q = p.sensor;
  o << "sensor " << q.quantum_efficiency << ' ' << q.dark_noise_e << ' ' << q.saturation_e << ' '
    << q.bit_depth << ' ' << q.gain_db << ' ' << q.black_level_dn << ' ' << q.photons_white_per_ms
    << ' ' << q.exposure_ms << ' ' << q.auto_exposure << ' ' << q.ae_target << ' '
    << q.ae_time_constant_s << ' ' << q.exposure_min_ms << ' ' << q.exposure_max_ms << ' '
    << q.motion_blur << ' ' << q.motion_blur_step_px << '\n';
  return validation::Sha256Hex(o.str());
}

void ApplyZdCalibration(const YAML::Node &root, ScenarioConfig *config,
                        std::vector<std::string> *problems) {
  const std::string &file = config->perception.z_d_calibration;
  if (file.empty())
    return;
  const std::string field = "perception.z_d.calibration";
  const std::string fix =
      "; make one with `safecell calibrate SCENARIO --walks 100 --out DIR` "
      "(DIR/calibration.json), or delete perception.z_d to declare Z_d "
      "(validation.ssm.uncertainty_sigmas, 3 unless given)";
  const YAML::Node v = root["validation"];
  if (v && v.IsMap() && v["ssm"] && v["ssm"].IsMap() &&
      v["ssm"]["uncertainty_sigmas"]) {
    problems->push_back(
        "validation.ssm.uncertainty_sigmas: is given with " + field +
        " ('" + file + "'): Z_d's sigmas come from one of them; delete one");
    return;
  }
  std::ifstream in(file);
  if (!in) {
    problems->push_back(field + ": cannot read '" + file + "'" + fix);
    return;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const std::exception &e) {
    problems->push_back(field + ": '" + file + "' is not JSON (" + e.what() +
                        ")" + fix);
    return;
  }
  auto bad = [&](const std::string &key, const std::string &what) {
    problems->push_back(field + ": '" + file + "': " + key + " " + what + fix);
  };
  if (!j.is_object() || j.value("format", "") != "safecell.calibration") {
    bad("format", "must be 'safecell.calibration' (a calibration.json of "
                  "`safecell calibrate`)");
    return;
  }
  if (!j.contains("version") || j["version"] != 1) {
    bad("version", "must be 1");
    return;
  }
  if (!j.contains("k") || !j["k"].is_number() ||
      !(j["k"].get<double>() > 0.0) || !std::isfinite(j["k"].get<double>()) ||
      j["k"].get<double>() > 20.0) {
    bad("k", "must be a number in (0, 20] (the inflation of sigma)");
    return;
  }
  if (!j.contains("cell_fingerprint") || !j["cell_fingerprint"].is_string()) {
    bad("cell_fingerprint", "is missing");
    return;
  }
  if (j["cell_fingerprint"].get<std::string>() !=
      config->perception_fingerprint) {
    bad("cell_fingerprint",
        "differs from this scenario's: the calibration was made with other "
        "watchers, perception settings or cell layout (made from '" +
            j.value("scenario", std::string("?")) +
            "'); calibrate this cell");
    return;
  }
  if (!j.contains("z_d_floor_m") || !j["z_d_floor_m"].is_number()) {
    bad("z_d_floor_m", "is missing (Z_d's floor the calibration assumed, m)");
    return;
  }
  const double floor = j["z_d_floor_m"].get<double>();
  if (config->validation.ssm.position_uncertainty < floor - 1e-12) {
    problems->push_back(
        field + ": '" + file + "' was made with Z_d's floor at " +
        std::to_string(floor) +
        " m; this scenario's validation.ssm.position_uncertainty (" +
        std::to_string(config->validation.ssm.position_uncertainty) +
        " m) is lower, so its k does not cover it: calibrate with this "
        "floor, or raise it");
    return;
  }
  const double k = j["k"].get<double>();
  config->validation.ssm.uncertainty_sigmas = k;
  char what[256];
  std::snprintf(
      what, sizeof(what),
      "%s: %ld walks, %ld tracked ticks, at most %.0e of them over", 
      std::filesystem::path(file).filename().string().c_str(),
      j.value("walks", 0L), j.value("tracked_ticks", 0L),
      j.value("target_exceedance", 0.0));
  config->validation.ssm.z_d_source = what;
}

void ReadWatchersSection(MapReader& top, ScenarioConfig* config, std::vector<std::string>* problems) {
  ForEach(top, "watchers", false, [&](const YAML::Node& n, const std::string& path) {
    MapReader w(n, path, problems);
    WatcherConfig wc;
    Eigen::VectorXd v;
    w.String("name", &wc.name, true);
    if (w.Vector("position", 3, &v, true)) wc.position = V3(v);
    if (w.Vector("look_at", 3, &v, true)) wc.look_at = V3(v);
    if (w.Vector("resolution", 2, &v, false)) {
      wc.width = static_cast<int>(v(0));
      wc.height = static_cast<int>(v(1));
      if (wc.width < 16 || wc.height < 16 || wc.width > 4096 || wc.height > 4096)
        w.Problem("resolution", "must be [width, height] in 16..4096 px");
    }
    if (w.Number("fov_y_deg", &wc.fov_y_deg, false) && !(wc.fov_y_deg > 5.0 && wc.fov_y_deg < 150.0))
      w.Problem("fov_y_deg", "must be in (5, 150) degrees");
    Positive(w, "fps", &wc.fps, false);
    if (w.Vector("distortion", 5, &v, false)) wc.distortion = v;
    w.Number("psf_sigma_px", &wc.psf_sigma_px, false);
    long samples = 1;
    if (w.Integer("pixel_samples", &samples, false)) wc.pixel_samples = static_cast<int>(samples);
    if (w.Number("drop_probability", &wc.drop_probability, false) &&
        !(wc.drop_probability >= 0.0 && wc.drop_probability <= 1.0)) {
      w.Problem("drop_probability", "must be a probability in [0, 1]");
    }
    ForEach(w, "faults", false, [&](const YAML::Node& fn, const std::string& fpath) {
      MapReader f(fn, fpath, problems);
      WatcherConfig::Fault fault;
      if (f.String("kind", &fault.kind, true) && fault.kind != "dark" && fault.kind != "freeze") {
        f.Problem("kind", "must be 'dark' (black frames) or 'freeze' (the last image again), got '" + fault.kind + "'");
      }
      f.Number("from", &fault.from, true);
      if (f.Number("to", &fault.to, true) && !(fault.to > fault.from)) {
        f.Problem("to", "must be later than from (the fault's window is [from, to) s)");
      }
      wc.faults.push_back(fault);
    });
    if ((wc.look_at - wc.position).norm() < 1e-6) w.Problem("look_at", "must differ from position");
    config->watchers.push_back(wc);
  });
}

}  // namespace safecell::scenario::internal
