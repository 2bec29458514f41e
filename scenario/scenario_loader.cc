// YAML -> ScenarioConfig. Every problem is collected with its field path
// and reported at once; nothing the user wrote wrong gets a silent default.
// One Loader reads every section, one method a section, because later
// sections resolve names the earlier ones defined (stations, workers,
// loads); the sections that name nothing are files of their own
// (safety_section.cc; perception_section.cc with the watchers;
// validation_section.cc with the world), and so is the drawing of a random
// walk (random_walk.cc); its reading stays here, since it keeps clear of the
// stations and may name its exit by one.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "control/graph.h"
#include "scenario/random_walk.h"
#include "scenario/scenario.h"
#include "scenario/yaml_reader.h"

namespace safecell::scenario {

using namespace internal;

namespace {

struct Loader {
  std::vector<std::string> problems;
  std::string base_dir;
  ScenarioConfig cfg;
  std::map<std::string, int> station_index, worker_index;
  std::set<std::string> occluder_names;

  void Load(const YAML::Node& root) {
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

  void Cell(const YAML::Node& n, const std::string& path) {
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

  std::string Resolve(const std::string& p) const {
    namespace fs = std::filesystem;
    const fs::path fp(p);
    return (fp.is_absolute() ? fp : fs::path(base_dir) / fp).lexically_normal().string();
  }

  void Robots(const YAML::Node& n, const std::string& path) {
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

  int WorkerRef(const YAML::Node& n, const std::string& path) {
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

  void Graph(const YAML::Node& n, const std::string& path) {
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

  void Network(const YAML::Node& n, const std::string& path) {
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

  void Control(const YAML::Node& n, const std::string& path) {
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

  // A point on the floor: a station name or [x, y].
  bool FloorPoint(const YAML::Node& n, const std::string& path, Eigen::Vector2d* out, std::string* label) {
    if (n.IsScalar() && station_index.count(n.as<std::string>())) {
      *label = n.as<std::string>();
      *out = cfg.stations[static_cast<size_t>(station_index[*label])].position.head<2>();
      return true;
    }
    Eigen::VectorXd v;
    if (n.IsSequence()) {
      if (!MapReader::ToVector(n, path, 2, &v, &problems)) return false;
      *out = Eigen::Vector2d(v(0), v(1));
      *label = "[" + std::to_string(v(0)) + ", " + std::to_string(v(1)) + "]";
      return true;
    }
    problems.push_back(path + ": must be a station name or [x, y], got " + MapReader::Describe(n));
    return false;
  }

  void Task(const YAML::Node& n, const std::string& path) {
    if (!n) return;
    MapReader m(n, path, &problems);
    std::set<std::string> load_names;
    ForEach(m, "loads", false, [&](const YAML::Node& l, const std::string& lp) {
      MapReader r(l, lp, &problems);
      LoadConfig lc;
      double height = 0.0, yaw_deg = 0.0;
      r.String("name", &lc.name, true);
      YAML::Node at = r.Child("at", true);
      r.Number("height", &height, true);
      r.Number("yaw_deg", &yaw_deg, false);
      std::string label;
      Eigen::Vector2d xy;
      if (at && FloorPoint(at, r.PathOf("at"), &xy, &label)) lc.position = Eigen::Vector3d(xy.x(), xy.y(), height);
      lc.yaw = yaw_deg * kDeg;
      if (!lc.name.empty() && !load_names.insert(lc.name).second) r.Problem("name", "load '" + lc.name + "' is defined twice");
      cfg.loads.push_back(lc);
    });
    ForEach(m, "waypoints", true, [&](const YAML::Node& w, const std::string& wp) {
      MapReader r(w, wp, &problems);
      WaypointConfig c;
      for (const char* key : {"grasp", "release"}) {
        std::string name;
        if (r.String(key, &name, false)) {
          if (!load_names.count(name)) r.Problem(key, "'" + name + "' is not one of task.loads");
          (std::string(key) == "grasp" ? c.grasp : c.release) = name;
        }
      }
      YAML::Node at = r.Child("at", true);
      double height = 0.0, yaw_deg = 0.0;
      r.Number("height", &height, true);
      if (at) {
        Eigen::Vector2d xy;
        if (FloorPoint(at, r.PathOf("at"), &xy, &c.at)) c.position = Eigen::Vector3d(xy.x(), xy.y(), height);
      }
      r.Number("yaw_deg", &yaw_deg, false);
      c.yaw = yaw_deg * kDeg;
      const bool first = cfg.waypoints.empty();
      if (r.Number("move", &c.move, !first) && !first && !(c.move > 0.0)) r.Problem("move", "must be > 0 (s)");
      if (r.Number("dwell", &c.dwell, false) && c.dwell < 0.0) r.Problem("dwell", "must be >= 0 (s)");
      cfg.waypoints.push_back(c);
    });
  }

  // `operator:` (one person) or `operators:` (a list of the same blocks, each
  // with a name), not both.
  void Persons(MapReader& top) {
    const bool one = top.Has("operator"), list = top.Has("operators");
    if (one == list) {
      top.Child("operator", false);
      top.Child("operators", false);
      top.Problem(one ? "operators" : "operator", one ? "give either operator: (one person) or operators: (a list), not both"
                                                      : "missing; give operator: (one person) or operators: (a list of persons, each with a name)");
      return;
    }
    if (one) {
      PersonConfig person;
      if (Operator(top.Child("operator", true), top.PathOf("operator"), false, &person)) cfg.persons.push_back(person);
      return;
    }
    ForEach(top, "operators", true, [&](const YAML::Node& n, const std::string& path) {
      PersonConfig person;
      person.vest = cfg.persons.size() % 2 == 0 ? twin::Vest::kOrange : twin::Vest::kYellow;
      if (Operator(n, path, true, &person)) cfg.persons.push_back(person);
    });
    std::map<std::string, int> seen;
    for (size_t i = 0; i < cfg.persons.size(); ++i) {
      if (seen.count(cfg.persons[i].name)) {
        problems.push_back(top.PathOf("operators") + "[" + std::to_string(i) + "].name: '" + cfg.persons[i].name +
                           "' is already the name of operators[" + std::to_string(seen[cfg.persons[i].name]) +
                           "]; give each person her own name");
      }
      seen[cfg.persons[i].name] = static_cast<int>(i);
    }
    if (cfg.persons.size() > 8) {
      problems.push_back(top.PathOf("operators") + ": at most 8 persons, got " + std::to_string(cfg.persons.size()));
    }
  }

  bool Operator(const YAML::Node& n, const std::string& path, bool named, PersonConfig* person) {
    if (!n) return false;
    MapReader m(n, path, &problems);
    if (!m.ok()) return false;
    if (named && m.String("name", &person->name, true) && person->name.empty()) m.Problem("name", "must not be empty");
    std::string vest;
    if (m.String("vest", &vest, false) && !twin::ParseVest(vest, &person->vest)) {
      m.Problem("vest", "must be 'orange' or 'yellow' (the two EN ISO 20471 fluorescent colours), got '" + vest + "'");
    }
    auto& op = person->script;
    YAML::Node start = m.Child("start", true);
    std::string label;
    if (start) FloorPoint(start, m.PathOf("start"), &op.start, &label);
    double& stature = person->stature;
    if (m.Number("stature", &stature, true) && !(stature >= 1.0 && stature <= 2.2)) {
      m.Problem("stature", "must be in [1.0, 2.2] m (the body's proportions are those of an adult)");
    }
    const auto dims = twin::HumanBodyDims::FromStature(stature);
    op.chest_height = dims.hip_height + dims.chest_z;  // the script's z: the standing chest point
    ForEach(m, "gestures", false, [&](const YAML::Node& g, const std::string& gp) {
      MapReader r(g, gp, &problems);
      twin::ReachGesture gesture;
      Eigen::VectorXd v;
      if (r.Vector("reach", 3, &v, true)) gesture.target = V3(v);
      if (r.Number("at", &gesture.t_start, true) && gesture.t_start < 0.0) r.Problem("at", "must be >= 0 (s)");
      Positive(r, "duration", &gesture.duration, true);
      person->gestures.push_back(gesture);
    });
    Positive(m, "ramp_time", &op.ramp_time, false);
    YAML::Node walk_node = m.Child("random_walk", false);
    if (walk_node && n["script"]) {
      m.Problem("random_walk", "give either script: (her actions, written) or random_walk: (drawn from a seed), not both");
    } else if (walk_node) {
      RandomWalk(walk_node, m.PathOf("random_walk"), op.start, &op.actions);
      person->random_walk = true;
      return true;
    }
    ForEach(m, "script", true, [&](const YAML::Node& a, const std::string& ap) {
      MapReader r(a, ap, &problems);
      twin::OperatorAction act;
      YAML::Node walk = r.Child("walk_to", false);
      YAML::Node pause = r.Child("pause", false);
      if (walk && pause) {
        r.Problem("", "an action is either walk_to or pause, not both");
      } else if (walk) {
        act.kind = twin::OperatorAction::Kind::kWalk;
        std::string lbl;
        if (FloorPoint(walk, r.PathOf("walk_to"), &act.target, &lbl)) act.label = "walk to " + lbl;
        Positive(r, "speed", &act.speed, true);
      } else if (pause) {
        act.kind = twin::OperatorAction::Kind::kPause;
        if (MapReader::ToNumber(pause, r.PathOf("pause"), &act.duration, &problems) && act.duration < 0.0)
          r.Problem("pause", "must be >= 0 (s)");
        act.label = "pause";
        r.Child("speed", false);  // not used by a pause; flagged below if given
        const YAML::Node& ca = a;
        if (ca["speed"]) r.Problem("speed", "a pause has no speed");
      } else {
        r.Problem("", "needs walk_to: <station or [x, y]> (with speed) or pause: <seconds>");
      }
      op.actions.push_back(act);
    });
    // `repeat: N`: the script N times in a row (a shift of back-and-forth).
    long repeat = 1;
    if (m.Integer("repeat", &repeat, false) && repeat >= 1) {
      const std::vector<twin::OperatorAction> once = op.actions;
      for (long k = 1; k < repeat; ++k) op.actions.insert(op.actions.end(), once.begin(), once.end());
    }
    return true;
  }

  // operator.random_walk (scenario/random_walk.h).
  void RandomWalk(const YAML::Node& n, const std::string& path, const Eigen::Vector2d& start,
                  std::vector<twin::OperatorAction>* actions) {
    MapReader r(n, path, &problems);
    if (!r.ok()) return;
    RandomWalkConfig w;
    long seed = 1;
    if (r.Integer("seed", &seed, true) && seed < 0) r.Problem("seed", "must be >= 0");
    w.seed = static_cast<std::uint64_t>(std::max(0L, seed));
    auto range = [&](const char* key, Eigen::Vector2d* out, double least, const char* what) {
      Eigen::VectorXd v;
      if (!r.Vector(key, 2, &v, false)) return;
      if (!(v(0) >= least && v(1) >= v(0))) {
        r.Problem(key, std::string("must be [lo, hi] with ") + what + " <= lo <= hi");
        return;
      }
      *out = v;
    };
    range("start_pause", &w.start_pause, 0.0, "0 s");
    range("speed", &w.speed, 0.1, "0.1 m/s");
    range("pause", &w.pause, 0.0, "0 s");
    if (r.Integer("legs", &w.legs, false) && (w.legs < 0 || w.legs > 1000)) r.Problem("legs", "must be in [0, 1000]");
    Eigen::VectorXd v;
    if (r.Vector("area_min", 2, &v, false)) w.area_lo = v;
    if (r.Vector("area_max", 2, &v, false)) w.area_hi = v;
    if (!(w.area_lo.array() < w.area_hi.array()).all()) {
      r.Problem("area_max", "must be above area_min in x and y (the box the walk's points are drawn in)");
    }
    NonNegative(r, "clearance", &w.clearance);
    NonNegative(r, "min_leg", &w.min_leg);
    YAML::Node exit = r.Child("exit", false);
    std::string label;
    if (exit) FloorPoint(exit, r.PathOf("exit"), &w.exit, &label);
    if (!r.ok() || !problems.empty()) return;
    // The solids she keeps clear of: the stations' 0.7 m tops (tools/generate_meshes.cc) and the occluders.
    std::vector<Footprint> solids;
    for (const StationConfig& st : cfg.stations) {
      if (st.kind == StationConfig::Kind::kPicking || st.kind == StationConfig::Kind::kDepositing) {
        solids.push_back({st.position.head<2>(), Eigen::Vector2d(0.35, 0.35), 0.0});
      }
    }
    for (const OccluderConfig& o : cfg.occluders) solids.push_back({o.position, 0.5 * o.size.head<2>(), o.yaw});
    std::string error;
    if (!DrawRandomWalk(w, start, solids, actions, &error)) r.Problem("", error);
  }
};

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
