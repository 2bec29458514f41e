#pragma once
// Stage 5, perception (the watchers' belief): ideal (the truth, the one
// visible cheat) or the watchers, which render the posed world on their own
// clock and never read the avatars' poses. Reads: t, the posed scene (or the
// truth in ideal mode). Writes: one estimate per person, what the leader
// receives (the first is the operator's). Which estimate follows which
// person, judged against the truth, is stage 5b's (perception_scoring.h).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "control/operator_estimate.h"
#include "perception/camera_model.h"
#include "perception/operator_observer.h"
#include "sim/cell_model.h"
#include "twin/cell_world.h"

namespace safecell::perception {
class WatcherObserver;  // perception/watcher_observer.h (OpenCV stays out of this header)
}  // namespace safecell::perception

namespace safecell::sim {

// A scenario's watcher as the perception's camera (the optics and pose).
perception::CameraConfig CameraConfigOf(const scenario::WatcherConfig& w);

class PerceptionStage {
 public:
  // `world` is needed (and must outlive the stage) in watchers mode.
  // The one-view height prior of each person: her standing chest height, from her declared stature.
  PerceptionStage(const CellModel& model, const twin::CellWorld* world, std::uint64_t seed);
  ~PerceptionStage();
  void Run(double t, const std::vector<twin::OperatorState>& truths);
  const control::OperatorEstimate& estimate(int person = 0) const { return estimates_[static_cast<size_t>(person)]; }
  const std::vector<control::OperatorEstimate>& estimates() const { return estimates_; }
  perception::WatcherObserver* watchers() const { return watchers_; }  // null in ideal mode
  // Where the watchers' events are reported (may be null).
  void set_events(control::EventSink* events);
 private:
  std::unique_ptr<perception::OperatorObserver> observer_;
  perception::WatcherObserver* watchers_ = nullptr;  // observer_, when it is the watchers
  std::vector<control::OperatorEstimate> estimates_;
};

}  // namespace safecell::sim
