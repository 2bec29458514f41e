#pragma once
// The leader's safety governor: each tick it turns the nominal path, the
// clock and the persons' estimates into the reference sigma_r and its first
// two time derivatives. Three methods implement it: the paper's law
// (control/safety_layer.h, `safety.method: paper`), the protective layer
// (control/protective_layer.h, `safety.method: protective`) and the shield
// (control/shield.h, `safety.method: shield`).

#include <vector>

#include "control/event_sink.h"
#include "control/operator_estimate.h"
#include "control/safe_stop.h"
#include "control/safety_status.h"
#include "control/types.h"

namespace safecell::control {

enum class SafetyMethod { kPaper, kProtective, kShield };

class SafetyGovernor {
 public:
  virtual ~SafetyGovernor() = default;
  // `persons`: one estimate per tracked person (invalid ones are lost).
  virtual void Step(double t, const std::vector<OperatorEstimate>& persons, double dt, EventSink* events) = 0;
  virtual const Vector& sigma_r() const = 0;
  virtual const Vector& sigma_r_dot() const = 0;
  virtual const Vector& sigma_r_ddot() const = 0;
  virtual const SafetyStatus& status() const = 0;
  virtual double f_min() const = 0;  // the paper's threshold on f (logged in every method)
  // The stop every robot executes on the safety channel (the shield's
  // failsafe); inactive for the other methods.
  virtual const StopCommand& stop() const {
    static const StopCommand kNone;
    return kNone;
  }
};

}  // namespace safecell::control
