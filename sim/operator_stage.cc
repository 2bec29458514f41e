#include "sim/operator_stage.h"

namespace safecell::sim {

OperatorStage::OperatorStage(const scenario::ScenarioConfig& config) {
  for (const scenario::PersonConfig& p : config.persons) {
    avatars_.push_back(std::make_unique<twin::HumanAvatar>(p.script, p.stature, p.gestures));
  }
  out_.resize(avatars_.size());
  truths_.resize(avatars_.size());
}

void OperatorStage::Run(double t) {
  for (size_t p = 0; p < avatars_.size(); ++p) {
    avatars_[p]->Sample(t, &out_[p].truth, &out_[p].body);
    truths_[p] = out_[p].truth;
  }
}

}  // namespace safecell::sim
