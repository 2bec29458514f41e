#pragma once
// Stage 5b, perception scoring (truth vs belief): what the watchers' anonymous
// tracks mean against the truth, for the logs and the validation, never for
// the leader. Which estimate follows which person (the persons in look-alike
// vests: identity swaps, as multi-object tracking scores count them), and
// for how long each person's chest stood behind a fixed solid in each
// watcher's frames. Reads: the estimates (stage 5), the persons' true chests
// (stage 1), each watcher's frame count and solids. Writes: the matching,
// the counts, events track_swap / view_blocked / view_clear.
//
// The perception stage itself never reads the truth in watchers mode (the
// ideal observer is the truth by definition).

#include <string>
#include <vector>

#include "control/event_sink.h"
#include "control/operator_estimate.h"
#include "sim/cell_model.h"
#include "twin/cell_world.h"
#include "twin/human_avatar.h"

namespace safecell::perception {
class WatcherObserver;  // perception/watcher_observer.h (OpenCV stays out of this header)
}  // namespace safecell::perception

namespace safecell::sim {

class PerceptionScoring {
 public:
  // `estimates`: stage 5's, one per person, read at each Run; `watchers`
  // null in ideal mode (each estimate is its own person's); `world` names
  // the solids in the events. All three must outlive this.
  PerceptionScoring(const CellModel& model, const std::vector<control::OperatorEstimate>& estimates,
                    const perception::WatcherObserver* watchers, const twin::CellWorld* world);
  void Run(double t, const std::vector<twin::OperatorState>& truths, control::EventSink* events);

  // The estimate that follows person p (for the logs and the perception figures).
  const control::OperatorEstimate& estimate_of_person(int p) const {
    return (*estimates_)[static_cast<size_t>(track_of_person_[static_cast<size_t>(p)])];
  }
  // Identity switches among persons in look-alike vests: the first time two
  // or more of a group's estimates are valid they are matched to the persons
  // by least total distance; later, when another matching is closer than the
  // current one by more than kSwapMargin in sum, the tracks have switched
  // persons: counted (event track_swap) and the matching follows. Until a
  // group has been matched, and for persons with vests of their own, a
  // person's estimate is her own index's.
  static constexpr double kSwapMargin = 0.5;  // m
  long id_swaps() const { return id_swaps_; }
  // Per watcher and person: the time her chest stood behind a fixed solid (a
  // station or an occluder) in the watcher's frames, s (StaticBlocker on her
  // true chest at each frame; events view_blocked / view_clear name the solid).
  double hidden_s(int camera, int person) const {
    return hidden_s_.empty() ? 0.0 : hidden_s_[static_cast<size_t>(camera)][static_cast<size_t>(person)];
  }

 private:
  void CheckIdentities(double t, const std::vector<twin::OperatorState>& truths, control::EventSink* events);
  void CheckOcclusions(double t, const std::vector<twin::OperatorState>& truths, control::EventSink* events);

  const perception::WatcherObserver* watchers_;
  const twin::CellWorld* world_;
  const std::vector<control::OperatorEstimate>* estimates_;  // stage 5's
  std::vector<std::string> person_names_;
  std::vector<char> matched_;         // per look-alike group: matched once
  std::vector<int> track_of_person_;  // per person: the estimate that follows her
  long id_swaps_ = 0;
  std::vector<long> frames_seen_;                  // per camera: its frames checked so far
  std::vector<std::vector<int>> blocker_;          // [camera][person]: the solid in front, -1 none
  std::vector<std::vector<double>> hidden_s_, hidden_since_;  // [camera][person]
};

}  // namespace safecell::sim
