#pragma once
// Stage 6, control (the controller's belief): the leader's safety layer ->
// sigma_r; each worker's estimator, observer and local control -> its joint
// accelerations y_i from its own sensors and its neighbours' bus messages.
// Reads: t, each robot's sensors, the operator estimate. Writes: y (N), the
// leader's status (s_r, mode) that the load stage reads on the next tick.
// A non-finite y stops the run (SimulationError).

#include <memory>
#include <vector>

#include "control/cell_controller.h"
#include "sim/cell_model.h"
#include "sim/clock.h"
#include "sim/kinematics_stage.h"
#include "sim/load_stage.h"

namespace safecell::sim {

class ControlStage {
 public:
  // `kinematics` holds the start configurations (the protective layer's
  // declared envelope is measured there).
  ControlStage(const CellModel& model, const KinematicsStage& kinematics, std::uint64_t seed,
               const std::vector<control::AgentMessage>& priors, const std::vector<Eigen::VectorXd>& postures,
               const std::vector<Eigen::VectorXd>& posture_weights);
  // `persons`: one estimate per person in the cell.
  void Run(const Clock& clock, const std::vector<control::AgentSensors>& sensors,
           const std::vector<control::OperatorEstimate>& persons, control::EventSink* events);

  const control::CellController& controller() const { return *controller_; }
  const std::vector<Eigen::VectorXd>& joint_accelerations() const { return y_; }  // (N) y_i
  // The leader's path parameter and mode after the last Run (the loads' gripper command).
  LoadCommand load_command() const;

 private:
  const CellModel& model_;
  std::unique_ptr<control::CellController> controller_;
  std::vector<Eigen::VectorXd> y_;
};

}  // namespace safecell::sim
