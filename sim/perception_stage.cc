#include "sim/perception_stage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace safecell::sim {

perception::CameraConfig CameraConfigOf(const scenario::WatcherConfig& w) {
  perception::CameraConfig cam;
  cam.name = w.name;
  cam.position = w.position;
  cam.look_at = w.look_at;
  cam.width = w.width;
  cam.height = w.height;
  cam.fov_y_rad = w.fov_y_deg * M_PI / 180.0;
  cam.fps = w.fps;
  cam.distortion = w.distortion;
  cam.psf_sigma_px = w.psf_sigma_px;
  cam.pixel_samples = w.pixel_samples;
  return cam;
}

PerceptionStage::PerceptionStage(const CellModel& model, const twin::CellWorld* world, std::uint64_t seed) {
  const scenario::ScenarioConfig& config = model.config;
  estimates_.resize(config.persons.size());
  for (const auto& p : config.persons) person_names_.push_back(p.name);
  world_ = world;
  track_of_person_.resize(config.persons.size());
  for (size_t p = 0; p < track_of_person_.size(); ++p) track_of_person_[p] = static_cast<int>(p);
  for (auto& e : estimates_) e.valid = false;
  if (config.perception.mode != "watchers") {
    observer_ = std::make_unique<perception::IdealObserver>();
    return;
  }
  if (!world) throw scenario::ScenarioError(config.source, {"perception.mode: 'watchers' needs world.enabled: true"});
  perception::WatcherParams wp;
  for (const auto& w : config.watchers) {
    wp.cameras.push_back(CameraConfigOf(w));
    perception::CameraFaults faults;
    faults.drop_probability = w.drop_probability;
    for (const auto& f : w.faults) {
      faults.windows.push_back({f.kind == "freeze" ? perception::CameraFault::Kind::kFreeze
                                                   : perception::CameraFault::Kind::kDark,
                                f.from, f.to});
    }
    wp.faults.push_back(faults);
  }
  wp.latency = config.perception.latency;
  wp.lost_after = config.perception.lost_after;
  wp.sensor = config.perception.sensor;
  wp.link_jitter = config.perception.link_jitter;
  wp.link_drop_probability = config.perception.link_drop_probability;
  wp.seed = seed ^ 0x5bd1e995ULL;
  wp.parallel_cameras = config.perception.parallel_cameras;
  wp.render_windows = config.perception.render_windows;
  wp.full_search_every = config.perception.full_search_every;
  wp.covariance = config.perception.covariance == "constant" ? perception::WatcherParams::Covariance::kConstant
                                                             : perception::WatcherParams::Covariance::kGeometric;
  wp.detection_sigma_px = config.perception.detection_sigma_px;
  wp.height_std = config.perception.height_std;
  wp.min_fill = config.perception.min_fill;
  wp.bias_fraction = config.perception.bias_fraction;
  wp.bias_floor_px = config.perception.bias_floor_px;
  wp.persons.clear();
  for (const auto& p : config.persons) {
    const auto dims = twin::HumanBodyDims::FromStature(p.stature);
    wp.persons.push_back({p.vest, dims.hip_height + dims.chest_z, twin::ChestSemiAxes(dims)});
  }
  auto w = std::make_unique<perception::WatcherObserver>(*world, wp);
  watchers_ = w.get();
  observer_ = std::move(w);
}

void PerceptionStage::set_events(control::EventSink* events) {
  events_ = events;
  if (watchers_) watchers_->set_events(events);
}

void PerceptionStage::Run(double t, const std::vector<twin::OperatorState>& truths) {
  observer_->Observe(t, truths, &estimates_);
  if (watchers_ && !watchers_->look_alike_groups().empty()) CheckIdentities(t, truths);
  if (watchers_) CheckOcclusions(t, truths);
}

void PerceptionStage::CheckOcclusions(double t, const std::vector<twin::OperatorState>& truths) {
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
      if (events_) {
        if (was >= 0) {
          char held[48];
          std::snprintf(held, sizeof(held), " (%.2f s)", t - hidden_since_[k][p]);
          events_->Emit(t, control::EventKind::kViewClear, cam + ": " + person_names_[p] + "'s chest no more behind '" +
                                             world_->bodies()[static_cast<size_t>(was)].name + "'" + held);
        }
        if (b >= 0) {
          events_->Emit(t, control::EventKind::kViewBlocked, cam + ": " + person_names_[p] + "'s chest behind '" +
                                               world_->bodies()[static_cast<size_t>(b)].name + "'");
        }
      }
      if (b >= 0) hidden_since_[k][p] = t;
      was = b;
    }
  }
}

void PerceptionStage::CheckIdentities(double t, const std::vector<twin::OperatorState>& truths) {
  const auto& groups = watchers_->look_alike_groups();
  matched_.resize(groups.size(), 0);
  for (size_t g = 0; g < groups.size(); ++g) {
    // The persons whose current track has a valid estimate.
    std::vector<int> persons, tracks;
    for (int p : groups[g]) {
      const int k = track_of_person_[static_cast<size_t>(p)];
      if (estimates_[static_cast<size_t>(k)].valid) {
        persons.push_back(p);
        tracks.push_back(k);
      }
    }
    if (persons.size() < 2) continue;
    auto cost = [&](const std::vector<int>& trk) {
      double c = 0.0;
      for (size_t i = 0; i < persons.size(); ++i) {
        c += (estimates_[static_cast<size_t>(trk[i])].p_WO - truths[static_cast<size_t>(persons[i])].p_WC).head<2>().norm();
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
    if (events_) {
      char closer[64];
      std::snprintf(closer, sizeof(closer), " (%.2f m closer in sum)", now - best_cost);
      events_->Emit(t, control::EventKind::kTrackSwap, change + closer);
    }
  }
}
}  // namespace safecell::sim
