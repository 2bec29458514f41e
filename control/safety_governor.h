#pragma once
// The leader's safety governor: each tick it turns the nominal path, the
// clock and the persons' estimates into the reference sigma_r and its first
// two time derivatives. Three methods implement it: the paper's law
// (control/safety_layer.h, `safety.method: paper`), the protective layer
// (control/protective_layer.h, `safety.method: protective`) and the shield
// (control/shield.h, `safety.method: shield`).

#include <algorithm>
#include <vector>

#include "control/event_sink.h"
#include "control/operator_estimate.h"
#include "control/reference_path.h"
#include "control/safe_stop.h"
#include "control/safety_status.h"
#include "control/types.h"

namespace safecell::control {

enum class SafetyMethod { kPaper, kProtective, kShield };
// The scenario's word for it (safety.method): "paper", "protective", "shield".
inline const char* ToString(SafetyMethod method) {
  return method == SafetyMethod::kPaper ? "paper" : method == SafetyMethod::kProtective ? "protective" : "shield";
}

// The nominal timing at time t: s_n = t - t0 on [0, s_f], and its rate.
// Before the task's clock starts (the cell's start hold) s_n = 0, rate 0.
struct NominalTiming {
  double s = 0.0;
  double s_dot = 0.0;
};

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

  // The task's clock: it runs from t = 0 unless held, and a held clock
  // starts at StartTask's t0 (control/start_gate.h: the agents agree).
  void HoldTask() { started_ = false; }
  void StartTask(double t0) {
    started_ = true;
    t0_ = t0;
  }
  bool task_started() const { return started_; }
  double task_start() const { return t0_; }

 protected:
  NominalTiming Nominal(double t, double s_f) const {
    if (!started_) return NominalTiming{};
    const double tau = t - t0_;
    return NominalTiming{std::clamp(tau, 0.0, s_f), tau < s_f ? 1.0 : 0.0};
  }
  // The start of every method's tick: the nominal timing at t on `path`,
  // and the tick's status reset to it (s_n; p_n from the path sampled at
  // s_n into *sample).
  NominalTiming BeginTick(double t, const ReferencePath& path, PathSample* sample, SafetyStatus* status) const {
    const NominalTiming nominal = Nominal(t, path.final_s());
    *status = SafetyStatus{};
    status->s_n = nominal.s;
    path.SampleAt(nominal.s, sample);
    status->p_n = sample->sigma.head<3>();
    return nominal;
  }
  // In nominal mode the reference runs on the nominal timing (the methods
  // that keep their own s_r: the shield and the protective layer).
  static void FollowNominal(SafetyMode mode, const NominalTiming& nominal, double* s_r, double* s_r_dot) {
    if (mode != SafetyMode::kNominal) return;
    *s_r = nominal.s;
    *s_r_dot = nominal.s_dot;
  }

 private:
  bool started_ = true;
  double t0_ = 0.0;
};

}  // namespace safecell::control
