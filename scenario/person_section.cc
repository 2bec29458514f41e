// The scenario's `task:` (its floor points and waypoints, resolved by the
// stations' names) and `operator:` / `persons:` sections (each person's
// script, body and gestures, or her seeded random walk: the walk's reading
// keeps clear of the stations and may name its exit by one; its drawing is
// random_walk.cc). Loader methods (scenario/loader.h).

#include <cmath>
#include <functional>

#include "scenario/loader.h"
#include "scenario/random_walk.h"

namespace safecell::scenario::internal {

// A point on the floor: a station name or [x, y].
bool Loader::FloorPoint(const YAML::Node& n, const std::string& path, Eigen::Vector2d* out, std::string* label) {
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

void Loader::Task(const YAML::Node& n, const std::string& path) {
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
void Loader::Persons(MapReader& top) {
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

bool Loader::Operator(const YAML::Node& n, const std::string& path, bool named, PersonConfig* person) {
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
void Loader::RandomWalk(const YAML::Node& n, const std::string& path, const Eigen::Vector2d& start, std::vector<twin::OperatorAction>* actions) {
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

}  // namespace safecell::scenario::internal
