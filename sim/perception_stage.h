#pragma once
// Stage 5, perception (the watchers' belief): ideal (the truth, the one
// visible cheat) or the watchers, which render the posed world on their own
// clock and never read the avatar's pose. Reads: t, the posed scene (or the
// truth in ideal mode). Writes: the operator estimate the leader receives.

#include <cstdint>
#include <memory>

#include "control/operator_estimate.h"
#include "perception/operator_observer.h"
#include "perception/watcher_observer.h"
#include "sim/cell_model.h"
#include "twin/cell_world.h"

namespace safecell::sim {

class PerceptionStage {
 public:
  // `world` is needed (and must outlive the stage) in watchers mode.
  PerceptionStage(const CellModel& model, const twin::CellWorld* world, double chest_height_prior, std::uint64_t seed);
  void Run(double t, const twin::OperatorState& truth);
  const control::OperatorEstimate& estimate() const { return estimate_; }
  perception::WatcherObserver* watchers() const { return watchers_; }  // null in ideal mode

 private:
  std::unique_ptr<perception::OperatorObserver> observer_;
  perception::WatcherObserver* watchers_ = nullptr;  // observer_, when it is the watchers
  control::OperatorEstimate estimate_;
};

}  // namespace safecell::sim
