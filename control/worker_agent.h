#pragma once
// One worker: the reference estimator (7)-(9), the distributed observer
// (10)-(11) and the local control (12)-(14). An agent reads only its own
// joint state and end-effector kinematics, its neighbours' messages and, if
// it is the leader, the reference. It owns all of its state (its "data");
// the task function and the gains are shared, read-only (the "model").

#include <vector>

#include "control/distributed_observer.h"
#include "control/local_control.h"
#include "control/message_bus.h"
#include "control/reference_estimator.h"
#include "control/task_function.h"

namespace safecell::control {

struct WorkerGains {
  EstimatorGains estimator;
  ObserverGains observer;
  LocalControlParams local;
};

// What worker i's own sensors and kinematics give it this tick.
struct AgentSensors {
  Vector6 x;           // x_i, its end-effector pose
  Matrix6X J;          // (6 x n_i) analytical Jacobian
  Vector6 Jdot_qdot;   // J_dot q_dot
  Vector q, q_dot;     // (n_i)
};

struct AgentStepInfo {
  LocalControlInfo local;
  Vector6 v = Vector6::Zero();  // task velocity command of this worker
  // How far the agent is from agreeing with its neighbours and its own
  // sensors (m): the larger of its observer's innovation (the consensus and
  // measurement terms of (10), inf-norm) and its reference estimator's
  // alpha (7) over k_sigma. Zero when every estimate agrees.
  double residual = 0.0;
};

class WorkerAgent {
 public:
  // `initial` is the agent's state at t0 (z, w of size Np, xh of size Np).
  WorkerAgent(int index, const TaskFunction& task, const WorkerGains& gains, AgentMessage initial,
              Vector q_posture, Vector posture_weight);

  int index() const { return index_; }
  const AgentMessage& state() const { return state_; }

  // Computes y_i from the tick's inputs, then advances (z, w, xh) by dt.
  // `neighbours` are the agent's inbox entries in graph order; `reference`
  // is non-empty for the leader only.
  void Step(const AgentSensors& sensors, const std::vector<const AgentMessage*>& neighbours,
            const ReferenceSignal& reference, double dt, Vector* y, AgentStepInfo* info);

 private:
  int index_;
  const TaskFunction& task_;
  WorkerGains gains_;
  AgentMessage state_;
  Vector q_posture_, posture_weight_;
  // Scratch buffers, sized once.
  Vector alpha_, u_, xh_dot_, scratch_;
  std::vector<const Vector*> zn_, wn_, xhn_;
  LocalControlWorkspace local_ws_;
};

}  // namespace safecell::control
