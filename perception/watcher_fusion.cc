// WatcherObserver's fusion of one vest's detections into a measurement:
// each view checked against the vest's predicted footprint
// (perception/view_footprint.h), the rays weighted by their noise, the
// covariance from their geometry and the bias part apart (the watcher's
// other stages are in watcher_observer.cc).
#include <algorithm>
#include <cmath>

#include "perception/fusion.h"
#include "perception/view_footprint.h"
#include "perception/watcher_observer.h"

namespace safecell::perception {

bool WatcherObserver::Fuse(double t, const std::vector<VestDetection>& det, Eigen::Vector3d* p_W, Eigen::Matrix3d* R,
                           int person, Eigen::Matrix3d* B) {
  if (B) B->setZero();
  Track& track = tracks_[static_cast<size_t>(person)];
  const bool geometric = params_.covariance == WatcherParams::Covariance::kGeometric;
  // Each view's pixel noise: a whole blob's, widened by its centroid's bias
  // against the footprint the track predicts (the least complete blob's before it is born).
  Eigen::Vector3d p_pred = Eigen::Vector3d::Zero();
  const bool predicted = geometric && track.tracker.initialized();
  if (predicted) {
    ChestTracker::Vector9 x;
    ChestTracker::Matrix9 P;
    track.tracker.PredictTo(t, &x, &P);
    p_pred = x.head<3>();
  }
  std::vector<int> seen;
  std::vector<Eigen::Vector2d> sigma_px, bias_px;  // per used view, along u and v: the whole noise, and its bias part
  for (size_t i = 0; i < det.size(); ++i) {
    if (!det[i].found) continue;
    // Before the track is born there is no footprint to check the blob
    // against: its completeness is unknown, so it gets the bias the model
    // gives a blob with min_fill of its area and of its height, the blob's
    // own radius standing in for the footprint's radius and half height (a
    // wide bias for the first view, not a bound: the first estimate's
    // covariance is the measurement's). (A floor keeps the bias
    // information finite when the model's terms are 0.)
    const double r_blob = std::sqrt(det[i].area_px / M_PI);
    Eigen::Vector2d b = params_.bias.Std(r_blob, params_.min_fill, params_.min_fill, r_blob).cwiseMax(1e-3);
    if (predicted) {
      const ViewFootprint fp = PredictFootprint(cameras_[i], p_pred,
                                                params_.persons[static_cast<size_t>(person)].vest_semi_axes, det[i],
                                                params_.bias);
      if (fp.in_front && fp.fill < params_.min_fill) {
        ++track.stats.dropped_views;
        continue;
      }
      if (fp.in_front) {
        track.stats.partial_views += fp.partial;
        b = fp.bias_px.cwiseMax(1e-3);
      }
    }
    seen.push_back(static_cast<int>(i));
    bias_px.push_back(b);
    sigma_px.push_back({std::hypot(params_.detection_sigma_px, b.x()), std::hypot(params_.detection_sigma_px, b.y())});
  }
  if (seen.empty()) return false;
  const CameraModel& c0 = cameras_[static_cast<size_t>(seen[0])];
  const VestDetection& d0 = det[static_cast<size_t>(seen[0])];
  // A look-alike track's views were assigned camera by camera: rays that
  // miss each other by more than birth_gap_m are two persons' blobs, and
  // the point between them is nobody's; the first view alone is used then.
  double gap = 0.0;
  const bool grouped = track.group >= 0;
  if (seen.size() >= 2) {
    const CameraModel& c1 = cameras_[static_cast<size_t>(seen[1])];
    const VestDetection& d1 = det[static_cast<size_t>(seen[1])];
    Eigen::Vector3d mid;
    if (TriangulateMidpoint(c0, d0.uv, c1, d1.uv, &mid, &gap) && (!grouped || gap <= params_.birth_gap_m)) {
      if (!geometric) {
        *p_W = mid;
        *R = params_.two_view_std * params_.two_view_std * Eigen::Matrix3d::Identity();
        return true;
      }
      // The point closest to both rays, each weighted by its noise across it.
      const Eigen::Matrix3d J0 = RayInformation(c0, d0.uv, mid, sigma_px[0]);
      const Eigen::Matrix3d J1 = RayInformation(c1, d1.uv, mid, sigma_px[1]);
      const Eigen::Matrix3d J = J0 + J1;
      *p_W = J.ldlt().solve(J0 * c0.X_WC().translation() + J1 * c1.X_WC().translation());
      *R = FusedCovariance(J, 2, params_.height_std);
      if (B) {
        *B = FusedCovariance(RayInformation(c0, d0.uv, mid, bias_px[0]) + RayInformation(c1, d1.uv, mid, bias_px[1]), 2,
                             params_.height_std);
      }
      return p_W->allFinite() && R->allFinite();
    }
  }
  if (!IntersectHeight(c0, d0.uv, prior_height_[static_cast<size_t>(person)], p_W)) return false;
  *R = geometric ? FusedCovariance(RayInformation(c0, d0.uv, *p_W, sigma_px[0]), 1, params_.height_std)
                 : params_.one_view_std * params_.one_view_std * Eigen::Matrix3d::Identity();
  if (B && geometric) *B = FusedCovariance(RayInformation(c0, d0.uv, *p_W, bias_px[0]), 1, params_.height_std);
  return R->allFinite();
}

}  // namespace safecell::perception
