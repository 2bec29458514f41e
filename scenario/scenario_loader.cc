// YAML -> ScenarioConfig. Every problem is collected with its field path
// and reported at once; nothing the user wrote wrong gets a silent default.
// One Loader (scenario/loader.h) reads every section, one method a section,
// because later sections resolve names the earlier ones defined (stations,
// workers, loads): here the file, the cell, the robots, the graph, the
// network and the control; the task and the persons in person_section.cc.
// The sections that name nothing are files of their own (safety_section.cc;
// perception_section.cc with the watchers; validation_section.cc with the
// world), and so is the drawing of a random walk (random_walk.cc).

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "control/graph.h"
#include "scenario/scenario.h"
#include "scenario/loader.h"
#include "scenario/yaml_reader.h"

namespace safecell::scenario {

using namespace internal;

namespace internal {

void Loader::Load(const YAML::Node& root) {
  MapReader top(root, "", &problems);
  if (!top.ok()) return;
  top.String("scenario", &cfg.name, true);
  long seed = 1;
  if (top.Integer("seed", &seed, true)) {
    if (seed < 0) top.Problem("seed", "must be >= 0, got " + std::to_string(seed));
    cfg.seed = static_cast<std::uint64_t>(seed);
  }
  top.Number("duration", &cfg.duration, true);
  top.Number("time_step", &cfg.time_step, false);
  top.Number("log_period", &cfg.log_period, false);
  Cell(top.Child("cell", true), top.PathOf("cell"));
  Robots(top.Child("robots", true), top.PathOf("robots"));
  Graph(top.Child("graph", true), top.PathOf("graph"));
  Network(top.Child("network", false), top.PathOf("network"));
  Control(top.Child("control", true), top.PathOf("control"));
  ReadSafetySection(top.Child("safety", true), top.PathOf("safety"), &cfg, &problems);
  Task(top.Child("task", true), top.PathOf("task"));
  Persons(top);
  ReadPerceptionSection(top.Child("perception", false), top.PathOf("perception"), &cfg, &problems);
  ReadWorldSection(top.Child("world", false), top.PathOf("world"), &cfg, &problems);
  ReadValidationSection(top.Child("validation", false), top.PathOf("validation"), &cfg, &problems);
  ReadWatchersSection(top, &cfg, &problems);
  cfg.perception_fingerprint = PerceptionFingerprint(cfg);
}

void Loader::Cell(const YAML::Node& n, const std::string& path) {
  if (!n) return;
  MapReader m(n, path, &problems);
  Eigen::VectorXd v;
  if (m.Vector("floor_size", 2, &v, true)) cfg.floor_size = Eigen::Vector2d(v(0), v(1));
  std::string meshes;
  if (m.String("meshes", &meshes, true)) {
    cfg.mesh_dir = Resolve(meshes);
    std::error_code ec;
    if (!std::filesystem::is_directory(cfg.mesh_dir, ec)) {
      m.Problem("meshes", "folder '" + cfg.mesh_dir + "' does not exist (relative paths are relative to the scenario's folder)");
    }
  }
  ForEach(m, "stations", true, [&](const YAML::Node& s, const std::string& sp) {
    MapReader r(s, sp, &problems);
    StationConfig st;
    std::string kind;
    r.String("name", &st.name, true);
    if (r.String("kind", &kind, true)) {
      if (kind == "picking") st.kind = StationConfig::Kind::kPicking;
      else if (kind == "depositing") st.kind = StationConfig::Kind::kDepositing;
      else if (kind == "operator_base") st.kind = StationConfig::Kind::kOperatorBase;
      else if (kind == "waypoint") st.kind = StationConfig::Kind::kWaypoint;
      else r.Problem("kind", "must be one of picking, depositing, operator_base, waypoint; got '" + kind + "'");
    }
    if (r.Vector("position", 2, &v, true)) st.position = Eigen::Vector3d(v(0), v(1), 0.0);
    if (!st.name.empty()) {
      if (station_index.count(st.name)) r.Problem("name", "station '" + st.name + "' is defined twice");
      station_index[st.name] = static_cast<int>(cfg.stations.size());
    }
    cfg.stations.push_back(st);
  });
  ForEach(m, "occluders", false, [&](const YAML::Node& s, const std::string& sp) {
    MapReader r(s, sp, &problems);
    OccluderConfig oc;
    r.String("name", &oc.name, true);
    if (r.Vector("position", 2, &v, true)) oc.position = Eigen::Vector2d(v(0), v(1));
    if (r.Vector("size", 3, &v, true)) oc.size = Eigen::Vector3d(v(0), v(1), v(2));
    double yaw_deg = 0.0;
    if (r.Number("yaw_deg", &yaw_deg, false)) oc.yaw = yaw_deg * M_PI / 180.0;
    if (!oc.name.empty()) {
      if (station_index.count(oc.name) || occluder_names.count(oc.name)) {
        r.Problem("name", "'" + oc.name + "' already names a station or an occluder (each solid needs its own name)");
      }
      occluder_names.insert(oc.name);
    }
    cfg.occluders.push_back(oc);
  });
}

std::string Loader::Resolve(const std::string& p) const {
  namespace fs = std::filesystem;
  const fs::path fp(p);
  return (fp.is_absolute() ? fp : fs::path(base_dir) / fp).lexically_normal().string();
}

void Loader::Robots(const YAML::Node& n, const std::string& path) {
  if (!n) return;
  MapReader m(n, path, &problems);
  std::string urdf;
  if (m.String("urdf", &urdf, true)) {
    namespace fs = std::filesystem;
    fs::path p(urdf);
    cfg.urdf_path = (p.is_absolute() ? p : fs::path(base_dir) / p).lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(cfg.urdf_path, ec)) {
      m.Problem("urdf", "file '" + cfg.urdf_path + "' does not exist (relative paths are relative to the scenario's folder)");
    }
  }
  m.String("root_link", &cfg.root_link, false);
  m.String("arm_root_link", &cfg.arm_root_link, false);
  m.String("tool_link", &cfg.tool_link, false);
  ForEach(m, "workers", true, [&](const YAML::Node& w, const std::string& wp) {
    MapReader r(w, wp, &problems);
    WorkerConfig wc;
    Eigen::VectorXd v;
    r.String("name", &wc.name, true);
    if (r.Vector("base_start", 2, &v, true)) wc.base_start = Eigen::Vector2d(v(0), v(1));
    if (r.Vector("arm_seed_deg", 6, &v, true)) wc.arm_seed = v * kDeg;
    YAML::Node g = r.Child("grasp", true);
    if (g) {
      MapReader gr(g, r.PathOf("grasp"), &problems);
      if (gr.Vector("position", 3, &v, true)) wc.grasp_p_L = V3(v);
      if (gr.Vector("ypr_deg", 3, &v, true)) wc.grasp_o = V3(v) * kDeg;
    }
    if (!wc.name.empty()) {
      if (worker_index.count(wc.name)) r.Problem("name", "worker '" + wc.name + "' is defined twice");
      worker_index[wc.name] = static_cast<int>(cfg.workers.size());
    }
    cfg.workers.push_back(wc);
  });
}

int Loader::WorkerRef(const YAML::Node& n, const std::string& path) {
  if (!n.IsScalar()) {
    problems.push_back(path + ": must name a worker, got " + TypeName(n));
    return -1;
  }
  const std::string name = n.as<std::string>();
  auto it = worker_index.find(name);
  if (it == worker_index.end()) {
    std::string names;
    for (const auto& [k, i] : worker_index) names += (names.empty() ? "" : ", ") + k;
    problems.push_back(path + ": '" + name + "' is not a worker (workers: " + names + ")");
    return -1;
  }
  return it->second;
}

void Loader::Graph(const YAML::Node& n, const std::string& path) {
  if (!n) return;
  MapReader m(n, path, &problems);
  YAML::Node leader = m.Child("leader", true);
  if (leader) cfg.leader = WorkerRef(leader, m.PathOf("leader"));
  ForEach(m, "edges", true, [&](const YAML::Node& e, const std::string& ep) {
    if (!e.IsSequence() || e.size() != 2) {
      problems.push_back(ep + ": an edge is a list of two worker names, got " + MapReader::Describe(e));
      return;
    }
    const int a = WorkerRef(e[0], Index(ep, 0)), b = WorkerRef(e[1], Index(ep, 1));
    if (a >= 0 && b >= 0) {
      if (a == b) problems.push_back(ep + ": an edge must join two different workers");
      else cfg.edges.emplace_back(a, b);
    }
  });
}

void Loader::Network(const YAML::Node& n, const std::string& path) {
  if (!n) return;
  MapReader m(n, path, &problems);
  long delay = cfg.controller.bus.delay_ticks;
  if (m.Integer("delay_ticks", &delay, false)) {
    if (delay < 1) m.Problem("delay_ticks", "must be >= 1 (messages arrive at the earliest next tick), got " + std::to_string(delay));
    cfg.controller.bus.delay_ticks = static_cast<int>(delay);
  }
  double p = 0.0;
  if (m.Number("drop_probability", &p, false)) {
    if (!(p >= 0.0 && p < 1.0)) m.Problem("drop_probability", "must be in [0, 1), got " + std::to_string(p));
    cfg.controller.bus.drop_probability = p;
  }
}

void Loader::Control(const YAML::Node& n, const std::string& path) {
  if (!n) return;
  MapReader m(n, path, &problems);
  auto& g = cfg.controller.gains;
  Positive(m, "k1", &g.estimator.k1, true);
  Positive(m, "k2", &g.estimator.k2, true);
  Positive(m, "k_o", &g.observer.k_o, true);
  Positive(m, "k_sigma", &g.observer.k_sigma, true);
  Positive(m, "lambda_sigma", &g.local.lambda_sigma, true);
  Positive(m, "damping_threshold", &g.local.damping_threshold, false);
  Positive(m, "damping_max", &g.local.damping_max, false);
  if (m.Number("null_space_gain", &g.local.null_space_gain, false) && g.local.null_space_gain < 0.0) {
    m.Problem("null_space_gain", "must be >= 0 (0 disables the posture task)");
  }
  YAML::Node e = m.Child("initial_estimate_error", false);
  if (e) {
    MapReader r(e, m.PathOf("initial_estimate_error"), &problems);
    if (r.Number("position", &cfg.initial_error_position, true) && cfg.initial_error_position < 0.0)
      r.Problem("position", "must be >= 0 (m)");
    if (r.Number("orientation", &cfg.initial_error_orientation, true) && cfg.initial_error_orientation < 0.0)
      r.Problem("orientation", "must be >= 0 (rad)");
  }
  YAML::Node h = m.Child("start_hold", false);
  if (h) {
    MapReader r(h, m.PathOf("start_hold"), &problems);
    control::StartHoldParams& sh = cfg.controller.start;
    r.Bool("enabled", &sh.enabled, false);
    Positive(r, "tolerance", &sh.tolerance, false);
    Positive(r, "timeout", &sh.timeout, false);
  }
}

}  // namespace internal

namespace {

// The shield's uncertainty term is never below the verdict's Z_d (its
// ShieldParams promise): unwritten, safety.shield.sigma_k and z_d_min take
// validation.ssm's uncertainty_sigmas (a calibration's k) and
// position_uncertainty; written lower, the scenario is refused.
void ShieldFollowsTheVerdictsZd(ScenarioConfig* cfg, std::vector<std::string>* problems) {
  auto follow = [&](bool declared, double* shield, double verdict, const char* field, const char* verdict_field,
                    const char* unit) {
    if (!declared) {
      *shield = verdict;
    } else if (*shield < verdict - 1e-12) {
      problems->push_back(std::string("safety.shield.") + field + ": " + std::to_string(*shield) + unit +
                          " is below the verdict's validation.ssm." + verdict_field + " (" + std::to_string(verdict) +
                          unit + "): the shield would verify against a smaller Z_d than the run is judged by; "
                          "raise it, or leave it out to take the verdict's");
    }
  };
  auto& sh = cfg->controller.safety.shield;
  const validation::SsmParams& v = cfg->validation.ssm;
  follow(cfg->shield_sigma_k_declared, &sh.sigma_k, v.uncertainty_sigmas, "sigma_k", "uncertainty_sigmas", "");
  follow(cfg->shield_z_d_min_declared, &sh.z_d_min, v.position_uncertainty, "z_d_min", "position_uncertainty", " m");
}

}  // namespace

ScenarioConfig LoadScenarioFromString(const std::string& yaml, const std::string& source, const std::string& base_dir,
                                      const std::vector<FieldOverride>& overrides) {
  YAML::Node root = ResolveBase(ParseScenarioDocument(yaml, source), source, base_dir);
  std::vector<std::string> set_problems;
  ApplyOverrides(root, overrides, &set_problems);
  if (!set_problems.empty()) throw ScenarioError(source, set_problems);
  std::vector<std::string> formation_problems;
  ExpandFormation(root, &formation_problems);
  if (!formation_problems.empty()) throw ScenarioError(source, formation_problems);
  Loader loader;
  loader.base_dir = base_dir;
  loader.cfg.source = source;
  loader.cfg.resolved_text = EmitScenario(root);
  loader.Load(root);
  // Semantic checks only make sense on a structurally sound file; they still
  // run when the problems so far are elsewhere.
  ValidateScenario(loader.cfg, &loader.problems);
  // A Z_d calibration's fit is judged on a sound scenario only (a wrong value
  // elsewhere would also move the fingerprint: one problem, not two).
  if (loader.problems.empty()) ApplyZdCalibration(root, &loader.cfg, &loader.problems);
  if (loader.problems.empty()) ShieldFollowsTheVerdictsZd(&loader.cfg, &loader.problems);
  if (!loader.problems.empty()) throw ScenarioError(source, loader.problems);
  return loader.cfg;
}

ScenarioConfig LoadScenario(const std::string& path, const std::vector<FieldOverride>& overrides) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw ScenarioError(path, {"file does not exist or is not a regular file; check the path (try scenarios/paper.yaml)"});
  }
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in) throw ScenarioError(path, {"could not be read"});
  return LoadScenarioFromString(ss.str(), path, fs::path(path).parent_path().string(), overrides);
}

}  // namespace safecell::scenario
