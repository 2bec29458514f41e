#include "sim/cell_simulation.h"

#include <algorithm>
#include <cmath>

#include "sim/cell_builder.h"
#include "control/format.h"

namespace safecell::sim {

CellSimulation::CellSimulation(const scenario::ScenarioConfig& config, std::uint64_t seed, control::EventSink* events)
    : events_(events), model_(BuildCellModel(config)) {
  clock_.dt = model_->dt;
  kinematics_ = std::make_unique<KinematicsStage>(*model_);
  robots_ = SolveStartConfigurations(*model_, kinematics_.get());
  const AgentPriors priors = MakeAgentPriors(*model_, robots_, kinematics_->output().x, seed);
  control_ = std::make_unique<ControlStage>(*model_, *kinematics_, seed, priors.initial, priors.postures, priors.weights);
  const control::GainCondition& gc = model_->gain_condition;
  if (events_) {
    events_->Emit(0.0, control::EventKind::kGainCondition,
                  Fmt("(15) k_sigma < k_o lambda_L / (2 N^2): lambda_L = %.4f, bound = %.4f, k_sigma = %.4f: %s",
                      gc.lambda_L, gc.bound, gc.k_sigma,
                      gc.satisfied ? "satisfied" : "NOT satisfied (the condition is sufficient only)"));
  }
  operator_ = std::make_unique<OperatorStage>(config);
  loads_ = std::make_unique<LoadStage>(*model_);
  if (config.world_enabled) world_ = std::make_unique<WorldStage>(*model_);
  perception_ = std::make_unique<PerceptionStage>(*model_, world_ ? &world_->world() : nullptr, seed);
  perception_->set_events(events_);
  scoring_ = std::make_unique<PerceptionScoring>(*model_, perception_->estimates(), perception_->watchers(),
                                                 world_ ? &world_->world() : nullptr);
  plant_ = std::make_unique<PlantStage>(*model_);
  divergence_ = std::make_unique<DivergenceCheck>(*model_);
  if (world_ && config.validation.enabled) {
    // Forced queries on the log's ticks, so every logged row has its clearances.
    const long check_every =
        config.validation.every_tick ? 1 : std::max(1L, std::lround(config.log_period / config.time_step));
    validation_ = std::make_unique<ValidationStage>(*model_, world_->world(), check_every);
  }
}

CellSimulation::~CellSimulation() = default;

// The tick, written once (shared/ARCHITECTURE.md's sketch; docs/TICK.md).
void CellSimulation::Evaluate() {
  const double t = clock_.time();
  const bool contacts_due = world_ && clock_.Due(model_->world_every);
  operator_->Run(t);                                                         // 1 operators (truth)
  kinematics_->Run(t, robots_, events_);                                     // 2 kinematics (truth)
  loads_->Run(t, control_->load_command(), kinematics_->output().x, events_); // 3 loads: last tick's command
  if (world_ && (contacts_due || perception_->watchers() || validation_)) PoseWorld();  // 4 world poses
  perception_->Run(t, operator_->truths());                                  // 5 perception (watchers' belief)
  scoring_->Run(t, operator_->truths(), events_);                            // 5b scoring (truth vs belief)
  control_->Run(clock_, kinematics_->output().sensors, perception_->estimates(), events_);  // 6 control
  if (contacts_due) world_->DetectContacts(t, events_);                      // 7 contacts (truth)
  if (validation_) {                                                         // 8 validation (truth vs belief)
    beliefs_.resize(static_cast<size_t>(num_persons()));
    for (int p = 0; p < num_persons(); ++p) {
      beliefs_[static_cast<size_t>(p)] = {&scoring_->estimate_of_person(p), &operator_->truths()[static_cast<size_t>(p)],
                                          avatar(p).script().Within(clock_.time())};
    }
    validation_->Run(clock_, loads_->attached_load(), perception_->estimates(), beliefs_,
                     controller().safety().status(), controller().safety().f_min(), events_);
  }
  divergence_->Check(t, TaskError(), robots_);  // throws when the run has diverged
}

void CellSimulation::Advance() {
  plant_->Run(clock_.time() + clock_.dt, control_->joint_accelerations(), &robots_, events_);  // 9 plant
  ++clock_.tick;
}

void CellSimulation::PoseWorld() {
  if (world_) world_->Pose(*kinematics_, loads_->X_W_loads(), operator_->outputs(), loads_->attached_load());
}

void CellSimulation::UpdateWorld() {
  if (!world_) return;
  PoseWorld();
  world_->DetectContacts(time(), events_);
}

double CellSimulation::TaskError() const {
  Eigen::VectorXd sigma;
  model_->task->Apply(x(), &sigma);
  return (controller().safety().sigma_r() - sigma).norm();
}

double CellSimulation::ObserverError() const { return controller().ObserverError(x()); }

}  // namespace safecell::sim
