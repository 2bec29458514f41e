// WatcherObserver::Associate: the look-alike groups' blobs to their tracks
// (perception/association.h), in a file of its own (the watcher's other
// stages are in watcher_observer.cc).
#include <limits>

#include "perception/association.h"
#include "perception/fusion.h"
#include "perception/watcher_observer.h"

namespace safecell::perception {

void WatcherObserver::Associate(double t, const std::vector<int>& due, std::vector<std::vector<VestDetection>>* det) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (size_t g = 0; g < groups_.size(); ++g) {
    const std::vector<int>& members = groups_[g];
    // The live tracks' predictions (a track unseen for lost_after is about to be deleted: free).
    std::vector<char> live(members.size(), 0);
    std::vector<Eigen::Vector3d> p_pred(members.size(), Eigen::Vector3d::Zero());
    std::vector<Eigen::Matrix3d> P_pred(members.size(), Eigen::Matrix3d::Identity());
    for (size_t m = 0; m < members.size(); ++m) {
      const Track& tr = tracks_[static_cast<size_t>(members[m])];
      if (!tr.tracker.initialized() || t - tr.last_detection_time > params_.lost_after) continue;
      live[m] = 1;
      ChestTracker::Vector9 x;
      ChestTracker::Matrix9 P;
      tr.tracker.PredictTo(t, &x, &P);
      p_pred[m] = x.head<3>();
      P_pred[m] = P.block<3, 3>(0, 0);
    }
    // Per camera: the gated minimum-cost assignment of its blobs to the live tracks.
    std::vector<std::vector<char>> taken(cameras_.size());
    for (int i : due) {
      const size_t k = static_cast<size_t>(i);
      const std::vector<VestDetection>& blobs = blobs_[k][g];
      taken[k].assign(blobs.size(), 0);
      std::vector<std::vector<double>> cost(members.size(), std::vector<double>(blobs.size(), kInf));
      for (size_t m = 0; m < members.size(); ++m) {
        if (!live[m]) continue;
        for (size_t b = 0; b < blobs.size(); ++b) {
          const double d2 = PixelMahalanobis2(cameras_[k], p_pred[m], P_pred[m], blobs[b].uv, params_.association_sigma_px);
          if (d2 < kPixelGate2) cost[m][b] = d2;
        }
      }
      const std::vector<int> a = AssignMinCost(cost, kPixelGate2);
      for (size_t m = 0; m < members.size(); ++m) {
        VestDetection& d = (*det)[k][static_cast<size_t>(members[m])];
        d = VestDetection{};
        if (a[m] >= 0) {
          d = blobs[static_cast<size_t>(a[m])];
          taken[k][static_cast<size_t>(a[m])] = 1;
        }
      }
    }
    // A blob inside a live track's gate is that person's (a fragment of
    // her vest, an arm across it): never a birth.
    for (int i : due) {
      const size_t k = static_cast<size_t>(i);
      for (size_t b = 0; b < blobs_[k][g].size(); ++b) {
        for (size_t m = 0; m < members.size() && !taken[k][b]; ++m) {
          if (live[m] && PixelMahalanobis2(cameras_[k], p_pred[m], P_pred[m], blobs_[k][g][b].uv,
                                           params_.association_sigma_px) < kPixelGate2) {
            taken[k][b] = 1;
          }
        }
      }
    }
    // ... nor a point within kBirthClearance of a live track's prediction.
    constexpr double kBirthClearance = 0.5;  // m: two persons' chests are never closer
    auto clear_of_live = [&](const Eigen::Vector3d& p) {
      for (size_t m = 0; m < members.size(); ++m) {
        if (live[m] && (p - p_pred[m]).head<2>().norm() < kBirthClearance) return false;
      }
      return true;
    };
    // Births in the free tracks: first two views whose rays meet (within
    // birth_gap_m, at a chest's height), the closest pair first; then one view.
    for (size_t m = 0; m < members.size(); ++m) {
      if (live[m]) continue;
      double best_gap = params_.birth_gap_m;
      int bk1 = -1, bk2 = -1, bb1 = -1, bb2 = -1;
      for (size_t x = 0; x < due.size(); ++x) {
        for (size_t y = x + 1; y < due.size(); ++y) {
          const size_t k1 = static_cast<size_t>(due[x]), k2 = static_cast<size_t>(due[y]);
          for (size_t b1 = 0; b1 < blobs_[k1][g].size(); ++b1) {
            if (taken[k1][b1]) continue;
            for (size_t b2 = 0; b2 < blobs_[k2][g].size(); ++b2) {
              if (taken[k2][b2]) continue;
              Eigen::Vector3d p;
              double gap = kInf;
              if (!TriangulateMidpoint(cameras_[k1], blobs_[k1][g][b1].uv, cameras_[k2], blobs_[k2][g][b2].uv, &p, &gap)) continue;
              if (gap < best_gap && p.z() > 0.6 && p.z() < 2.2 && clear_of_live(p)) {
                best_gap = gap;
                bk1 = static_cast<int>(k1), bk2 = static_cast<int>(k2), bb1 = static_cast<int>(b1), bb2 = static_cast<int>(b2);
              }
            }
          }
        }
      }
      const size_t person = static_cast<size_t>(members[m]);
      if (bk1 >= 0) {
        (*det)[static_cast<size_t>(bk1)][person] = blobs_[static_cast<size_t>(bk1)][g][static_cast<size_t>(bb1)];
        (*det)[static_cast<size_t>(bk2)][person] = blobs_[static_cast<size_t>(bk2)][g][static_cast<size_t>(bb2)];
        taken[static_cast<size_t>(bk1)][static_cast<size_t>(bb1)] = taken[static_cast<size_t>(bk2)][static_cast<size_t>(bb2)] = 1;
        continue;
      }
      for (int i : due) {  // one view: the largest blob nobody took
        const size_t k = static_cast<size_t>(i);
        int best = -1;
        for (size_t b = 0; b < blobs_[k][g].size(); ++b) {
          Eigen::Vector3d p;
          if (taken[k][b] || !IntersectHeight(cameras_[k], blobs_[k][g][b].uv, prior_height_[person], &p) ||
              !clear_of_live(p)) {
            continue;
          }
          if (best < 0 || blobs_[k][g][b].area_px > blobs_[k][g][static_cast<size_t>(best)].area_px) {
            best = static_cast<int>(b);
          }
        }
        if (best >= 0) {
          (*det)[k][person] = blobs_[k][g][static_cast<size_t>(best)];
          taken[k][static_cast<size_t>(best)] = 1;
          break;
        }
      }
    }
  }
}

}  // namespace safecell::perception
