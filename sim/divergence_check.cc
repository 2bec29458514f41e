#include "sim/divergence_check.h"

#include <cmath>

#include "control/format.h"

namespace safecell::sim {

void DivergenceCheck::Check(double t, double task_error, const std::vector<RobotState>& robots) {
  if (!(task_error <= kTaskError)) {  // NaN counts as over
    if (over_since_ < 0.0) over_since_ = t;
    if (t - over_since_ >= kHold_s) {
      throw SimulationError(Fmt("t = %.3f s: the task error ||sigma_r - sigma|| = %.3g has stayed above %.1f for "
                                "%.1f s: the controller diverged (check the gains and the initial estimate error)",
                                t, task_error, kTaskError, kHold_s));
    }
  } else {
    over_since_ = -1.0;
  }
  const auto& joints = model_.robot->joints();
  const Eigen::Vector2d half = 0.5 * model_.config.floor_size;
  for (size_t i = 0; i < robots.size(); ++i) {
    const RobotState& r = robots[i];
    for (size_t j = 0; j < r.pinned_since.size() && j < joints.size(); ++j) {
      if (t - r.pinned_since[j] >= kPinned_s) {
        throw SimulationError(Fmt("t = %.3f s: worker %zu's joint %s has been held at its position limit for %.1f s: "
                                  "the robot cannot follow its command (the task or the gains ask for more than the "
                                  "joint allows)",
                                  t, i + 1, joints[j].name.c_str(), kPinned_s));
      }
    }
    if (r.q.size() >= 2 && (std::abs(r.q(0)) > half.x() + kOffFloor || std::abs(r.q(1)) > half.y() + kOffFloor)) {
      throw SimulationError(Fmt("t = %.3f s: worker %zu's base is at (%.2f, %.2f), off the %.1f x %.1f m floor: the "
                                "motion diverged",
                                t, i + 1, r.q(0), r.q(1), model_.config.floor_size.x(), model_.config.floor_size.y()));
    }
  }
}

}  // namespace safecell::sim
