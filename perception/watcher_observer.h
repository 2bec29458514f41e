#pragma once
// The watchers: cameras that render the world, find the vests in their
// images, and together estimate each person's chest. Per frame (each
// camera at its own rate): render -> image formation (the lens's PSF, the
// EMVA sensor, the auto-exposure) -> detection (pixels only, one detector
// per vest colour) -> fusion (two-view triangulation after undistortion,
// or one ray against the chest-height prior) -> an IMM tracker
// (chest_tracker.h), one per person. A vest colour worn by one person is
// her identity; persons sharing a colour are told apart by association
// (association.h: gated minimum-cost assignment of blobs to tracks, births,
// confirmation, deletion; see WatcherParams).
// Every estimate carries its capture time and reaches the leader `latency`
// later, extrapolated to the leader's time by the filter's model, its
// covariance with it (EstimateCovariance). With no
// detection for `lost_after` the estimate is declared lost (valid = false).
// Cameras due at the same tick render and detect in parallel (the first on
// the caller's thread, the others on a WorkerPool made once); each has its
// own buffers, so results do not depend on the scheduling.

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "control/event_sink.h"
#include "perception/bias_consider.h"
#include "perception/camera_model.h"
#include "perception/chest_tracker.h"
#include "perception/image_noise.h"
#include "perception/motion_blur.h"
#include "perception/operator_observer.h"
#include "perception/renderer.h"
#include "perception/view_footprint.h"
#include "perception/vest_detector.h"
#include "perception/worker_pool.h"
#include "twin/cell_world.h"

namespace safecell::perception {

// A person the watchers look for: her vest (her identity in the images) and
// her standing chest height (the one-view fusion's prior, from the declared stature).
struct WatchedPerson {
  twin::Vest vest = twin::Vest::kOrange;
  double chest_height = 1.31;  // m
  Eigen::Vector3d vest_semi_axes{0.115, 0.145, 0.12};  // m: the vest's ellipsoid (twin::ChestSemiAxes)
};

// A camera's declared faults: dark (black frames) or freeze (the last
// image again, with fresh timestamps) over [from, to) s; and frames lost at random.
struct CameraFault {
  enum class Kind { kDark, kFreeze } kind = Kind::kDark;
  double from = 0.0, to = 0.0;
};
struct CameraFaults {
  std::vector<CameraFault> windows;
  double drop_probability = 0.0;
};

struct WatcherParams {
  std::vector<CameraConfig> cameras;
  std::vector<CameraFaults> faults;  // per camera (empty: none)
  SensorParams sensor;
  std::vector<WatchedPerson> persons = {WatchedPerson{}};  // in the scenario's order
  TrackerParams tracker;
  double latency = 0.05;            // s, processing + network
  double lost_after = 0.5;          // s without a detection
  // Persons in look-alike vests (the same colour): their blobs are
  // associated with tracks (perception/association.h) with this pixel noise;
  // a track is born from unassigned blobs (two views whose rays meet within
  // birth_gap_m at a chest's height, else one view), confirmed (its estimate
  // valid) after confirm_hits fused frames, and deleted after lost_after
  // without one (a new track may then be born in its place).
  double association_sigma_px = 2.0;
  double birth_gap_m = 0.3;
  int confirm_hits = 3;
  // The measurement's covariance. kGeometric (the default): from the rays'
  // geometry (perception/fusion.h: each view's pixel noise across its ray,
  // the chest-height prior along z for one view), each view's pixel noise
  // being detection_sigma_px widened by its blob's centroid bias bound
  // (perception/view_footprint.h); a view with less than min_fill of the
  // vest's predicted footprint is not used. kConstant: two_view_std or
  // one_view_std in every direction, every blob used as it is.
  enum class Covariance { kGeometric, kConstant };
  Covariance covariance = Covariance::kGeometric;
  double detection_sigma_px = 0.03;  // px: the detector's centroid noise (measured 0.008-0.022: view_footprint.h)
  double height_std = 0.01;         // m: the chest-height prior's (her walk's bob: 0.46-0.70 cm measured)
  double min_fill = 0.2;            // a blob with less of the predicted footprint is not used
  // The visible vest's centroid is off the chest's image by a bias (shading,
  // an arm in front, her posture) that stays while she does, which the
  // tracker cannot average out; what it leaves in the estimate is added to
  // the estimate's covariance (kGeometric; perception/bias_consider.h, with
  // the bias's measured persistence bias_correlation). Its std, per image
  // axis (perception/view_footprint.h's CentroidBias): across her body
  // `fraction` of the footprint's radius for a whole vest and `per_loss`
  // more per share of its area the blob lacks; up her body `fraction_v`,
  // `per_loss_v` per share of area and `per_height_loss_v` of the half
  // height per share of the height it lacks; at least `floor_px`.
  CentroidBias bias;
  BiasCorrelation bias_correlation;
  double two_view_std = 0.02;       // m, measurement std with two views (kConstant)
  double one_view_std = 0.08;       // m, with one view (the height prior; kConstant)
  double link_jitter = 0.0;            // s: each estimate is late by latency + U[0, link_jitter] ...
  double link_drop_probability = 0.0;  // ... or lost with this probability (seeded)
  std::uint64_t seed = 1;
  bool parallel_cameras = true;  // the cameras due at one tick on threads of their own
  // One vest, lost in a camera while the other views keep her track: that
  // camera searches where the track predicts her chest (PredictedWindow),
  // and the whole image every full_search_every-th frame (1: every frame whole).
  int full_search_every = 10;
  // While one vest is tracked, draw only its search window and the metering
  // grid (the same pixels, the same results; false: every frame whole).
  bool render_windows = true;
};

// What a camera delivered (over all persons).
struct CameraStats {
  long frames = 0;           // frames due
  long dropped = 0;          // lost at random (no image)
  long dark = 0, frozen = 0; // frames in a dark or frozen window
  double blind_s = 0.0;      // time without a fresh image: dropped and dark frames, frame periods
  double frozen_s = 0.0;     // time sending a frozen image
  // Frames whose image was searched whole, and frames of a lost vest
  // searched only where her track predicted her (WatcherParams::full_search_every).
  long searched_whole = 0, searched_predicted = 0;
  // Frames drawn with motion blur (motion_blur.h), their sub-frames in all, and the largest image motion seen (px).
  long blurred = 0, subframes = 0;
  double max_motion_px = 0.0;
};

struct WatcherStats {
  std::vector<long> frames, detections;  // per camera; detections of one person's vest
  long fused_two = 0, fused_one = 0;
  long partial_views = 0;  // views whose blob had less than the whole predicted footprint (widened)
  long dropped_views = 0;  // views with less than min_fill of it (not used)
  long bias_excess_dropped = 0;  // estimates whose bias excess made the covariance at their capture not positive (the filter's own sent)
};

class WatcherObserver final : public OperatorObserver {
 public:
  // `world` is read for rendering only (its bodies and their current poses).
  WatcherObserver(const twin::CellWorld& world, const WatcherParams& params);

  void Observe(double t, const std::vector<twin::OperatorState>& truths,
               std::vector<control::OperatorEstimate>* estimates) override;
  const char* name() const override { return "watchers"; }
  const WatcherParams& params() const { return params_; }

  int num_cameras() const { return static_cast<int>(cameras_.size()); }
  int num_persons() const { return static_cast<int>(tracks_.size()); }
  const CameraModel& camera(int i) const { return cameras_[static_cast<size_t>(i)]; }
  // Whether camera i saw the person's vest in its latest frame.
  bool detected(int i, int person = 0) const { return last_detection(i, person).found; }
  const VestDetection& last_detection(int i, int person = 0) const {
    return tracks_[static_cast<size_t>(person)].last_detection[static_cast<size_t>(i)];
  }
  const WatcherStats& stats(int person = 0) const { return tracks_[static_cast<size_t>(person)].stats; }
  double last_capture_time(int person = 0) const { return tracks_[static_cast<size_t>(person)].delivered.estimate.t_capture; }
  const CameraStats& camera_stats(int i) const { return camera_stats_[static_cast<size_t>(i)]; }
  long link_sent() const { return link_sent_; }
  long track_births() const { return track_births_; }
  // Persons sharing a vest colour (each list has two or more; empty when every vest is distinct).
  const std::vector<std::vector<int>>& look_alike_groups() const { return groups_; }
  long link_dropped() const { return link_dropped_; }
  // Where the faults, the lost frames and the lost estimates are reported (may be null).
  void set_events(control::EventSink* events) { events_ = events; }
  // Camera i's latest frame's motion blur (subframes 0: none).
  const MotionBlurStats& last_blur(int i) const { return blur_now_[static_cast<size_t>(i)]; }
  // Camera i's exposure for its next frame (ms): the auto-exposure's state.
  double exposure_ms(int i) const { return exposure_ms_[static_cast<size_t>(i)]; }

  // The fixed solid (a station or an occluder: its index in the world's
  // bodies) in front of the point p_W in camera i's render of the static
  // cell, or -1: nothing fixed in front, the point outside the image or
  // behind the camera, or the static cell not rendered yet (before the
  // camera's first frame). A diagnostic of the truth (the stage's, never
  // the estimate's): why a camera cannot see a person.
  int StaticBlocker(int i, const Eigen::Vector3d& p_W) const;
  // The window searched first around a vest's last detection: its blob's
  // box grown by kSearchMarginPx on each side (a person crosses a few
  // pixels per frame: 1.6 m/s at 30 Hz is under 5 px at 2 m from a 640 px
  // camera). When any pixel passing the colour test there (`passing`, its
  // box) comes within the detector's reach of the window's edge inside the
  // image, a blob may continue beyond the edge (WindowCuts): the whole image
  // is searched then, so the window changes no detection of a blob it holds.
  static constexpr int kSearchMarginPx = 24;
  static cv::Rect SearchWindow(const VestDetection& last);
  static bool WindowCuts(const cv::Rect& window, const cv::Rect& passing, const cv::Size& image, int reach_px);
  // Where camera i looks for the one vest this frame: round its last
  // detection there (kTracked); else, while her track holds (a detection in
  // some camera within lost_after) and fewer than full_search_every - 1
  // frames were searched so since the last whole one, round her chest as the
  // track predicts it at t, projected: half-width the vest's last box in
  // this camera (0.3 m at that depth before one), plus three standard
  // deviations of the predicted position and kSearchMarginPx (kPredicted,
  // the window empty when she is predicted off the image); else the whole image.
  struct Search {
    enum class Kind { kWhole, kTracked, kPredicted } kind = Kind::kWhole;
    cv::Rect window;
  };
  Search SearchFor(int i, double t) const;
  // Renders camera i at the world's current poses; `noisy` applies the
  // optics and the sensor (at the camera's current exposure) of frame `frame`.
  // When those poses are the last tick's Observe saw, the moving bodies are
  // blurred over the camera's current exposure (the one its next frame will
  // use: the auto-exposure has moved on since its last).
  // `region`: only its pixels (the rest is the static cell).
  void RenderView(int i, bool noisy, long frame, RenderedImage* out, const RenderRegion* region = nullptr);
  // Fuses one set of detections of one vest (one per camera, same capture
  // time): returns false when no camera saw it.
  // `person` gives the one-view height prior.
  // `t`: the detections' capture time (the track's prediction there gives
  // each view's footprint; a track not yet born skips the footprints).
  // Counts the partial and dropped views in the track's stats.
  // *R: the measurement's whole covariance (noise and bias); *B, when
  // given: its bias part alone.
  bool Fuse(double t, const std::vector<VestDetection>& detections, Eigen::Vector3d* p_W, Eigen::Matrix3d* R,
            int person = 0, Eigen::Matrix3d* B = nullptr);

  // The estimate's position covariance at t (>= the filter's time): the
  // filter's own prediction plus what the measurements' correlated bias
  // leaves, carried over the same interval. The analysis mixes the models'
  // gains into one (an approximation): should its excess make the
  // covariance not positive, the filter's own is returned and *excess_kept is false.
  static Eigen::Matrix3d EstimateCovariance(const ChestTracker& tracker, const BiasConsider& consider, double t,
                                            bool* excess_kept = nullptr);

 private:
  // An estimate on its way to the leader, with the filter and the bias
  // analysis as they were at its capture: the leader extrapolates it to its
  // own time, and its covariance goes with it (EstimateCovariance).
  struct Pending {
    double arrival = 0.0;
    control::OperatorEstimate estimate;
    ChestTracker tracker;
    BiasConsider consider;
  };
  const twin::CellWorld& world_;
  WatcherParams params_;
  std::vector<CameraModel> cameras_;
  std::vector<Renderer> renderers_;  // one per camera: cameras render in parallel
  std::vector<RenderedImage> images_;  // per camera: the render (clean)
  std::vector<cv::Mat> sensor_;        // per camera: what the sensor reads out (optics, noise)
  // The floor and the stations never move: rendered once per camera, then
  // every frame draws the moving bodies over them.
  std::vector<RenderItem> static_items_;
  std::vector<RenderedImage> backgrounds_;
  // Cameras with pixel_samples S > 1: the camera of their samples
  // (SampleCameraConfig), its static cell and its latest samples (null, empty: S = 1).
  std::vector<std::unique_ptr<CameraModel>> sample_cameras_;
  std::vector<RenderedImage> sample_backgrounds_, samples_;
  // Camera i's colour image of the moving bodies over the static cell
  // (S x S samples per pixel when its pixel_samples say so), the whole image
  // or `region`'s pixels.
  // Moving bodies are blurred over the exposure (blur_, history_) when the
  // sensor says so and the world stands at the last recorded poses.
  void DrawColour(int i, const RenderRegion* region, bool with_mask, RenderedImage* out);
  // The moving bodies' poses (items_' order) over the longest exposure, recorded each tick by Observe.
  PoseHistory history_;
  std::vector<Eigen::Isometry3d> poses_now_;
  double keep_s_ = 0.0;
  std::vector<MotionBlur> blur_;      // per camera
  std::vector<std::vector<cv::Rect>> item_bounds_;  // per camera: the moving bodies' footprints at t
  std::vector<MotionBlurStats> blur_now_;           // per camera: its latest frame's blur
  void RecordPoses(double t);
  std::vector<bool> have_background_;
  ImageNoise noise_;
  // One person: her vest's detector, her filter, what reaches the leader.
  struct Track {
    VestDetector detector;
    ChestTracker tracker;
    std::vector<VestDetection> last_detection;  // per camera
    std::vector<VestDetection> last_seen;       // per camera: the last found
    std::vector<int> predicted_searches;        // per camera: frames searched by prediction since a whole one
    double last_detection_time = -1e9;
    std::deque<Pending> queue;
    Pending delivered;  // the newest capture that has arrived
    bool have_delivered = false;
    WatcherStats stats;
    int group = -1;  // its look-alike group (several persons in one vest colour), -1 when its vest is its own
    int hits = 0;    // fused frames since the track was born (a look-alike group's)
    BiasConsider consider;  // what the measurements' correlated bias leaves in the filter's estimate
  };
  std::unique_ptr<WorkerPool> pool_;  // the cameras' threads beyond the caller's (parallel_cameras), made at the first shared tick
  std::vector<Track> tracks_;
  std::vector<std::vector<int>> groups_;  // look-alike groups: persons sharing a vest colour
  std::vector<double> prior_height_;      // per person (track): the one-view fusion's chest height
  // [camera][group]: every blob of the group's colour in the camera's latest frame (and in its last fresh one).
  std::vector<std::vector<std::vector<VestDetection>>> blobs_, frozen_blobs_;
  long track_births_ = 0;
  // Assigns the look-alike groups' blobs of the due cameras to their tracks
  // (gated, minimum cost), births in free tracks, into det[camera][person].
  void Associate(double t, const std::vector<int>& due, std::vector<std::vector<VestDetection>>* det);
  std::vector<RenderItem> items_;
  std::vector<double> next_frame_;
  std::vector<long> frame_index_;
  std::vector<double> exposure_ms_;  // per camera
  std::vector<CameraStats> camera_stats_;
  std::vector<int> fault_state_;     // per camera: -1 none, else the CameraFault::Kind in force
  std::vector<std::vector<VestDetection>> frozen_;  // per camera: the detections of its last fresh frame
  std::vector<char> dropped_now_;    // per camera: this tick's frame was lost
  cv::Mat dark_;                     // a black frame (the auto-exposure meters it)
  long link_sent_ = 0, link_dropped_ = 0;
  control::EventSink* events_ = nullptr;
  // The sensor noise's frame number of camera i's frame `frame` (each camera its own stream).
  static long NoiseFrame(long frame, int i) { return frame * 16 + i; }
  // A uniform draw in [0, 1) from (seed, stream, a, b): the drops and the jitter.
  double Uniform(std::uint64_t stream, long a, long b) const;
  int FaultAt(int camera, double t) const;  // -1 or the kind in force at t
  // Detects every person's vest in camera k's fresh image (noise applied as
  // the windows need it), into det[person]. `partial`: only the search
  // window and the metering grid were drawn (the rest is drawn on a miss).
  void DetectAll(int k, long frame, const Search& search, bool partial, std::vector<VestDetection>* det);
  // `detector` on `window` of `img`; empty, with *cut, when WindowCuts says the window may have cut a blob.
  static VestDetection DetectInWindow(const VestDetector& detector, const cv::Mat& img, const cv::Rect& window,
                                      bool* cut);

  // Fuses a tick's detections of person p, updates her filter, queues her estimate.
  void UpdateTrack(double t, const std::vector<VestDetection>& det, int person);
  control::OperatorEstimate Deliver(double t, Track* track);
  void BuildItems();
  void RenderInto(int i, bool noisy, long frame, RenderedImage* out, const RenderRegion* region = nullptr);
  // The static part of camera i's view, rendered on first use. The cameras'
  // backgrounds are made before the threads start (see Observe).
  const RenderedImage* BackgroundOf(int i);
};

}  // namespace safecell::perception
