#include "sim/perception_stage.h"

#include <cmath>

namespace safecell::sim {

PerceptionStage::PerceptionStage(const CellModel& model, const twin::CellWorld* world, std::uint64_t seed) {
  const scenario::ScenarioConfig& config = model.config;
  estimates_.resize(config.persons.size());
  for (auto& e : estimates_) e.valid = false;
  if (config.perception.mode != "watchers") {
    observer_ = std::make_unique<perception::IdealObserver>();
    return;
  }
  if (!world) throw scenario::ScenarioError(config.source, {"perception.mode: 'watchers' needs world.enabled: true"});
  perception::WatcherParams wp;
  for (const auto& w : config.watchers) {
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
    wp.cameras.push_back(cam);
  }
  wp.latency = config.perception.latency;
  wp.lost_after = config.perception.lost_after;
  wp.noise.read_noise = config.perception.read_noise;
  wp.noise.shot_noise = config.perception.shot_noise;
  wp.noise.exposure = config.perception.exposure;
  wp.noise.motion_blur_px = config.perception.motion_blur_px;
  wp.seed = seed ^ 0x5bd1e995ULL;
  wp.parallel_cameras = config.perception.parallel_cameras;
  wp.persons.clear();
  for (const auto& p : config.persons) {
    const auto dims = twin::HumanBodyDims::FromStature(p.stature);
    wp.persons.push_back({p.vest, dims.hip_height + dims.chest_z});
  }
  auto w = std::make_unique<perception::WatcherObserver>(*world, wp);
  watchers_ = w.get();
  observer_ = std::move(w);
}

void PerceptionStage::Run(double t, const std::vector<twin::OperatorState>& truths) {
  observer_->Observe(t, truths, &estimates_);
}

}  // namespace safecell::sim
