#include "sim/operator_stage.h"

namespace safecell::sim {

OperatorStage::OperatorStage(const scenario::ScenarioConfig& config)
    : avatar_(std::make_unique<twin::HumanAvatar>(config.operator_script, config.stature, config.gestures)) {}

void OperatorStage::Run(double t) { avatar_->Sample(t, &out_.truth, &out_.body); }

}  // namespace safecell::sim
