#include "sim/control_stage.h"

#include "control/format.h"
#include "sim/catch_up_limits.h"
#include "sim/formation_geometry.h"

namespace safecell::sim {

ControlStage::ControlStage(const CellModel& model, const KinematicsStage& kinematics, std::uint64_t seed,
                           const std::vector<control::AgentMessage>& priors,
                           const std::vector<Eigen::VectorXd>& postures,
                           const std::vector<Eigen::VectorXd>& posture_weights)
    : model_(model) {
  control::CellControllerConfig cc = model.config.controller;
  if (cc.method == control::SafetyMethod::kProtective || cc.method == control::SafetyMethod::kShield) {
    cc.envelope = BuildFormationEnvelope(model, kinematics);
    cc.obstacles = BuildCellObstacles(model);
  }
  if (cc.method == control::SafetyMethod::kShield) cc.joint_rate_use = BuildJointRateUse(model, postures);
  cc.leader = model.config.leader;
  cc.bus.seed = seed ^ 0x9e3779b97f4a7c15ULL;
  controller_ = std::make_unique<control::CellController>(*model.task, *model.graph, *model.path, cc, priors, postures,
                                                          posture_weights);
}

void ControlStage::Run(const Clock& clock, const std::vector<control::AgentSensors>& sensors,
                       const std::vector<control::OperatorEstimate>& persons, control::EventSink* events) {
  const double t = clock.time();
  controller_->Step(clock.tick, t, clock.dt, sensors, persons, &y_, events);
  for (size_t i = 0; i < y_.size(); ++i) {
    if (!y_[i].allFinite()) {
      throw SimulationError(Fmt("t = %.3f s: worker %zu's joint acceleration is not finite; the controller diverged "
                                "(check the gains and time_step in '%s')",
                                t, i + 1, model_.config.source.c_str()));
    }
  }
}

LoadCommand ControlStage::load_command() const {
  const auto& st = controller_->safety().status();
  return {st.s_r, control::IsOffPath(st.mode)};
}

}  // namespace safecell::sim
