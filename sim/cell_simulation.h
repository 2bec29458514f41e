#pragma once
// The cell on one clock: the stages of one tick, in the order written once in
// Evaluate() (docs/TICK.md is the reader's map). Kinematic simulation
// (Assumption 1: the robots' inner loops track the commanded joint
// accelerations).
//
//   Evaluate()  everything at t; q and q_dot untouched
//     1 operators    each avatar(t) -> chest p, v, a; body-part poses   (truth)
//     2 kinematics   q, q_dot -> tool poses x, Jacobians, link frames   (truth)
//     3 loads        tool poses + last tick's gripper command -> loads  (truth)
//     4 world poses  links, loads, body parts posed in Bullet
//     5 perception   ideal | watchers -> one estimate per person        (belief)
//     6 control      safety layer, agents -> y per robot                (belief)
//     7 contacts     Bullet contacts when due -> onsets                 (truth)
//     8 validation   FCL clearances, ISO/TS 15066 S_p and margin,        (truth vs belief)
//                    the leader's belief beside them
//       divergence   a finite but runaway state ends the run (divergence_check.h)
//   Advance()
//     9 plant        y -> q, q_dot at t + dt (limits); the clock advances

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "control/event_sink.h"
#include "scenario/scenario.h"
#include "sim/cell_model.h"
#include "sim/clock.h"
#include "sim/control_stage.h"
#include "sim/divergence_check.h"
#include "sim/kinematics_stage.h"
#include "sim/load_stage.h"
#include "sim/operator_stage.h"
#include "sim/perception_scoring.h"
#include "sim/perception_stage.h"
#include "sim/plant_stage.h"
#include "sim/robot_state.h"
#include "sim/validation_stage.h"
#include "sim/world_stage.h"

namespace safecell::sim {

class CellSimulation {
 public:
  // Builds the model and every stage from the scenario: the start
  // configurations, the agents' priors (seeded), the controller, the world,
  // perception. Throws ScenarioError when the cell cannot be built as
  // written (e.g. an unreachable grasp).
  CellSimulation(const scenario::ScenarioConfig& config, std::uint64_t seed, control::EventSink* events);
  ~CellSimulation();

  // Stages 1-8 at time(). After it, the accessors describe the cell at time().
  void Evaluate();
  // Stage 9: integrates the robots over one step and advances the clock.
  void Advance();

  const Clock& clock() const { return clock_; }
  long tick() const { return clock_.tick; }
  double time() const { return clock_.time(); }
  double dt() const { return clock_.dt; }

  const CellModel& model() const { return *model_; }
  const scenario::ScenarioConfig& config() const { return model_->config; }
  const control::TaskFunction& task() const { return *model_->task; }
  const control::CommGraph& graph() const { return *model_->graph; }
  const control::LoadTransportPath& path() const { return *model_->path; }
  const twin::RobotModel& robot_model() const { return *model_->robot; }

  const std::vector<RobotState>& robots() const { return robots_; }
  const KinematicsOutput& kinematics() const { return kinematics_->output(); }
  const KinematicsStage& kinematics_stage() const { return *kinematics_; }
  const Eigen::VectorXd& x() const { return kinematics_->output().x; }  // true stacked poses (Np)
  // The persons; person 0 is "the operator" of the logs.
  int num_persons() const { return operator_->num_persons(); }
  const OperatorOutput& operator_output(int person = 0) const { return operator_->output(person); }
  const twin::OperatorState& operator_truth(int person = 0) const { return operator_->output(person).truth; }
  const twin::HumanAvatar& avatar(int person = 0) const { return operator_->avatar(person); }
  const LoadStage& loads() const { return *loads_; }
  const control::OperatorEstimate& operator_estimate(int person = 0) const { return perception_->estimate(person); }
  const std::vector<control::OperatorEstimate>& person_estimates() const { return perception_->estimates(); }
  perception::WatcherObserver* watchers() const { return perception_->watchers(); }  // null in ideal mode
  const PerceptionStage& perception() const { return *perception_; }
  // Stage 5b: which estimate follows which person, swaps, hidden time (judged against the truth).
  const PerceptionScoring& scoring() const { return *scoring_; }
  const control::CellController& controller() const { return control_->controller(); }
  const std::vector<Eigen::VectorXd>& joint_accelerations() const { return control_->joint_accelerations(); }
  const twin::CellWorld* world() const { return world_ ? &world_->world() : nullptr; }  // null when world.enabled is false
  // The world's contacts, by kind and class (sim/world_stage.h); null when world.enabled is false.
  const WorldStage* world_stage() const { return world_.get(); }
  long limit_hits() const { return plant_->limit_hits(); }
  double joint_speed_share_max() const { return plant_->joint_speed_share_max(); }
  // Null when validation.enabled is false or there is no world.
  const ValidationStage* validation() const { return validation_.get(); }

  // Stage 4 on demand: poses every world body at time() as Evaluate() computed them.
  void PoseWorld();
  // Stages 4 and 7 on demand: PoseWorld() and contact detection (events, counts).
  void UpdateWorld();
  double TaskError() const;      // ||sigma_r - sigma||
  double ObserverError() const;  // ||x_tilde*||

 private:
  control::EventSink* events_;
  std::unique_ptr<CellModel> model_;
  Clock clock_;
  std::vector<RobotState> robots_;  // the plant's state
  std::unique_ptr<OperatorStage> operator_;
  std::unique_ptr<KinematicsStage> kinematics_;
  std::unique_ptr<LoadStage> loads_;
  std::unique_ptr<WorldStage> world_;  // null when world.enabled is false
  std::unique_ptr<PerceptionStage> perception_;
  std::unique_ptr<PerceptionScoring> scoring_;
  std::unique_ptr<ControlStage> control_;
  std::unique_ptr<ValidationStage> validation_;  // null when off
  std::vector<PersonBelief> beliefs_;            // stage 8's view of each person: her estimate, her truth
  std::unique_ptr<PlantStage> plant_;
  std::unique_ptr<DivergenceCheck> divergence_;
};

}  // namespace safecell::sim
