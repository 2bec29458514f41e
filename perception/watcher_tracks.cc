// WatcherObserver's person tracks and the estimate link: a tick's
// detections of one person fused and filtered (the IMM tracker), and the
// estimate queued to the leader over the lossy, jittered link, in a file of
// its own (the watcher's other stages are in watcher_observer.cc).
#include "perception/watcher_observer.h"

#include "perception/fusion.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace safecell::perception {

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
    const double dt = born ? 0.0 : t - track->tracker.time();
    track->tracker.Update(t, p, R);
    if (born) track->consider.Reset();  // a new track, or one born again after a deletion
    const double speed = track->tracker.x().segment<2>(3).norm();
    track->consider.Update(track->tracker.transition(), track->tracker.gain(), B, track->consider.Travel(speed, dt));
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
  bool excess_kept = true;
  pend.estimate.position_cov = EstimateCovariance(track->tracker, track->consider, t, &excess_kept);
  if (!excess_kept) ++track->stats.bias_excess_dropped;
  pend.tracker = track->tracker;
  pend.consider = track->consider;
  pend.estimate.valid = t - track->last_detection_time <= params_.lost_after &&
                        (!grouped || track->hits >= params_.confirm_hits);
  track->queue.push_back(pend);
}

Eigen::Matrix3d WatcherObserver::EstimateCovariance(const ChestTracker& tracker, const BiasConsider& consider, double t,
                                                    bool* excess_kept) {
  // The filter averages the measurements' noise down, and their bias only
  // as far as it is white: the rest stays (perception/bias_consider.h).
  const Eigen::Matrix3d own = tracker.PredictPositionCovariance(t);
  const Eigen::Matrix3d cov = own + consider.PositionExcess(ChestTracker::ExtrapolationRows(t - tracker.time()));
  const bool kept = cov.allFinite() && cov.llt().info() == Eigen::Success;  // positive definite (LLT passes a NaN)
  if (excess_kept) *excess_kept = kept;
  return kept ? cov : own;
}

control::OperatorEstimate WatcherObserver::Deliver(double t, Track* track) {
  // Deliver what has arrived (with jitter, not always in the order sent);
  // the leader keeps the newest capture, extrapolated to t.
  for (auto it = track->queue.begin(); it != track->queue.end();) {
    if (it->arrival <= t + 1e-12) {
      if (!track->have_delivered || it->estimate.t_capture > track->delivered.estimate.t_capture) {
        track->delivered = *it;
        track->have_delivered = true;
      }
      it = track->queue.erase(it);
    } else {
      ++it;
    }
  }
  const control::OperatorEstimate& d = track->delivered.estimate;
  control::OperatorEstimate out = d;
  if (!track->have_delivered) {
    out.valid = false;
    return out;
  }
  const double dt = t - d.t_capture;
  out.p_WO = d.p_WO + d.v_WO * dt + 0.5 * d.a_WO * dt * dt;
  out.v_WO = d.v_WO + d.a_WO * dt;
  // The covariance extrapolated with it over the estimate's age (without:
  // the NEES of four walks' moving ticks 1.50 at the capture, 2.47 delivered).
  out.position_cov = EstimateCovariance(track->delivered.tracker, track->delivered.consider, t);
  // What the leader can tell: the estimate it holds is valid and not older than the watchers' own limit allows.
  out.valid = d.valid && (t - d.t_capture <= params_.lost_after + params_.latency + params_.link_jitter);
  return out;
}

}  // namespace safecell::perception
