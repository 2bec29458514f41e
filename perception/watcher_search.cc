// WatcherObserver's search of each frame: where a camera looks for the
// vests (the window round the last detection, or round where the track
// predicts her, else the whole image) and the detection there, in a file of
// its own (the watcher's other stages are in watcher_observer.cc).
#include <algorithm>
#include <cmath>

#include "perception/watcher_observer.h"

namespace safecell::perception {

cv::Rect WatcherObserver::SearchWindow(const VestDetection& last) {
  const cv::Rect& b = last.box;
  return cv::Rect(b.x - kSearchMarginPx, b.y - kSearchMarginPx, b.width + 2 * kSearchMarginPx,
                  b.height + 2 * kSearchMarginPx);
}

bool WatcherObserver::WindowCuts(const cv::Rect& window, const cv::Rect& passing, const cv::Size& image,
                                 int reach_px) {
  if (passing.empty()) return false;
  const cv::Rect w = window & cv::Rect(0, 0, image.width, image.height);
  const cv::Rect& b = passing;
  return (w.x > 0 && b.x - reach_px < w.x) || (w.y > 0 && b.y - reach_px < w.y) ||
         (w.x + w.width < image.width && b.x + b.width + reach_px > w.x + w.width) ||
         (w.y + w.height < image.height && b.y + b.height + reach_px > w.y + w.height);
}

VestDetection WatcherObserver::DetectInWindow(const VestDetector& detector, const cv::Mat& img, const cv::Rect& window,
                                              bool* cut) {
  cv::Rect passing;
  const VestDetection d = detector.Detect(img, &window, &passing);
  *cut = WindowCuts(window, passing, img.size(), detector.reach_px());
  return *cut ? VestDetection{} : d;
}

WatcherObserver::Search WatcherObserver::SearchFor(int i, double t) const {
  const size_t k = static_cast<size_t>(i);
  Search s;
  if (tracks_.size() != 1) return s;
  const Track& tr = tracks_[0];
  if (tr.last_detection[k].found) {
    s.kind = Search::Kind::kTracked;
    s.window = SearchWindow(tr.last_detection[k]);
    return s;
  }
  if (!tr.tracker.initialized() || t - tr.last_detection_time > params_.lost_after ||
      tr.predicted_searches[k] + 1 >= params_.full_search_every) {
    return s;
  }
  Eigen::Matrix<double, 9, 1> x;
  Eigen::Matrix<double, 9, 9> P;
  tr.tracker.PredictTo(t, &x, &P);
  const CameraModel& cam = cameras_[k];
  const double z = (cam.X_CW() * x.head<3>()).z();
  if (!(z > 0.3)) return s;  // at or behind the camera: the whole image
  const Eigen::Vector2d uv = cam.ProjectWorld(x.head<3>());
  const double f = std::max(cam.fx(), cam.fy());
  const VestDetection& seen = tr.last_seen[k];
  const double vest = seen.found ? 0.5 * std::max(seen.box.width, seen.box.height) : f * 0.3 / z;
  const double half = vest + 3.0 * f * std::sqrt(std::max(P.block<3, 3>(0, 0).trace(), 0.0)) / z + kSearchMarginPx;
  const cv::Size size(cam.config().width, cam.config().height);
  const double reach = 4.0 * (size.width + size.height);  // beyond: no window, the whole image
  if (!uv.allFinite() || !(std::abs(uv.x()) < reach && std::abs(uv.y()) < reach && half < reach)) return s;
  s.kind = Search::Kind::kPredicted;
  s.window = cv::Rect(static_cast<int>(std::floor(uv.x() - half)), static_cast<int>(std::floor(uv.y() - half)),
                      static_cast<int>(std::ceil(2.0 * half)), static_cast<int>(std::ceil(2.0 * half))) &
             cv::Rect(0, 0, size.width, size.height);
  return s;
}

void WatcherObserver::DetectAll(int i, long frame, const Search& search, bool partial, std::vector<VestDetection>* det) {
  const size_t k = static_cast<size_t>(i);
  const cv::Mat& clean = images_[k].bgr;
  cv::Mat& img = sensor_[k];
  const double psf = params_.cameras[k].psf_sigma_px;
  const double exposure = exposure_ms_[k];
  if (tracks_.size() == 1) {
    // One vest: form (optics, noise) and search first the window, then (if
    // the vest is not there, or the window may have cut her blob) the rest
    // of the image; a predicted window that holds no blob is a miss.
    Track& tr = tracks_[0];
    const bool windowed = search.kind != Search::Kind::kWhole;
    const cv::Rect& window = search.window;
    VestDetection& d = (*det)[0];
    bool cut = false;
    if (windowed) {
      noise_.Form(frame, psf, exposure, clean, &img, &window);
      d = DetectInWindow(tr.detector, img, window, &cut);
      if (!d.found && !cut && search.kind == Search::Kind::kPredicted) {
        ++tr.predicted_searches[k];
        ++camera_stats_[k].searched_predicted;
        return;
      }
    }
    if (!d.found) {
      // The rest of the image: drawn whole now if only the window was (its
      // pixels come out the same), then formed around the window.
      if (partial) DrawColour(i, nullptr, /*with_mask=*/false, &images_[k]);
      if (windowed) {
        noise_.FormOutside(frame, psf, exposure, clean, &img, window);
      } else {
        noise_.Form(frame, psf, exposure, clean, &img);
      }
      d = tr.detector.Detect(img);
      tr.predicted_searches[k] = 0;
      ++camera_stats_[k].searched_whole;
    }
    return;
  }
  // Several vests: the whole image is formed once, then each vest is sought
  // in its window first, then in the whole image; a look-alike group's
  // blobs are all kept, for the association.
  noise_.Form(frame, psf, exposure, clean, &img);
  ++camera_stats_[k].searched_whole;
  for (size_t g = 0; g < groups_.size(); ++g) {
    blobs_[k][g] = tracks_[static_cast<size_t>(groups_[g][0])].detector.DetectAll(img);
  }
  for (size_t p = 0; p < tracks_.size(); ++p) {
    Track& tr = tracks_[p];
    if (tr.group >= 0) continue;
    VestDetection& d = (*det)[p];
    if (tr.last_detection[k].found) {
      bool cut = false;
      d = DetectInWindow(tr.detector, img, SearchWindow(tr.last_detection[k]), &cut);
    }
    if (!d.found) d = tr.detector.Detect(img);
  }
}

}  // namespace safecell::perception
