#pragma once
// `operator.random_walk`: a seeded walk through the cell in place of a
// written script. She waits a drawn time, walks `legs` straight legs between
// floor points drawn in `area`, each at a drawn speed, pausing a drawn time
// after each, and leaves at the end by walking to `exit`. Every point and
// every leg keeps `clearance` from the solid stations and the occluders (a
// leg drawn through one is drawn again), so she walks among the stations,
// not through them. The same seed gives the same walk, on every machine (the
// draws use the 53 high bits of a 64-bit Mersenne Twister, no std
// distribution). A sweep varies `operator.random_walk.seed` to draw
// hundreds of walks. Documented in docs/SCENARIOS.md.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "twin/operator_script.h"

namespace safecell::scenario {

struct RandomWalkConfig {
  std::uint64_t seed = 1;
  Eigen::Vector2d start_pause = {0.0, 10.0};  // s, the wait before the first leg
  long legs = 6;                              // legs between drawn points (the exit comes after)
  Eigen::Vector2d speed = {0.8, 2.0};         // m/s, each leg's cruise speed
  Eigen::Vector2d pause = {0.0, 4.0};         // s, after each leg
  Eigen::Vector2d area_lo = {-6.0, -4.5}, area_hi = {6.0, 4.5};  // m, where the points are drawn
  double clearance = 0.5;                     // m, from any solid's footprint
  double min_leg = 1.0;                       // m, the shortest leg
  Eigen::Vector2d exit = {7.0, -5.5};         // m, where she leaves to
};

// A solid's plan footprint: a box centred at `center`, turned by `yaw`.
struct Footprint {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d half = Eigen::Vector2d::Zero();
  double yaw = 0.0;
};

// The script's actions from `start`; false with `*error` naming what could
// not be drawn (and the field to change) when 1000 draws found no leg clear
// of the footprints.
bool DrawRandomWalk(const RandomWalkConfig& config, const Eigen::Vector2d& start,
                    const std::vector<Footprint>& solids, std::vector<twin::OperatorAction>* actions,
                    std::string* error);

}  // namespace safecell::scenario
