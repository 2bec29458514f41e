#pragma once
// Stage 5, perception (the watchers' belief): ideal (the truth, the one
// visible cheat) or the watchers, which render the posed world on their own
// clock and never read the avatars' poses. Reads: t, the posed scene (or the
// truth in ideal mode). Writes: one estimate per person, what the leader
// receives (the first is the operator's).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "control/operator_estimate.h"
#include "perception/operator_observer.h"
#include "perception/watcher_observer.h"
#include "sim/cell_model.h"
#include "twin/cell_world.h"

namespace safecell::sim {

// A scenario's watcher as the perception's camera (the optics and pose).
perception::CameraConfig CameraConfigOf(const scenario::WatcherConfig& w);

class PerceptionStage {
 public:
  // `world` is needed (and must outlive the stage) in watchers mode.
  // The one-view height prior of each person: her standing chest height, from her declared stature.
  PerceptionStage(const CellModel& model, const twin::CellWorld* world, std::uint64_t seed);
  void Run(double t, const std::vector<twin::OperatorState>& truths);
  const control::OperatorEstimate& estimate(int person = 0) const { return estimates_[static_cast<size_t>(person)]; }
  const std::vector<control::OperatorEstimate>& estimates() const { return estimates_; }
  perception::WatcherObserver* watchers() const { return watchers_; }  // null in ideal mode
  // Where the watchers' events and the identity swaps are reported (may be null).
  void set_events(control::EventSink* events);
  // Identity switches among persons in look-alike vests: the watchers'
  // tracks are anonymous, so which track follows which person is judged
  // against the truth (which only this check reads; the leader never sees
  // it), as multi-object tracking scores do: the first time two or more of a
  // group's estimates are valid they are matched to the persons by least
  // total distance; later, when another matching is closer than the current
  // one by more than kSwapMargin in sum, the tracks have switched persons:
  // counted (event track_swap) and the matching follows. Until a group has
  // been matched, and for persons with vests of their own, a person's
  // estimate is her own index's.
  static constexpr double kSwapMargin = 0.5;  // m
  long id_swaps() const { return id_swaps_; }
  // Per watcher and person: the time her chest stood behind a fixed solid (a
  // station or an occluder) in the watcher's frames, s (the truth's
  // diagnostic: StaticBlocker on her true chest at each frame; events
  // view_blocked / view_clear name the solid).
  double hidden_s(int camera, int person) const {
    return hidden_s_.empty() ? 0.0 : hidden_s_[static_cast<size_t>(camera)][static_cast<size_t>(person)];
  }
  // The estimate that follows person p (for the logs and the perception figures).
  const control::OperatorEstimate& estimate_of_person(int p) const {
    return estimates_[static_cast<size_t>(track_of_person_[static_cast<size_t>(p)])];
  }

 private:
  std::unique_ptr<perception::OperatorObserver> observer_;
  perception::WatcherObserver* watchers_ = nullptr;  // observer_, when it is the watchers
  std::vector<control::OperatorEstimate> estimates_;
  control::EventSink* events_ = nullptr;
  std::vector<char> matched_;        // per look-alike group: matched once
  std::vector<int> track_of_person_;  // per person: the estimate that follows her
  long id_swaps_ = 0;
  void CheckIdentities(double t, const std::vector<twin::OperatorState>& truths);
  std::vector<std::string> person_names_;
  const twin::CellWorld* world_ = nullptr;
  std::vector<long> frames_seen_;                  // per camera: its frames checked so far
  std::vector<std::vector<int>> blocker_;          // [camera][person]: the solid in front, -1 none
  std::vector<std::vector<double>> hidden_s_, hidden_since_;  // [camera][person]
  void CheckOcclusions(double t, const std::vector<twin::OperatorState>& truths);
};

}  // namespace safecell::sim
