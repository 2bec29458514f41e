#include "sim/perception_scoring.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "perception/watcher_observer.h"

namespace safecell::sim {

PerceptionScoring::PerceptionScoring(const CellModel& model, const std::vector<control::OperatorEstimate>& estimates,
                                     const perception::WatcherObserver* watchers, const twin::CellWorld* world)
    : watchers_(watchers), world_(world), estimates_(&estimates) {
  for (const auto& p : model.config.persons) person_names_.push_back(p.name);
  track_of_person_.resize(model.config.persons.size());
  for (size_t p = 0; p < track_of_person_.size(); ++p) track_of_person_[p] = static_cast<int>(p);
}

void PerceptionScoring::Run(double t, const std::vector<twin::OperatorState>& truths, control::EventSink* events) {
  if (!watchers_) return;
  if (!watchers_->look_alike_groups().empty()) CheckIdentities(t, truths, events);
  CheckOcclusions(t, truths, events);
}

void PerceptionScoring::CheckOcclusions(double t, const std::vector<twin::OperatorState>& truths,
                                        control::EventSink* events) {
  const size_t n_cam = static_cast<size_t>(watchers_->num_cameras()), n_per = truths.size();
  if (frames_seen_.empty()) {
    frames_seen_.assign(n_cam, 0);
    blocker_.assign(n_cam, std::vector<int>(n_per, -1));
    hidden_s_.assign(n_cam, std::vector<double>(n_per, 0.0));
    hidden_since_.assign(n_cam, std::vector<double>(n_per, 0.0));
  }
  for (size_t k = 0; k < n_cam; ++k) {
    const long frames = watchers_->camera_stats(static_cast<int>(k)).frames;
    if (frames == frames_seen_[k]) continue;  // no frame of this camera at this tick
    frames_seen_[k] = frames;
    const std::string& cam = watchers_->camera(static_cast<int>(k)).config().name;
    const double period = 1.0 / watchers_->camera(static_cast<int>(k)).config().fps;
    for (size_t p = 0; p < n_per; ++p) {
      const int b = watchers_->StaticBlocker(static_cast<int>(k), truths[p].p_WC);
      if (b >= 0) hidden_s_[k][p] += period;
      int& was = blocker_[k][p];
      if (b == was) continue;
      if (events) {
        if (was >= 0) {
          char held[48];
          std::snprintf(held, sizeof(held), " (%.2f s)", t - hidden_since_[k][p]);
          events->Emit(t, control::EventKind::kViewClear, cam + ": " + person_names_[p] + "'s chest no more behind '" +
                                             world_->bodies()[static_cast<size_t>(was)].name + "'" + held);
        }
        if (b >= 0) {
          events->Emit(t, control::EventKind::kViewBlocked, cam + ": " + person_names_[p] + "'s chest behind '" +
                                               world_->bodies()[static_cast<size_t>(b)].name + "'");
        }
      }
      if (b >= 0) hidden_since_[k][p] = t;
      was = b;
    }
  }
}

void PerceptionScoring::CheckIdentities(double t, const std::vector<twin::OperatorState>& truths,
                                        control::EventSink* events) {
  const auto& groups = watchers_->look_alike_groups();
  matched_.resize(groups.size(), 0);
  for (size_t g = 0; g < groups.size(); ++g) {
    // The persons whose current track has a valid estimate.
    std::vector<int> persons, tracks;
    for (int p : groups[g]) {
      const int k = track_of_person_[static_cast<size_t>(p)];
      if ((*estimates_)[static_cast<size_t>(k)].valid) {
        persons.push_back(p);
        tracks.push_back(k);
      }
    }
    if (persons.size() < 2) continue;
    auto cost = [&](const std::vector<int>& trk) {
      double c = 0.0;
      for (size_t i = 0; i < persons.size(); ++i) {
        c += ((*estimates_)[static_cast<size_t>(trk[i])].p_WO - truths[static_cast<size_t>(persons[i])].p_WC).head<2>().norm();
      }
      return c;
    };
    const double now = cost(tracks);
    std::vector<int> perm = tracks, best = tracks;
    std::sort(perm.begin(), perm.end());
    double best_cost = now;
    do {
      const double c = cost(perm);
      if (c < best_cost) {
        best_cost = c;
        best = perm;
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
    const bool first = !matched_[g];
    matched_[g] = 1;
    if (best == tracks || (!first && best_cost >= now - kSwapMargin)) continue;
    std::string change;
    for (size_t i = 0; i < persons.size(); ++i) {
      if (best[i] == tracks[i]) continue;
      if (!change.empty()) change += ", ";
      change += "person " + std::to_string(persons[i] + 1) + " now followed by track " + std::to_string(best[i] + 1);
      track_of_person_[static_cast<size_t>(persons[i])] = best[i];
    }
    if (first) continue;  // the first matching is the tracks' naming, not a switch
    ++id_swaps_;
    if (events) {
      char closer[64];
      std::snprintf(closer, sizeof(closer), " (%.2f m closer in sum)", now - best_cost);
      events->Emit(t, control::EventKind::kTrackSwap, change + closer);
    }
  }
}
}  // namespace safecell::sim
