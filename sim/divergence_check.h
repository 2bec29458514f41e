#pragma once
// Divergence that does not wait for NaN: a run whose state is finite but
// meaningless ends with a SimulationError (exit 1, nothing complete-looking
// written), when
//   - the task error ||sigma_r - sigma|| stays above kTaskError for kHold_s
//     (a runaway controller with finite values gave 30-43 m and exit 0 before);
//   - a joint is held at a position limit for kPinned_s without a break
//     (the plant saturates instead of tracking);
//   - a robot's base leaves the floor by more than kOffFloor.
// The thresholds are far from every healthy run (the paper cell: task error
// at most 0.47, from its 0.10 start error; limits touched for milliseconds).

#include <vector>

#include "sim/cell_model.h"
#include "sim/robot_state.h"

namespace safecell::sim {

class DivergenceCheck {
 public:
  static constexpr double kTaskError = 2.0;  // m (and rad), the stacked task's norm
  static constexpr double kHold_s = 0.5;
  static constexpr double kPinned_s = 2.0;
  static constexpr double kOffFloor = 0.5;  // m beyond the floor's edge

  explicit DivergenceCheck(const CellModel& model) : model_(model) {}
  // Throws SimulationError when the state at t has diverged.
  void Check(double t, double task_error, const std::vector<RobotState>& robots);

 private:
  const CellModel& model_;
  double over_since_ = -1.0;  // since when the task error has been above kTaskError, -1 if not
};

}  // namespace safecell::sim
