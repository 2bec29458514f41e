#pragma once
// The cell's start: the robots hold still until their agents agree, then
// the task's clock starts. Each agent starts from its own prior estimate of
// the cell (control.initial_estimate_error); while the estimates disagree,
// the paper's local control (12) turns the disagreement into motion (a
// transient of several cm, enough to drag a tool over a station's edge),
// so a real cell enables motion only once its estimators have settled.
// Every agent measures its own residual (AgentStepInfo::residual: its
// observer's innovation and its reference estimator's consensus error, both
// local) and reports it on the safety channel; the leader opens the gate
// when every residual has been below the tolerance, and the task's nominal
// timing starts then. The gate never closes again.

#include <string>
#include <vector>

namespace safecell::control {

struct StartHoldParams {
  bool enabled = true;
  double tolerance = 1e-3;  // m: each agent's residual below this opens the gate
  double timeout = 10.0;    // s: past this a still-closed gate is reported (the cell stays held)
};

class StartGate {
 public:
  explicit StartGate(const StartHoldParams& params) : params_(params), open_(!params.enabled) {}

  bool open() const { return open_; }
  double opened_at() const { return opened_at_; }  // s; 0 when there is no hold
  bool timed_out() const { return timed_out_; }

  // After tick t (dt long): the agents' residuals. Returns true on the
  // tick the gate opens (it is open from t + dt on).
  bool Update(double t, double dt, const std::vector<double>& residuals) {
    if (open_) return false;
    double worst = 0.0;
    for (double r : residuals) worst = r > worst ? r : worst;
    worst_ = worst;
    if (worst <= params_.tolerance) {
      open_ = true;
      opened_at_ = t + dt;
      return true;
    }
    if (!timed_out_ && t + dt >= params_.timeout) timed_out_ = true;
    return false;
  }
  double worst_residual() const { return worst_; }  // at the last closed tick

 private:
  StartHoldParams params_;
  bool open_;
  bool timed_out_ = false;
  double opened_at_ = 0.0;
  double worst_ = 0.0;
};

}  // namespace safecell::control
