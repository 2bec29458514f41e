#include "scenario/random_walk.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace safecell::scenario {
namespace {

// Plan distance from p to a footprint (0 inside).
double DistanceTo(const Footprint& f, const Eigen::Vector2d& p) {
  const double c = std::cos(f.yaw), s = std::sin(f.yaw);
  const Eigen::Vector2d d = p - f.center;
  const Eigen::Vector2d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  const Eigen::Vector2d out = (local.cwiseAbs() - f.half).cwiseMax(0.0);
  return out.norm();
}

bool Clear(const std::vector<Footprint>& solids, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double clearance) {
  const double length = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(length / 0.05)));
  for (int k = 0; k <= n; ++k) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / n);
    for (const Footprint& f : solids) {
      if (DistanceTo(f, p) < clearance) return false;
    }
  }
  return true;
}

}  // namespace

bool DrawRandomWalk(const RandomWalkConfig& config, const Eigen::Vector2d& start,
                    const std::vector<Footprint>& solids, std::vector<twin::OperatorAction>* actions,
                    std::string* error) {
  std::mt19937_64 rng(config.seed);
  auto uniform = [&](const Eigen::Vector2d& range) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
    return range.x() + u * (range.y() - range.x());
  };
  actions->clear();
  auto pause = [&](double duration) {
    twin::OperatorAction a;
    a.kind = twin::OperatorAction::Kind::kPause;
    a.duration = duration;
    a.label = "pause";
    actions->push_back(a);
  };
  auto walk = [&](const Eigen::Vector2d& to, const std::string& label) {
    twin::OperatorAction a;
    a.kind = twin::OperatorAction::Kind::kWalk;
    a.target = to;
    a.speed = uniform(config.speed);
    a.label = label;
    actions->push_back(a);
  };
  pause(uniform(config.start_pause));
  Eigen::Vector2d here = start;
  for (long leg = 0; leg < config.legs; ++leg) {
    bool found = false;
    Eigen::Vector2d to;
    for (int attempt = 0; attempt < 1000 && !found; ++attempt) {
      to = {uniform({config.area_lo.x(), config.area_hi.x()}), uniform({config.area_lo.y(), config.area_hi.y()})};
      found = (to - here).norm() >= config.min_leg && Clear(solids, here, to, config.clearance);
    }
    if (!found) {
      *error = "leg " + std::to_string(leg + 1) + ": no point of `area` at least `min_leg` away is reachable in a "
               "straight line keeping `clearance` from the stations and occluders in 1000 draws: widen `area`, or "
               "lower `clearance` or `min_leg`";
      return false;
    }
    char label[64];
    std::snprintf(label, sizeof(label), "walk to (%.2f, %.2f)", to.x(), to.y());
    walk(to, label);
    pause(uniform(config.pause));
    here = to;
  }
  // The exit, straight when that keeps clear, else by a drawn point between.
  if (!Clear(solids, here, config.exit, config.clearance)) {
    bool found = false;
    Eigen::Vector2d via;
    for (int attempt = 0; attempt < 1000 && !found; ++attempt) {
      via = {uniform({config.area_lo.x(), config.area_hi.x()}), uniform({config.area_lo.y(), config.area_hi.y()})};
      found = Clear(solids, here, via, config.clearance) && Clear(solids, via, config.exit, config.clearance);
    }
    if (!found) {
      *error = "the exit: no straight way, nor one by a point of `area`, keeps `clearance` from the stations and "
               "occluders: move `exit`, or lower `clearance`";
      return false;
    }
    walk(via, "walk towards the exit");
  }
  walk(config.exit, "walk to the exit");
  return true;
}

}  // namespace safecell::scenario
