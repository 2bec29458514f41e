#pragma once
// What stands between the operator and the leader: something that, at each
// control tick, says what is known of the operator's chest. The watchers
// (cameras, detection, tracking) implement it; so does the ideal observer
// used for comparisons.

#include "control/operator_estimate.h"
#include "twin/operator_script.h"

namespace safecell::perception {

class OperatorObserver {
 public:
  virtual ~OperatorObserver() = default;
  // Called once per control tick with the simulation time and the truth of
  // the world (which a real watcher may only see through its images).
  virtual control::OperatorEstimate Observe(double t, const twin::OperatorState& truth) = 0;
  virtual const char* name() const = 0;
};

// "Ideal perception": the leader receives the true chest position, velocity
// and acceleration, with no delay and zero covariance.
class IdealObserver final : public OperatorObserver {
 public:
  control::OperatorEstimate Observe(double t, const twin::OperatorState& truth) override;
  const char* name() const override { return "ideal"; }
};

}  // namespace safecell::perception
