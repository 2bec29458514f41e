#include "control/cell_controller.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

namespace safecell::control {

AgentMessage MakeInitialAgentState(const TaskFunction& task, const Vector& xh0, double k_sigma) {
  AgentMessage m;
  task.Apply(xh0, &m.z);
  m.z *= k_sigma;
  m.w.setZero(task.dim());
  m.xh = xh0;
  return m;
}

namespace {

// safety.enabled: false switches the layer off under every method: the
// paper's layer, disabled, follows the nominal path (always NOMINAL) and
// still reports the paper's f for comparison.
std::unique_ptr<SafetyGovernor> MakeGovernor(const LoadTransportPath& path, const CellControllerConfig& config) {
  if (config.safety.enabled && config.method == SafetyMethod::kProtective) {
    return std::make_unique<ProtectiveLayer>(path, config.safety, config.envelope, config.obstacles);
  }
  if (config.safety.enabled && config.method == SafetyMethod::kShield) {
    return std::make_unique<Shield>(path, config.safety, config.envelope, config.joint_rate_use);
  }
  return std::make_unique<SafetyLayer>(path, config.safety);
}

}  // namespace

CellController::CellController(const TaskFunction& task, const CommGraph& graph, const LoadTransportPath& path,
                               const CellControllerConfig& config, const std::vector<AgentMessage>& initial,
                               const std::vector<Vector>& q_posture, const std::vector<Vector>& posture_weight)
    : graph_(graph),
      config_(config),
      safety_(MakeGovernor(path, config)),
      bus_(graph, config.bus, initial),
      gate_(config.start) {
  const int n = task.num_workers();
  if (graph.num_nodes() != n || static_cast<int>(initial.size()) != n || static_cast<int>(q_posture.size()) != n ||
      static_cast<int>(posture_weight.size()) != n) {
    throw std::invalid_argument("CellController: graph, initial states and postures must have " +
                                std::to_string(n) + " entries");
  }
  if (config.leader < 0 || config.leader >= n) {
    throw std::invalid_argument("CellController: leader index " + std::to_string(config.leader) + " out of range");
  }
  if (path.dim() != task.dim()) {
    throw std::invalid_argument("CellController: path dimension " + std::to_string(path.dim()) +
                                " != task dimension " + std::to_string(task.dim()));
  }
  agents_.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    agents_.emplace_back(i, task, config.gains, initial[static_cast<size_t>(i)], q_posture[static_cast<size_t>(i)],
                         posture_weight[static_cast<size_t>(i)]);
  }
  info_.resize(static_cast<size_t>(n));
  damping_on_.assign(static_cast<size_t>(n), false);
  stop_ramps_.resize(static_cast<size_t>(n));
  zeta_d_.setZero(task.dim());
  zeta_dot_d_.setZero(task.dim());
  residuals_.assign(static_cast<size_t>(n), 0.0);
  if (!gate_.open()) safety_->HoldTask();
}

void CellController::Step(long tick, double t, double dt, const std::vector<AgentSensors>& sensors,
                          const std::vector<OperatorEstimate>& persons, std::vector<Vector>* y, EventSink* events) {
  // The leader: safety governor -> sigma_r -> zeta_d, zeta_dot_d.
  safety_->Step(t, persons, dt, events);
  const double k_sigma = config_.gains.observer.k_sigma;
  zeta_d_ = safety_->sigma_r_dot() + k_sigma * safety_->sigma_r();
  zeta_dot_d_ = safety_->sigma_r_ddot() + k_sigma * safety_->sigma_r_dot();

  y->resize(agents_.size());
  for (size_t i = 0; i < agents_.size(); ++i) {
    WorkerAgent& agent = agents_[i];
    const int ii = static_cast<int>(i);
    // What the agent used this tick goes out on the bus.
    bus_.Publish(tick, ii, agent.state());
    inbox_view_.clear();
    for (size_t k = 0; k < graph_.neighbours(ii).size(); ++k) inbox_view_.push_back(&bus_.Inbox(ii, static_cast<int>(k)));
    ReferenceSignal ref;
    if (ii == config_.leader) ref = ReferenceSignal{&zeta_d_, &zeta_dot_d_};
    agent.Step(sensors[i], inbox_view_, ref, dt, &(*y)[i], &info_[i]);
    // The safety channel's stop overrides the agent's command (its own
    // estimator and observer run on, so that it resumes from a state that
    // followed the cell).
    const StopCommand& stop = safety_->stop();
    if (stop.active) stop_ramps_[i].Command(stop, t, dt, sensors[i].q_dot, &(*y)[i]);
    // Until the gate opens the robots hold still (they start at rest).
    if (!gate_.open()) (*y)[i] = -sensors[i].q_dot / dt;
    residuals_[i] = info_[i].residual;

    const bool damped = info_[i].local.mu > 0.0;
    if (damped != damping_on_[i] && events) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), "worker %d: sigma_min(J) = %.4f, mu = %.4f", ii + 1, info_[i].local.sigma_min,
                    info_[i].local.mu);
      events->Emit(t, damped ? EventKind::kDampingOn : EventKind::kDampingOff, buf);
    }
    damping_on_[i] = damped;
  }
  bus_.Deliver(tick, t, events);

  const bool timed_out = gate_.timed_out();
  if (gate_.Update(t, dt, residuals_)) {
    safety_->StartTask(gate_.opened_at());
    if (events) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), "the agents agree (every residual <= %.1e m): the robots move, the task's clock starts",
                    config_.start.tolerance);
      events->Emit(gate_.opened_at(), EventKind::kTaskStart, buf);
    }
  } else if (gate_.timed_out() && !timed_out && events) {
    char buf[200];
    std::snprintf(buf, sizeof(buf), "the agents still disagree after %.1f s (worst residual %.3e m > %.1e m): the robots stay held",
                  config_.start.timeout, gate_.worst_residual(), config_.start.tolerance);
    events->Emit(t, EventKind::kStartHeld, buf);
  }
}

double CellController::ObserverError(const Vector& x) const {
  double sq = 0.0;
  for (const auto& a : agents_) sq += (x - a.state().xh).squaredNorm();
  return std::sqrt(sq);
}

}  // namespace safecell::control
