#include "control/worker_agent.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace safecell::control {

WorkerAgent::WorkerAgent(int index, const TaskFunction& task, const WorkerGains& gains, AgentMessage initial,
                         Vector q_posture, Vector posture_weight)
    : index_(index),
      task_(task),
      gains_(gains),
      state_(std::move(initial)),
      q_posture_(std::move(q_posture)),
      posture_weight_(std::move(posture_weight)) {
  if (task.pose_dim() != kPoseDim) {
    throw std::invalid_argument("WorkerAgent: poses must have 6 entries, task has " + std::to_string(task.pose_dim()));
  }
  const int m = task.dim();
  alpha_.setZero(m);
  u_.setZero(m);
  xh_dot_.setZero(m);
  scratch_.setZero(m);
}

void WorkerAgent::Step(const AgentSensors& sensors, const std::vector<const AgentMessage*>& neighbours,
                       const ReferenceSignal& reference, double dt, Vector* y, AgentStepInfo* info) {
  const int p = task_.pose_dim();
  zn_.clear();
  wn_.clear();
  xhn_.clear();
  for (const AgentMessage* msg : neighbours) {
    zn_.push_back(&msg->z);
    wn_.push_back(&msg->w);
    xhn_.push_back(&msg->xh);
  }

  // Layer 0: reference estimation (7)-(9).
  CalcEstimatorInput(gains_.estimator, state_.z, state_.w, zn_, wn_, reference, &alpha_, &u_);

  // Layer 1: distributed observer (10)-(11).
  CalcObserverRate(task_, gains_.observer, index_, state_.xh, sensors.x, state_.z, xhn_, &scratch_, &xh_dot_);
  // scratch_ holds J_sigma^-1 z: what is left of xh' is k_o times the innovation.
  const double k_sigma = gains_.observer.k_sigma;
  const double innovation = (xh_dot_ - (scratch_ - k_sigma * state_.xh)).lpNorm<Eigen::Infinity>() / gains_.observer.k_o;
  info->residual = std::max(innovation, alpha_.lpNorm<Eigen::Infinity>() / k_sigma);

  // Layer 2: local control (12)-(14). v_i = Gamma_i J^-1 z_i - k_sigma xh_{i,i}
  // and its derivative with w_i and xh_i'.
  Vector6 jinv_z, jinv_w;
  task_.ApplyInverseBlock(state_.z, index_, &jinv_z);
  task_.ApplyInverseBlock(state_.w, index_, &jinv_w);
  const Vector6 v = jinv_z - k_sigma * state_.xh.segment<6>(index_ * p);
  const Vector6 v_dot = jinv_w - k_sigma * xh_dot_.segment<6>(index_ * p);
  CalcLocalControl(gains_.local, sensors.J, sensors.Jdot_qdot, sensors.q, sensors.q_dot, v, v_dot, q_posture_,
                   posture_weight_, &local_ws_, y, &info->local);
  info->v = v;

  // Advance the agent's state: semi-implicit Euler for the double
  // integrator (7), explicit Euler for the observer.
  state_.w += dt * u_;
  state_.z += dt * state_.w;
  state_.xh += dt * xh_dot_;
}

}  // namespace safecell::control
