#include "sim/perception_stage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "perception/watcher_observer.h"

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
  for (auto& e : estimates_) e.valid = false;
  if (config.perception.mode != scenario::PerceptionMode::kWatchers) {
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
  wp.tracker = config.perception.tracker;
  wp.bias.fraction = config.perception.bias_fraction;
  wp.bias.per_loss = config.perception.bias_per_loss;
  wp.bias.fraction_v = config.perception.bias_fraction_v;
  wp.bias.per_loss_v = config.perception.bias_per_loss_v;
  wp.bias.per_height_loss_v = config.perception.bias_per_height_loss_v;
  wp.bias.floor_px = config.perception.bias_floor_px;
  wp.persons.clear();
  for (const auto& p : config.persons) {
    const auto dims = twin::HumanBodyDims::FromStature(p.stature);
    wp.persons.push_back({p.vest, dims.hip_height + dims.chest_z, twin::ChestSemiAxes(dims)});
  }
  auto w = std::make_unique<perception::WatcherObserver>(*world, wp);
  watchers_ = w.get();
  observer_ = std::move(w);
}

PerceptionStage::~PerceptionStage() = default;

void PerceptionStage::set_events(control::EventSink* events) {
  if (watchers_) watchers_->set_events(events);
}

void PerceptionStage::Run(double t, const std::vector<twin::OperatorState>& truths) {
  // The ideal observer copies the truth; the watchers render the posed world
  // and never read it (the scoring against the truth: perception_scoring.h).
  observer_->Observe(t, truths, &estimates_);
}

}  // namespace safecell::sim
