#pragma once
// The cell on one clock: the operator walks, the observer reports, the
// robots' kinematics are evaluated, the decentralized controller runs and
// each robot's joint accelerations are integrated (fixed step, limits
// enforced). Kinematic simulation (Assumption 1: the robots' inner loops
// track the commanded joint accelerations).

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "control/cell_controller.h"
#include "control/load_transport_path.h"
#include "perception/operator_observer.h"
#include "perception/watcher_observer.h"
#include "runner/scenario.h"
#include "twin/cell_world.h"
#include "twin/human_avatar.h"
#include "twin/operator_script.h"
#include "twin/robot_model.h"

namespace safecell::runner {

// Thrown when the run cannot go on (a non-finite state, an unreachable start).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RobotState {
  Eigen::VectorXd q, q_dot;         // (n)
  // Per joint: time of the last tick spent at a limit (-inf if never). A hit
  // is logged when the joint has been free of that limit for kLimitRearm_s.
  std::vector<double> last_position_limit, last_velocity_limit;
  twin::EndEffectorKinematics kin;  // at (q, q_dot) of the current tick
  bool near_chart_singularity = false;  // |pitch| > 1.4 rad, logged at onset
};

class CellSimulation {
 public:
  static constexpr double kLimitRearm_s = 0.05;

  // Builds the models (robot, path, graph, controller) from the scenario;
  // solves the robots' start configurations. Throws ScenarioError when the
  // scenario's cell cannot be built as written (e.g. an unreachable grasp).
  CellSimulation(const ScenarioConfig& config, std::uint64_t seed, control::EventSink* events);
  ~CellSimulation();

  // Evaluates the tick at time(): operator, observer, kinematics, control.
  // After it, the accessors describe the cell at time(). Then Advance().
  void Evaluate();
  // Integrates the robots over one step and advances the clock.
  void Advance();

  long tick() const { return tick_; }
  double time() const { return static_cast<double>(tick_) * dt_; }
  double dt() const { return dt_; }

  const ScenarioConfig& config() const { return config_; }
  const control::TaskFunction& task() const { return *task_; }
  const control::CommGraph& graph() const { return *graph_; }
  const control::LoadTransportPath& path() const { return *path_; }
  const control::CellController& controller() const { return *controller_; }
  const twin::RobotModel& robot_model() const { return *robot_model_; }
  const std::vector<RobotState>& robots() const { return robots_; }
  const twin::OperatorState& operator_truth() const { return op_truth_; }
  const control::OperatorEstimate& operator_estimate() const { return op_estimate_; }
  const std::vector<Eigen::VectorXd>& joint_accelerations() const { return y_; }

  const Eigen::VectorXd& x() const { return x_; }  // true stacked poses (Np)
  const twin::HumanAvatar& avatar() const { return *avatar_; }
  const twin::CellWorld* world() const { return world_.get(); }  // null when world.enabled is false
  perception::WatcherObserver* watchers() const { return watchers_; }  // null in ideal mode
  // Onsets of contacts by kind ("robot-human", ...), and ticks spent in contact.
  const std::map<std::string, long>& contact_onsets() const { return contact_onsets_; }
  const std::map<std::string, long>& contact_ticks() const { return contact_ticks_; }
  // Poses every world body at time() (robots, loads, avatar) as Evaluate()
  // computed them, without detecting contacts.
  void PoseWorld();
  // One world tick: PoseWorld() and contact detection (events, counts).
  void UpdateWorld();
  double TaskError() const;                      // ||sigma_r - sigma||
  double ObserverError() const;                  // ||x_tilde*||
  long limit_hits() const { return limit_hits_; }

 private:
  ScenarioConfig config_;
  control::EventSink* events_;
  double dt_;
  long tick_ = 0;
  std::unique_ptr<twin::RobotModel> robot_model_;
  std::vector<std::unique_ptr<twin::KinematicsWorkspace>> workspaces_;
  std::unique_ptr<control::TaskFunction> task_;
  std::unique_ptr<control::CommGraph> graph_;
  std::unique_ptr<control::LoadTransportPath> path_;
  std::unique_ptr<control::CellController> controller_;
  std::unique_ptr<perception::OperatorObserver> observer_;
  perception::WatcherObserver* watchers_ = nullptr;  // observer_, when it is the watchers
  std::vector<RobotState> robots_;
  std::vector<control::AgentSensors> sensors_;
  std::vector<Eigen::VectorXd> y_;
  twin::OperatorState op_truth_;
  twin::HumanPose human_pose_;  // the avatar at time(), from Evaluate
  control::OperatorEstimate op_estimate_;
  Eigen::VectorXd x_, sigma_;
  long limit_hits_ = 0;

  // The world: bodies, loads carried by the formation, contacts.
  void UpdateLoads(double t);
  // The rigid transform that best maps the grasp points onto the TCPs.
  Eigen::Isometry3d FitGraspFrame() const;
  void DetectContacts(double t);
  std::unique_ptr<twin::HumanAvatar> avatar_;
  std::unique_ptr<twin::CellWorld> world_;
  std::vector<Eigen::Isometry3d> X_W_loads_;
  struct LoadAction {
    double s = 0.0;  // path parameter at which it happens (mid-dwell)
    int load = -1;
    bool grasp = true;
  };
  std::vector<LoadAction> load_actions_;
  size_t next_load_action_ = 0;
  int attached_load_ = -1;
  Eigen::Isometry3d X_fit_load_ = Eigen::Isometry3d::Identity();
  Eigen::Matrix3Xd grasp_points_;  // (3 x N) grasp points in the load frame
  long world_every_ = 1;
  std::map<std::pair<int, int>, double> contact_last_;  // pair -> last time in contact
  std::map<std::string, long> contact_onsets_, contact_ticks_;
};

}  // namespace safecell::runner
