#pragma once
// Stage 2, kinematics (truth): each robot's q, q_dot -> its tool pose x, the
// analytical Jacobian, J_dot q_dot, and the link frames (cached in the
// robot's workspace for the world). Reads: RobotState. Writes: KinematicsOutput.

#include <memory>
#include <vector>

#include "control/event_sink.h"
#include "control/worker_agent.h"
#include "sim/cell_model.h"
#include "sim/robot_state.h"

namespace safecell::sim {

struct KinematicsOutput {
  std::vector<twin::EndEffectorKinematics> kin;  // (N) at (q, q_dot) of this tick
  std::vector<control::AgentSensors> sensors;    // (N) what each worker measures of itself
  Eigen::VectorXd x;                             // (6N) the true stacked tool poses
};

class KinematicsStage {
 public:
  explicit KinematicsStage(const CellModel& model);
  // The start: robot i's kinematics at q with the orientation chart's hint.
  void Initialize(int robot, const Eigen::VectorXd& q, const Eigen::Vector3d& o_hint);
  // Every robot at its current state; an event when a tool nears the ZYX chart's singularity.
  void Run(double t, const std::vector<RobotState>& robots, control::EventSink* events);
  const KinematicsOutput& output() const { return out_; }
  // The link frames of robot i's last Run (or Initialize): one per chain segment.
  const std::vector<Eigen::Isometry3d>& EvalLinkPoses(int robot) const;

 private:
  const CellModel& model_;
  std::vector<std::unique_ptr<twin::KinematicsWorkspace>> workspaces_;
  std::vector<bool> near_chart_singularity_;  // |pitch| > 1.4 rad, logged at onset
  KinematicsOutput out_;
};

}  // namespace safecell::sim
