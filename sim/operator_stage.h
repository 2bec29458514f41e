#pragma once
// Stage 1, the operator (truth): the avatar walks its script; at t it gives
// the chest's position, velocity and acceleration and the pose of every body
// part. Reads: t, the avatar model. Writes: OperatorOutput.

#include <memory>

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
  const OperatorOutput& output() const { return out_; }
  const twin::HumanAvatar& avatar() const { return *avatar_; }

 private:
  std::unique_ptr<twin::HumanAvatar> avatar_;
  OperatorOutput out_;
};

}  // namespace safecell::sim
