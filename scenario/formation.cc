// `robots.formation: {count: N, radius: R, graph: ring|complete|path}`: N
// workers laid out around the load, written into the scenario's tree as if
// the file listed them (so `safecell config` shows them):
//   - worker k (wo1..woN) at angle theta_k = start_deg + k 360/N in the load
//     frame: its grasp at grasp_radius on that ray (the tool aligned with the
//     load frame: the grippers grasp from above), its base R from the load's
//     first position on the same ray, its arm seed turned towards the load
//     (the first joint at theta_k, the rest as `arm_seed_deg` says);
//   - the graph's edges: a ring (k, k+1 and N, 1), every pair, or a path;
//     the leader wo1 unless graph.leader names another.
// The load's first position is where the first waypoint is (a station's
// name or [x, y]). Runs after `base:` and --set, before the sections are read.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "scenario/yaml_reader.h"

namespace safecell::scenario::internal {

namespace {

std::string Fixed(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.4f", v);
  return b;
}

YAML::Node Flow(std::initializer_list<std::string> values) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (const std::string& v : values) n.push_back(v);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

// n[key] when n is a mapping that has it, else an undefined node (never
// yaml-cpp's invalid node, whose every question throws).
YAML::Node At(const YAML::Node& n, const char* key) {
  if (!n.IsDefined() || !n.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node c = n[key];
  return c.IsDefined() ? c : YAML::Node(YAML::NodeType::Undefined);
}

// The first waypoint's (x, y): a station's position or a point.
bool LoadStart(const YAML::Node& root, double* x, double* y, std::string* why) {
  const YAML::Node wps = At(At(root, "task"), "waypoints");
  if (!wps.IsSequence() || wps.size() == 0 || !wps[0].IsMap()) {
    *why = "the formation is laid out around the first waypoint: task.waypoints has none";
    return false;
  }
  const YAML::Node at = At(wps[0], "at");
  try {
    if (at.IsSequence() && at.size() == 2) {
      *x = at[0].as<double>();
      *y = at[1].as<double>();
      return std::isfinite(*x) && std::isfinite(*y);
    }
    if (at.IsScalar()) {
      const YAML::Node stations = At(At(root, "cell"), "stations");
      if (stations.IsSequence()) {
        for (const YAML::Node& s : stations) {
          const YAML::Node name = At(s, "name"), pos = At(s, "position");
          if (name.IsScalar() && name.Scalar() == at.Scalar() && pos.IsSequence() && pos.size() == 2) {
            *x = pos[0].as<double>();
            *y = pos[1].as<double>();
            return std::isfinite(*x) && std::isfinite(*y);
          }
        }
      }
      *why = "the first waypoint's station '" + at.Scalar() + "' is not in cell.stations";
      return false;
    }
  } catch (const YAML::Exception&) {
  }
  *why = "the first waypoint's 'at' is neither a station's name nor [x, y]";
  return false;
}

}  // namespace

void ExpandFormation(YAML::Node root, std::vector<std::string>* problems) {
  if (!root.IsMap()) return;
  const YAML::Node formation = At(At(root, "robots"), "formation");
  if (!formation.IsDefined() || formation.IsNull()) return;
  YAML::Node robots = root["robots"];
  const std::size_t before = problems->size();
  long count = 0;
  double radius = 0.0, grasp_radius = 0.45, start_deg = 90.0;
  std::string graph = "ring";
  Eigen::VectorXd seed = (Eigen::VectorXd(6) << 0, 50, -110, 0, -60, 0).finished();
  {
    MapReader f(formation, "robots.formation", problems);
    if (!f.ok()) return;
    f.Integer("count", &count, true);
    f.Number("radius", &radius, true);
    f.Number("grasp_radius", &grasp_radius, false);
    f.Number("start_deg", &start_deg, false);
    if (f.String("graph", &graph, false) && graph != "ring" && graph != "complete" && graph != "path") {
      f.Problem("graph", "must be ring, complete or path, got '" + graph + "'");
    }
    f.Vector("arm_seed_deg", 6, &seed, false);
  }
  const YAML::Node listed = At(robots, "workers");
  if (listed.IsDefined() && !listed.IsNull()) {
    problems->push_back("robots.formation: give either robots.formation (generated workers) or robots.workers, not "
                        "both (over a base that lists workers: robots: {workers: ~, formation: ...})");
  }
  const YAML::Node g = At(root, "graph"), g_edges = At(g, "edges");
  if (g.IsDefined() && !g.IsNull() && (!g.IsMap() || (g_edges.IsDefined() && !g_edges.IsNull()))) {
    problems->push_back("robots.formation: the formation makes the graph's edges (formation.graph); remove graph.edges "
                        "(over a base: graph: {edges: ~})");
  }
  double x0 = 0.0, y0 = 0.0;
  std::string why;
  if (problems->size() == before && !LoadStart(root, &x0, &y0, &why)) problems->push_back("robots.formation: " + why);
  if (problems->size() != before) return;

  YAML::Node workers(YAML::NodeType::Sequence);
  const double pi = std::acos(-1.0);
  for (long k = 0; k < count; ++k) {
    const double deg = start_deg + 360.0 * static_cast<double>(k) / static_cast<double>(count);
    const double th = deg * pi / 180.0;
    double j1 = std::fmod(deg + 180.0, 360.0);  // the first joint towards the load, in (-180, 180]
    if (j1 < 0) j1 += 360.0;
    j1 -= 180.0;
    YAML::Node w(YAML::NodeType::Map);
    w["name"] = "wo" + std::to_string(k + 1);
    w["base_start"] = Flow({Fixed(x0 + radius * std::cos(th)), Fixed(y0 + radius * std::sin(th))});
    w["arm_seed_deg"] = Flow({Fixed(j1), Fixed(seed(1)), Fixed(seed(2)), Fixed(seed(3)), Fixed(seed(4)), Fixed(seed(5))});
    YAML::Node grasp(YAML::NodeType::Map);
    grasp["position"] = Flow({Fixed(grasp_radius * std::cos(th)), Fixed(grasp_radius * std::sin(th)), "0.0"});
    grasp["ypr_deg"] = Flow({"0", "0", "0"});
    grasp.SetStyle(YAML::EmitterStyle::Flow);
    w["grasp"] = grasp;
    workers.push_back(w);
  }
  YAML::Node edges(YAML::NodeType::Sequence);
  auto edge = [&](long a, long b) { edges.push_back(Flow({"wo" + std::to_string(a + 1), "wo" + std::to_string(b + 1)})); };
  if (graph == "complete") {
    for (long a = 0; a < count; ++a) {
      for (long b = a + 1; b < count; ++b) edge(a, b);
    }
  } else {
    for (long a = 0; a + 1 < count; ++a) edge(a, a + 1);
    if (graph == "ring" && count > 2) edge(count - 1, 0);
  }
  edges.SetStyle(YAML::EmitterStyle::Flow);
  robots.remove("formation");
  robots.remove("workers");
  robots["workers"] = workers;
  YAML::Node out_graph(YAML::NodeType::Map);
  const YAML::Node leader = At(g, "leader");
  out_graph["leader"] = leader.IsScalar() ? leader.Scalar() : std::string("wo1");
  out_graph["edges"] = edges;
  root.remove("graph");
  root["graph"] = out_graph;
}

}  // namespace safecell::scenario::internal
