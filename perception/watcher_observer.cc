// WatcherObserver's tick: the cameras made from their configs (the
// constructor), each camera's frame when due (faults, drops, exposure, the
// search and detection), then the persons' tracks (watcher_tracks.cc). The
// image formation is in watcher_render.cc, the search in watcher_search.cc,
// the association in watcher_association.cc, the fusion in watcher_fusion.cc.
#include "perception/watcher_observer.h"

#include "perception/fusion.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace safecell::perception {

namespace {
std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

const char* FaultName(int kind) { return kind == static_cast<int>(CameraFault::Kind::kDark) ? "dark" : "frozen"; }
}  // namespace

double WatcherObserver::Uniform(std::uint64_t stream, long a, long b) const {
  std::uint64_t h = SplitMix(params_.seed ^ SplitMix(stream));
  h = SplitMix(h ^ static_cast<std::uint64_t>(a));
  h = SplitMix(h ^ static_cast<std::uint64_t>(b));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

int WatcherObserver::FaultAt(int camera, double t) const {
  if (static_cast<size_t>(camera) >= params_.faults.size()) return -1;
  for (const CameraFault& f : params_.faults[static_cast<size_t>(camera)].windows) {
    if (t + 1e-9 >= f.from && t + 1e-9 < f.to) return static_cast<int>(f.kind);
  }
  return -1;
}

WatcherObserver::WatcherObserver(const twin::CellWorld& world, const WatcherParams& params)
    : world_(world), params_(params), noise_(params.sensor, params.seed) {
  for (const auto& c : params.cameras) {
    cameras_.emplace_back(c);
    sample_cameras_.push_back(c.pixel_samples > 1 ? std::make_unique<CameraModel>(SampleCameraConfig(c)) : nullptr);
  }
  samples_.resize(cameras_.size());
  sample_backgrounds_.resize(cameras_.size());
  renderers_.resize(cameras_.size());
  images_.resize(cameras_.size());
  sensor_.resize(cameras_.size());
  backgrounds_.resize(cameras_.size());
  have_background_.assign(cameras_.size(), false);
  next_frame_.assign(cameras_.size(), 0.0);
  frame_index_.assign(cameras_.size(), 0);
  exposure_ms_.resize(cameras_.size());
  for (size_t k = 0; k < cameras_.size(); ++k) {  // within the limits and the frame period from the first frame on
    exposure_ms_[k] = std::clamp(params.sensor.exposure_ms, params.sensor.exposure_min_ms,
                                 params.sensor.LongestExposure(1.0 / cameras_[k].config().fps));
  }
  camera_stats_.assign(cameras_.size(), CameraStats{});
  blur_.assign(cameras_.size(), MotionBlur(params.sensor.motion_blur_step_px));
  item_bounds_.resize(cameras_.size());
  blur_now_.resize(cameras_.size());
  for (size_t k = 0; k < cameras_.size(); ++k) {
    keep_s_ = std::max(keep_s_, 1e-3 * params.sensor.LongestExposure(1.0 / cameras_[k].config().fps));
  }
  fault_state_.assign(cameras_.size(), -1);
  frozen_.assign(cameras_.size(), std::vector<VestDetection>(params.persons.size()));
  dropped_now_.assign(cameras_.size(), 0);
  if (params.faults.size() > cameras_.size()) throw std::invalid_argument("WatcherObserver: more fault lists than cameras");
  for (const WatchedPerson& person : params.persons) {
    Track tr;
    tr.detector = VestDetector(VestDetectorParams::ForVest(person.vest));
    tr.tracker = ChestTracker(params.tracker);
    tr.last_detection.resize(cameras_.size());
    tr.last_seen.resize(cameras_.size());
    tr.predicted_searches.assign(cameras_.size(), 0);
    tr.stats.frames.assign(cameras_.size(), 0);
    tr.stats.detections.assign(cameras_.size(), 0);
    tr.delivered.estimate.valid = false;
    tracks_.push_back(std::move(tr));
  }
  // Look-alike groups: persons sharing a vest colour are told apart by association, not by colour.
  prior_height_.resize(params.persons.size());
  for (size_t p = 0; p < params.persons.size(); ++p) prior_height_[p] = params.persons[p].chest_height;
  for (int v = 0; v < twin::kNumVests; ++v) {
    std::vector<int> members;
    for (size_t p = 0; p < params.persons.size(); ++p)
      if (static_cast<int>(params.persons[p].vest) == v) members.push_back(static_cast<int>(p));
    if (members.size() < 2) continue;
    double mean = 0.0;
    for (int p : members) mean += params.persons[static_cast<size_t>(p)].chest_height / members.size();
    for (int p : members) {
      tracks_[static_cast<size_t>(p)].group = static_cast<int>(groups_.size());
      prior_height_[static_cast<size_t>(p)] = mean;  // a track does not know whose it is
    }
    groups_.push_back(members);
  }
  blobs_.assign(cameras_.size(), std::vector<std::vector<VestDetection>>(groups_.size()));
  frozen_blobs_ = blobs_;
}

void WatcherObserver::BuildItems() {
  items_.clear();
  static_items_.clear();
  const auto& bodies = world_.bodies();
  for (size_t b = 0; b < bodies.size(); ++b) {
    const bool fixed = bodies[b].kind == twin::BodyKind::kFloor || bodies[b].kind == twin::BodyKind::kStation;
    (fixed ? static_items_ : items_).push_back({&bodies[b].mesh, bodies[b].X_WB, bodies[b].rgb, static_cast<int>(b) + 1});
  }
}

void WatcherObserver::Observe(double t, const std::vector<twin::OperatorState>& /*truths*/,
                              std::vector<control::OperatorEstimate>* estimates) {
  RecordPoses(t);  // every tick: the exposures of the frames to come reach back over them
  // Frames due now: render, noise, detect (the cameras in parallel).
  std::vector<int> due;
  for (size_t i = 0; i < cameras_.size(); ++i) {
    if (t + 1e-9 >= next_frame_[i]) due.push_back(static_cast<int>(i));
  }
  const size_t n_persons = tracks_.size();
  // det[camera][person]
  std::vector<std::vector<VestDetection>> det(cameras_.size(), std::vector<VestDetection>(n_persons));
  if (!due.empty()) {
    BuildItems();
    for (int i : due) BackgroundOf(i);  // on this thread: the workers only read them
    auto work = [&](int i) {
      const size_t k = static_cast<size_t>(i);
      const long frame = NoiseFrame(frame_index_[k], i);
      const double period = 1.0 / cameras_[k].config().fps;
      const int fault = FaultAt(i, t);
      const double p_drop = k < params_.faults.size() ? params_.faults[k].drop_probability : 0.0;
      dropped_now_[k] = p_drop > 0.0 && Uniform(1, i, frame_index_[k]) < p_drop;
      for (auto& b : blobs_[k]) b.clear();
      if (dropped_now_[k]) return;  // no image: nothing seen, the exposure unchanged
      if (fault == static_cast<int>(CameraFault::Kind::kFreeze)) {
        det[k] = frozen_[k];  // the same image again: the same detections
        blobs_[k] = frozen_blobs_[k];
        return;
      }
      if (fault == static_cast<int>(CameraFault::Kind::kDark)) {
        // A black frame: nothing detected; the auto-exposure opens up
        // meanwhile. A freeze right after repeats this black image.
        exposure_ms_[k] = noise_.NextExposure(dark_, exposure_ms_[k], period);
        for (auto& d : frozen_[k]) d = VestDetection{};
        for (auto& b : frozen_blobs_[k]) b.clear();
        return;
      }
      // While one vest is tracked in this camera, only its search window
      // (grown by the PSF's reach) and the auto-exposure's metering grid are
      // drawn: those pixels are the whole render's, so the detections and
      // the exposure are too. A miss in the window draws the rest (DetectAll).
      const Search search = SearchFor(i, t);
      RenderRegion window;
      const bool partial = params_.render_windows && search.kind != Search::Kind::kWhole;
      if (partial) {
        window.rect = ImageNoise::Footprint(search.window, params_.cameras[k].psf_sigma_px,
                                            cv::Size(cameras_[k].config().width, cameras_[k].config().height));
        window.step = ImageNoise::kMeterStep;
        window.offset = ImageNoise::kMeterOffset;
      }
      DrawColour(i, partial ? &window : nullptr, /*with_mask=*/false, &images_[k]);
      DetectAll(i, frame, search, partial, &det[k]);
      frozen_[k] = det[k];
      frozen_blobs_[k] = blobs_[k];
      exposure_ms_[k] = noise_.NextExposure(images_[k].bgr, exposure_ms_[k], period);
    };
    if (dark_.empty() && !cameras_.empty()) {
      dark_ = cv::Mat::zeros(cameras_[0].config().height, cameras_[0].config().width, CV_8UC3);
    }
    if (params_.parallel_cameras && due.size() > 1) {
      if (!pool_) pool_ = std::make_unique<WorkerPool>(static_cast<int>(cameras_.size()) - 1);
      pool_->Run(static_cast<int>(due.size()), [&](int j) { work(due[static_cast<size_t>(j)]); });
    } else {
      for (int i : due) work(i);
    }
    if (!groups_.empty()) Associate(t, due, &det);
    for (int i : due) {
      const size_t k = static_cast<size_t>(i);
      const std::string& name = cameras_[k].config().name;
      const double period = 1.0 / cameras_[k].config().fps;
      CameraStats& cs = camera_stats_[k];
      ++cs.frames;
      const int fault = FaultAt(i, t);
      if (fault != fault_state_[k]) {
        if (events_ && fault_state_[k] >= 0) {
          events_->Emit(t, control::EventKind::kWatcherFaultEnd, name + ": " + FaultName(fault_state_[k]) + " no more");
        }
        if (events_ && fault >= 0) events_->Emit(t, control::EventKind::kWatcherFault, name + ": " + FaultName(fault) + " (declared)");
        fault_state_[k] = fault;
      }
      if (dropped_now_[k]) {
        ++cs.dropped;
        cs.blind_s += period;
        if (events_) events_->Emit(t, control::EventKind::kFrameDropped, name + ": frame " + std::to_string(frame_index_[k]) + " lost");
      } else if (fault == static_cast<int>(CameraFault::Kind::kDark)) {
        ++cs.dark;
        cs.blind_s += period;
      } else if (fault == static_cast<int>(CameraFault::Kind::kFreeze)) {
        ++cs.frozen;
        cs.frozen_s += period;
      }
      if (!dropped_now_[k] && fault < 0 && blur_now_[k].subframes > 0) {
        ++cs.blurred;
        cs.subframes += blur_now_[k].subframes;
        cs.max_motion_px = std::max(cs.max_motion_px, blur_now_[k].motion_px);
      }
      for (size_t p = 0; p < n_persons; ++p) {
        Track& tr = tracks_[p];
        if (!dropped_now_[k]) tr.last_detection[k] = det[k][p];  // a lost frame: the search window stays
        if (det[k][p].found) tr.last_seen[k] = det[k][p];
        ++tr.stats.frames[k];
        tr.stats.detections[k] += det[k][p].found;
      }
      ++frame_index_[k];
      next_frame_[k] += 1.0 / cameras_[k].config().fps;
    }
    // Fuse this tick's views of each person, update her filter, queue her estimate.
    std::vector<VestDetection> views(cameras_.size());
    for (size_t p = 0; p < n_persons; ++p) {
      for (size_t k = 0; k < cameras_.size(); ++k) views[k] = det[k][p];
      UpdateTrack(t, views, static_cast<int>(p));
    }
  }
  estimates->resize(n_persons);
  for (size_t p = 0; p < n_persons; ++p) (*estimates)[p] = Deliver(t, &tracks_[p]);
}

}  // namespace safecell::perception
