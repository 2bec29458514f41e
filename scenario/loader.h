#pragma once
// The scenario loader's state and its sections (internal to scenario/):
// one Loader reads every section, one method a section, because later
// sections resolve names the earlier ones defined (stations, workers,
// loads). The methods are in scenario_loader.cc (the file, the cell, the
// robots, the graph, the network, the control) and person_section.cc (the
// task's floor points and waypoints, the persons and their walks).

#include <yaml-cpp/yaml.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scenario/scenario.h"
#include "scenario/yaml_reader.h"

namespace safecell::scenario::internal {

struct Loader {
  std::vector<std::string> problems;
  std::string base_dir;
  ScenarioConfig cfg;
  std::map<std::string, int> station_index, worker_index;
  std::set<std::string> occluder_names;

  void Load(const YAML::Node& root);
  void Cell(const YAML::Node& n, const std::string& path);
  std::string Resolve(const std::string& p) const;
  void Robots(const YAML::Node& n, const std::string& path);
  int WorkerRef(const YAML::Node& n, const std::string& path);
  void Graph(const YAML::Node& n, const std::string& path);
  void Network(const YAML::Node& n, const std::string& path);
  void Control(const YAML::Node& n, const std::string& path);
  // A point on the floor: a station name or [x, y].
  bool FloorPoint(const YAML::Node& n, const std::string& path, Eigen::Vector2d* out, std::string* label);
  void Task(const YAML::Node& n, const std::string& path);
  // `operator:` (one person) or `operators:` (a list of the same blocks, each
  // with a name), not both.
  void Persons(MapReader& top);
  bool Operator(const YAML::Node& n, const std::string& path, bool named, PersonConfig* person);
  // operator.random_walk (scenario/random_walk.h).
  void RandomWalk(const YAML::Node& n, const std::string& path, const Eigen::Vector2d& start,
                  std::vector<twin::OperatorAction>* actions);
};

}  // namespace safecell::scenario::internal
