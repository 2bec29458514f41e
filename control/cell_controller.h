#pragma once
// One control tick of the whole cell, decentralized: the leader's safety
// layer makes sigma_r from the path and the operator estimate; every worker
// agent then runs on its own sensors and its inbox; the bus carries the
// messages to the next tick. Nothing here reads another agent's state
// except through the bus.

#include <memory>
#include <vector>

#include "control/event_sink.h"
#include "control/formation_envelope.h"
#include "control/graph.h"
#include "control/load_transport_path.h"
#include "control/message_bus.h"
#include "control/reference_path.h"
#include "control/protective_layer.h"
#include "control/safety_governor.h"
#include "control/safe_stop.h"
#include "control/safety_layer.h"
#include "control/shield.h"
#include "control/start_gate.h"
#include "control/task_function.h"
#include "control/worker_agent.h"

namespace safecell::control {

struct CellControllerConfig {
  WorkerGains gains;
  BusParams bus;
  int leader = 0;  // 0-based worker index
  SafetyLayerParams safety;
  SafetyMethod method = SafetyMethod::kPaper;
  JointRateUse joint_rate_use;  // the shield's catch-up: what the joints allow (sim/catch_up_limits.h)
  FormationEnvelope envelope;  // the protective layer's and the shield's declared extent of the formation
  CellObstacles obstacles;     // ... and the cell's static obstacles (the protective layer's barriers)
  StartHoldParams start;       // the robots hold until the agents agree (control/start_gate.h)
};

// An agent's state at t0 from its prior estimate xh0 of the cell (Np):
// z = k_sigma J_sigma xh0 (zeta of a cell at rest there), w = 0.
AgentMessage MakeInitialAgentState(const TaskFunction& task, const Vector& xh0, double k_sigma);

class CellController {
 public:
  // initial[i], q_posture[i], posture_weight[i] for each worker i.
  CellController(const TaskFunction& task, const CommGraph& graph, const LoadTransportPath& path,
                 const CellControllerConfig& config, const std::vector<AgentMessage>& initial,
                 const std::vector<Vector>& q_posture, const std::vector<Vector>& posture_weight);

  // Tick `tick` at time t: y[i] receives worker i's joint acceleration.
  // `persons`: one estimate per tracked person.
  void Step(long tick, double t, double dt, const std::vector<AgentSensors>& sensors,
            const std::vector<OperatorEstimate>& persons, std::vector<Vector>* y, EventSink* events);

  int num_workers() const { return static_cast<int>(agents_.size()); }
  const SafetyGovernor& safety() const { return *safety_; }
  const StartGate& start_gate() const { return gate_; }
  const WorkerAgent& agent(int i) const { return agents_[static_cast<size_t>(i)]; }
  const AgentStepInfo& step_info(int i) const { return info_[static_cast<size_t>(i)]; }
  const MessageBus& bus() const { return bus_; }
  const Vector& zeta_d() const { return zeta_d_; }
  const Vector& zeta_dot_d() const { return zeta_dot_d_; }

  // ||x_tilde*||: all agents' observer errors against the true x, stacked.
  double ObserverError(const Vector& x) const;

 private:
  const CommGraph& graph_;
  CellControllerConfig config_;
  std::unique_ptr<SafetyGovernor> safety_;
  std::vector<WorkerAgent> agents_;
  MessageBus bus_;
  std::vector<AgentStepInfo> info_;
  std::vector<bool> damping_on_;
  std::vector<SafeStopRamp> stop_ramps_;  // each worker's side of the safety channel's stop
  StartGate gate_;
  std::vector<double> residuals_;
  Vector zeta_d_, zeta_dot_d_;
  std::vector<const AgentMessage*> inbox_view_;
};

}  // namespace safecell::control
