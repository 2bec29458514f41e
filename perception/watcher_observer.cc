#include "perception/watcher_observer.h"

#include "perception/fusion.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace safecell::perception {

namespace {
// The noise of camera i's frame number `frame` (each camera its own stream).
long NoiseFrame(long frame, int i) { return frame * 16 + i; }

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
    tr.delivered.valid = false;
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

const RenderedImage* WatcherObserver::BackgroundOf(int i) {
  const size_t k = static_cast<size_t>(i);
  if (!have_background_[k]) {
    renderers_[k].Render(cameras_[k], static_items_, &backgrounds_[k]);
    if (sample_cameras_[k]) renderers_[k].Render(*sample_cameras_[k], static_items_, &sample_backgrounds_[k]);
    have_background_[k] = true;
  }
  return &backgrounds_[k];
}

void WatcherObserver::RecordPoses(double t) {
  poses_now_.clear();
  for (const twin::WorldBody& b : world_.bodies()) {
    if (b.kind != twin::BodyKind::kFloor && b.kind != twin::BodyKind::kStation) poses_now_.push_back(b.X_WB);
  }
  history_.Record(t, poses_now_, keep_s_ + 1e-6);
}

void WatcherObserver::DrawColour(int i, const RenderRegion* region, bool with_mask, RenderedImage* out) {
  const size_t k = static_cast<size_t>(i);
  const RenderedImage* background = BackgroundOf(i);
  // Blur only at the poses last recorded (RenderView may come after the world moved on).
  bool blur = params_.sensor.motion_blur && !history_.empty() && history_.newest_poses().size() == items_.size();
  for (size_t n = 0; blur && n < items_.size(); ++n) blur = items_[n].X_WB.matrix() == history_.newest_poses()[n].matrix();
  std::vector<cv::Rect>* bounds = blur ? &item_bounds_[k] : nullptr;
  const auto pose = [this](size_t n, double s) { return history_.At(n, s); };
  const double exposure_s = 1e-3 * exposure_ms_[k];
  blur_now_[k] = MotionBlurStats{};
  if (!sample_cameras_[k]) {
    renderers_[k].Render(cameras_[k], items_, out, background, with_mask, region, bounds);
    if (blur) {
      blur_now_[k] = blur_[k].Apply(cameras_[k], 1, items_, *bounds, pose, history_.newest(), exposure_s, *background,
                                    region, &out->bgr);
    }
    return;
  }
  // S x S samples per pixel: the samples drawn (the region's own samples
  // only, for a partial render), then each pixel their mean; depth and mask
  // (when asked for) from one sample at each pixel's centre, the coarse render.
  const int S = cameras_[k].config().pixel_samples;
  const RenderRegion sampled = region ? region->Sampled(S) : RenderRegion{};
  renderers_[k].Render(*sample_cameras_[k], items_, &samples_[k], &sample_backgrounds_[k], /*with_mask=*/false,
                       region ? &sampled : nullptr, bounds);
  if (with_mask) {
    renderers_[k].Render(cameras_[k], items_, out, background, true, region);
  } else if (!region || out->bgr.size() != background->bgr.size()) {
    background->bgr.copyTo(out->bgr);
    background->depth.copyTo(out->depth);
    out->instance.release();
  }  // else: a partial frame; the pixels outside the region are not read
  AverageSamples(samples_[k].bgr, S, &out->bgr, region);
  if (blur) {
    blur_now_[k] = blur_[k].Apply(*sample_cameras_[k], S, items_, *bounds, pose, history_.newest(), exposure_s,
                                  sample_backgrounds_[k], region, &out->bgr);
  }
}

int WatcherObserver::StaticBlocker(int i, const Eigen::Vector3d& p_W) const {
  const size_t k = static_cast<size_t>(i);
  if (!have_background_[k]) return -1;
  const CameraModel& cam = cameras_[k];
  const double z = (cam.X_CW() * p_W).z();
  if (z <= 0.0) return -1;
  const Eigen::Vector2d uv = cam.ProjectWorld(p_W);
  const int u = static_cast<int>(std::floor(uv.x())), v = static_cast<int>(std::floor(uv.y()));
  const RenderedImage& bg = backgrounds_[k];
  if (u < 0 || v < 0 || u >= bg.depth.cols || v >= bg.depth.rows) return -1;
  // In front by more than 5 cm (the static depth's own rasterization error is far below).
  if (!(static_cast<double>(bg.depth.at<float>(v, u)) < z - 0.05)) return -1;
  const int body = static_cast<int>(bg.instance.at<uint16_t>(v, u)) - 1;
  if (body < 0 || world_.bodies()[static_cast<size_t>(body)].kind != twin::BodyKind::kStation) return -1;
  return body;
}

void WatcherObserver::RenderInto(int i, bool noisy, long frame, RenderedImage* out, const RenderRegion* region) {
  DrawColour(i, region, /*with_mask=*/true, out);
  if (noisy) {
    cv::Mat formed;
    noise_.Form(NoiseFrame(frame, i), params_.cameras[static_cast<size_t>(i)].psf_sigma_px,
                exposure_ms_[static_cast<size_t>(i)], out->bgr, &formed);
    out->bgr = formed;
  }
}

void WatcherObserver::RenderView(int i, bool noisy, long frame, RenderedImage* out, const RenderRegion* region) {
  BuildItems();
  RenderInto(i, noisy, frame, out, region);
}

void WatcherObserver::UpdateTrack(double t, const std::vector<VestDetection>& det, int person) {
  Track* track = &tracks_[static_cast<size_t>(person)];
  const bool grouped = track->group >= 0;
  if (grouped && track->tracker.initialized() && t - track->last_detection_time > params_.lost_after) {
    // A look-alike group's track unseen for lost_after is deleted: another may be born in its place.
    if (events_) events_->Emit(t, control::EventKind::kTrackDeleted, "track " + std::to_string(person + 1) + ": no detection for " +
                                                      std::to_string(params_.lost_after) + " s");
    track->tracker = ChestTracker(params_.tracker);
    track->hits = 0;
  }
  Eigen::Vector3d p;
  Eigen::Matrix3d R, B;
  if (Fuse(t, det, &p, &R, person, &B)) {
    const bool born = !track->tracker.initialized();
    track->tracker.Update(t, p, R);
    track->bias = B;
    track->last_detection_time = t;
    if (grouped) {
      ++track->hits;
      char where[96];
      std::snprintf(where, sizeof(where), " at (%.2f, %.2f, %.2f)", p.x(), p.y(), p.z());
      if (born) {
        ++track_births_;
        if (events_) events_->Emit(t, control::EventKind::kTrackBorn, "track " + std::to_string(person + 1) + where);
      }
      if (track->hits == params_.confirm_hits && events_) {
        events_->Emit(t, control::EventKind::kTrackConfirmed, "track " + std::to_string(person + 1) + where);
      }
    }
    int n = 0;
    for (const auto& d : det) n += d.found;
    (n >= 2 ? track->stats.fused_two : track->stats.fused_one) += 1;
  }
  if (!track->tracker.initialized()) return;
  // The link to the leader: late by the latency and its jitter, or lost.
  const long n_sent = link_sent_++;
  if (params_.link_drop_probability > 0.0 && Uniform(2, person, n_sent) < params_.link_drop_probability) {
    ++link_dropped_;
    if (events_) events_->Emit(t, control::EventKind::kEstimateDropped, "person " + std::to_string(person + 1) + ": the link lost an estimate");
    return;
  }
  Pending pend;
  pend.arrival = t + params_.latency + params_.link_jitter * Uniform(3, person, n_sent);
  pend.estimate.t_capture = t;
  Eigen::Matrix<double, 9, 1> x;
  Eigen::Matrix<double, 9, 9> P;
  track->tracker.PredictTo(t, &x, &P);
  pend.estimate.p_WO = x.head<3>();
  pend.estimate.v_WO = x.segment<3>(3);
  pend.estimate.a_WO = x.tail<3>();
  // The filter averages the measurements' noise down; their bias stays.
  pend.estimate.position_cov = P.block<3, 3>(0, 0) + track->bias;
  pend.estimate.valid = t - track->last_detection_time <= params_.lost_after &&
                        (!grouped || track->hits >= params_.confirm_hits);
  track->queue.push_back(pend);
}

control::OperatorEstimate WatcherObserver::Deliver(double t, Track* track) {
  // Deliver what has arrived (with jitter, not always in the order sent);
  // the leader keeps the newest capture, extrapolated to t.
  for (auto it = track->queue.begin(); it != track->queue.end();) {
    if (it->arrival <= t + 1e-12) {
      if (!track->have_delivered || it->estimate.t_capture > track->delivered.t_capture) {
        track->delivered = it->estimate;
        track->have_delivered = true;
      }
      it = track->queue.erase(it);
    } else {
      ++it;
    }
  }
  const control::OperatorEstimate& d = track->delivered;
  control::OperatorEstimate out = d;
  if (!track->have_delivered) {
    out.valid = false;
    return out;
  }
  const double dt = t - d.t_capture;
  out.p_WO = d.p_WO + d.v_WO * dt + 0.5 * d.a_WO * dt * dt;
  out.v_WO = d.v_WO + d.a_WO * dt;
  // What the leader can tell: the estimate it holds is valid and not older than the watchers' own limit allows.
  out.valid = d.valid && (t - d.t_capture <= params_.lost_after + params_.latency + params_.link_jitter);
  return out;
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
