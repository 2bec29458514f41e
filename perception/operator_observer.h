#pragma once
// What stands between the persons and the leader: something that, at each
// control tick, says what is known of each person's chest. The watchers
// (cameras, detection, tracking) implement it; so does the ideal observer
// used for comparisons.

#include <vector>

#include "control/operator_estimate.h"
#include "twin/operator_script.h"

namespace safecell::perception {

class OperatorObserver {
 public:
  virtual ~OperatorObserver() = default;
  // Called once per control tick with the simulation time and the truth of
  // the world, one state per person (which a real watcher may only see
  // through its images). Writes one estimate per person, in the same order.
  virtual void Observe(double t, const std::vector<twin::OperatorState>& truths,
                       std::vector<control::OperatorEstimate>* estimates) = 0;
  virtual const char* name() const = 0;
};

// "Ideal perception": the leader receives every person's true chest
// position, velocity and acceleration, with no delay and zero covariance.
class IdealObserver final : public OperatorObserver {
 public:
  void Observe(double t, const std::vector<twin::OperatorState>& truths,
               std::vector<control::OperatorEstimate>* estimates) override;
  const char* name() const override { return "ideal"; }
};

}  // namespace safecell::perception
