// The semantic checks of a scenario (after parsing), and the error that
// lists every problem at once.

#include <string>
#include <vector>

#include <sstream>

#include "control/graph.h"
#include "scenario/scenario.h"
#include "scenario/yaml_reader.h"

namespace safecell::scenario {

ScenarioError::ScenarioError(const std::string& source, std::vector<std::string> problems)
    : std::runtime_error(internal::JoinProblems(source, problems)), problems_(std::move(problems)) {}

void ValidateScenario(const ScenarioConfig& c, std::vector<std::string>* problems) {
  auto add = [&](const std::string& s) { problems->push_back(s); };
  if (!(c.time_step > 0.0 && c.time_step <= 0.01)) add("time_step: must be in (0, 0.01] s, got " + std::to_string(c.time_step));
  // (Unless the loader already refused the field's value.)
  auto refused = [&](const std::string& field) {
    for (const auto& p : *problems)
      if (p.rfind(field + ":", 0) == 0) return true;
    return false;
  };
  if (!(c.duration > 0.0) && !refused("duration")) add("duration: must be > 0 s, got " + std::to_string(c.duration));
  if (!(c.log_period >= c.time_step)) add("log_period: must be >= time_step, got " + std::to_string(c.log_period));
  if (c.workers.size() < 2) add("robots.workers: need at least 2 workers for a cooperative task, got " + std::to_string(c.workers.size()));
  if (c.leader < 0 || c.leader >= static_cast<int>(c.workers.size())) add("graph.leader: must name one of the workers");
  if (c.workers.size() >= 1) {
    try {
      const control::CommGraph g(static_cast<int>(c.workers.size()), c.edges);
      if (!g.IsConnected()) {
        add("graph.edges: the communication graph is not connected; every worker must be reachable from the leader "
            "(add edges)");
      }
    } catch (const std::invalid_argument& e) {
      add(std::string("graph.edges: ") + e.what());
    }
  }
  // Resource guards, before anything runs (docs/SCENARIO_FIELDS.md).
  if (c.time_step > 0.0 && c.duration / c.time_step > 1e8) {
    add("duration: " + std::to_string(c.duration) + " s at time_step " + std::to_string(c.time_step) +
        " s is more than 1e8 ticks; shorten the run or split it");
  }
  if (c.log_period > 0.0 && c.duration / c.log_period > 5e6) {
    add("log_period: " + std::to_string(c.log_period) + " s over " + std::to_string(c.duration) +
        " s is more than 5e6 timeseries rows (gigabytes); log less often");
  }
  if (c.workers.size() > 24) add("robots.workers: at most 24 workers, got " + std::to_string(c.workers.size()));
  if (c.watchers.size() > 8) add("watchers: at most 8 watchers, got " + std::to_string(c.watchers.size()));
  for (size_t i = 0; i < c.workers.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      const double gap = (c.workers[i].base_start - c.workers[j].base_start).norm();
      if (gap < 1.15) {
        add("robots.workers[" + std::to_string(i) + "].base_start: " + std::to_string(gap) + " m from workers[" +
            std::to_string(j) + "]'s; bases closer than 1.15 m (the chassis' diagonal) overlap: move one");
      }
    }
  }
  if (c.waypoints.size() < 2) add("task.waypoints: need at least 2 waypoints, got " + std::to_string(c.waypoints.size()));
  if (c.world_enabled && c.world_period < c.time_step) add("world.period: must be >= time_step");
  if (c.perception.mode == PerceptionMode::kWatchers && !c.world_enabled)
    add("perception.mode: the watchers render the world: set world.enabled: true, or use mode: ideal");
  if (c.perception.mode == PerceptionMode::kWatchers && c.watchers.empty())
    add("watchers: perception.mode 'watchers' needs at least one watcher camera");
  // Every watcher's exposure must fit in its frame period.
  for (size_t i = 0; i < c.watchers.size(); ++i) {
    const double period_ms = 1e3 / c.watchers[i].fps;
    if (c.perception.sensor.exposure_min_ms > period_ms) {
      std::ostringstream os;
      os << "perception.sensor.exposure_min_ms: " << c.perception.sensor.exposure_min_ms << " ms is longer than watchers["
         << i << "] (" << c.watchers[i].name << ")'s frame period, " << period_ms << " ms at " << c.watchers[i].fps
         << " fps: shorten it or lower that watcher's fps";
      add(os.str());
    }
  }
  // Persons in one vest colour are told apart by the watchers' association
  // (perception/association.h), not by the colour: allowed.
}

}  // namespace safecell::scenario
