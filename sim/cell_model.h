#pragma once
// What a scenario builds once and nothing changes afterwards: the robot
// model, the task function, the communication graph, the nominal path, the
// loads' schedule, the periods of the stages. (Pinocchio's Model; the
// per-tick data lives in the stages and in RobotState, sim/robot_state.h.)

#include <Eigen/Geometry>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/graph.h"
#include "control/load_transport_path.h"
#include "control/task_function.h"
#include "scenario/scenario.h"
#include "twin/robot_model.h"

namespace safecell::sim {

// Thrown when the run cannot go on (a non-finite state, an unreachable start).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A load picked up or put down when the leader's path parameter reaches s.
struct LoadAction {
  double s = 0.0;  // path parameter at which it happens (mid-dwell), s
  int load = -1;
  bool grasp = true;
  // The station the load is picked up from or put down on (the solid
  // station under the waypoint: within kSupportReach of it in plan), or
  // empty: the carried load's planned contacts are with this station (and
  // the loads resting on it) near this action.
  std::string support;
};
inline constexpr double kSupportReach = 0.5;  // m: half the station's 0.7 m top, and more
// The solid station whose centre is nearest `p` in plan, within kSupportReach, or "".
std::string SupportStationAt(const scenario::ScenarioConfig& config, const Eigen::Vector3d& p);

struct CellModel {
  scenario::ScenarioConfig config;
  double dt = 1e-3;  // s
  int num_workers = 0;
  std::unique_ptr<twin::RobotModel> robot;  // the same model for every worker
  std::unique_ptr<control::TaskFunction> task;
  std::unique_ptr<control::CommGraph> graph;
  std::unique_ptr<control::LoadTransportPath> path;
  control::GainCondition gain_condition;   // (15), reported, never silently ignored
  std::vector<Eigen::Isometry3d> X_W_loads0;  // (num loads) where the loads start
  std::vector<LoadAction> load_actions;        // in path order
  Eigen::Matrix3Xd grasp_points_L;             // (3 x N) grasp points in the load frame
  long world_every = 1;                        // ticks between contact detections
};

// Builds the model from a validated scenario. Throws ScenarioError when the
// cell cannot be built as written (a URDF without the 2 + 6 joints).
std::unique_ptr<CellModel> BuildCellModel(const scenario::ScenarioConfig& config);

}  // namespace safecell::sim
