#pragma once
// Stage 1, the persons (truth): each avatar walks its script; at t each
// gives its chest's position, velocity and acceleration and the pose of
// every body part. Reads: t, the avatar models. Writes: one OperatorOutput
// per person (the first is "the operator" of the logs).

#include <memory>
#include <vector>

#include "scenario/scenario.h"
#include "twin/human_avatar.h"

namespace safecell::sim {

struct OperatorOutput {
  twin::OperatorState truth;  // the chest point at t
  twin::HumanPose body;       // (kNumHumanParts) X_W_part at t
};

class OperatorStage {
 public:
  explicit OperatorStage(const scenario::ScenarioConfig& config);
  void Run(double t);
  int num_persons() const { return static_cast<int>(avatars_.size()); }
  const OperatorOutput& output(int person = 0) const { return out_[static_cast<size_t>(person)]; }
  const std::vector<OperatorOutput>& outputs() const { return out_; }
  const std::vector<twin::OperatorState>& truths() const { return truths_; }
  const twin::HumanAvatar& avatar(int person = 0) const { return *avatars_[static_cast<size_t>(person)]; }

 private:
  std::vector<std::unique_ptr<twin::HumanAvatar>> avatars_;
  std::vector<OperatorOutput> out_;
  std::vector<twin::OperatorState> truths_;  // out_[p].truth, contiguous for perception
};

}  // namespace safecell::sim
