#include "control/load_transport_path.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace safecell::control {

LoadTransportPath::LoadTransportPath(const TaskFunction& task, std::vector<LoadWaypoint> waypoints,
                                     std::vector<GraspFrame> grasps)
    : task_(task), waypoints_(std::move(waypoints)), grasps_(std::move(grasps)) {
  if (waypoints_.size() < 2) throw std::invalid_argument("LoadTransportPath: need at least 2 waypoints");
  if (static_cast<int>(grasps_.size()) != task.num_workers()) {
    throw std::invalid_argument("LoadTransportPath: expected " + std::to_string(task.num_workers()) +
                                " grasp frames, got " + std::to_string(grasps_.size()));
  }
  double s = 0.0;
  for (size_t k = 0; k < waypoints_.size(); ++k) {
    const auto& w = waypoints_[k];
    if (k > 0) {
      if (!(w.move_duration > 0.0)) {
        throw std::invalid_argument("LoadTransportPath: waypoint " + std::to_string(k) +
                                    " needs move_duration > 0, got " + std::to_string(w.move_duration));
      }
      s += w.move_duration;
    }
    if (!(w.dwell >= 0.0)) {
      throw std::invalid_argument("LoadTransportPath: waypoint " + std::to_string(k) + " has a negative dwell");
    }
    arrival_s_.push_back(s);
    s += w.dwell;
  }
  final_s_ = s;
}

LoadTransportPath::LoadSample LoadTransportPath::LoadAt(double s) const {
  LoadSample out;
  s = std::clamp(s, 0.0, final_s_);
  // The move that contains s, if any: waypoint k is reached at arrival_s_[k],
  // and the move towards it starts move_duration earlier.
  for (size_t k = 1; k < waypoints_.size(); ++k) {
    const double s1 = arrival_s_[k];
    const double T = waypoints_[k].move_duration;
    const double s0 = s1 - T;
    if (s >= s0 && s < s1) {
      const auto& a = waypoints_[k - 1];
      const auto& b = waypoints_[k];
      const double tau = (s - s0) / T;
      const double tau2 = tau * tau, tau3 = tau2 * tau;
      const double u = tau3 * (10.0 - 15.0 * tau + 6.0 * tau2);
      const double du = 30.0 * tau2 * (1.0 - 2.0 * tau + tau2) / T;
      const double ddu = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * tau2) / (T * T);
      const Vector3 dp = b.p_WL - a.p_WL;
      const double dyaw = b.yaw - a.yaw;
      out.p = a.p_WL + u * dp;
      out.dp = du * dp;
      out.ddp = ddu * dp;
      out.yaw = a.yaw + u * dyaw;
      out.dyaw = du * dyaw;
      out.ddyaw = ddu * dyaw;
      return out;
    }
  }
  // Resting at the last waypoint reached.
  size_t k = 0;
  while (k + 1 < waypoints_.size() && s >= arrival_s_[k + 1]) ++k;
  out.p = waypoints_[k].p_WL;
  out.dp.setZero();
  out.ddp.setZero();
  out.yaw = waypoints_[k].yaw;
  return out;
}

double LoadTransportPath::DwellEnd(double s) const {
  for (size_t k = 0; k < waypoints_.size(); ++k) {
    const double end = arrival_s_[k] + waypoints_[k].dwell;
    if (s >= arrival_s_[k] && s < end) return end;
  }
  return s;
}

void LoadTransportPath::PosesAt(double s, Vector* x, Vector* dx, Vector* ddx) const {
  const LoadSample L = LoadAt(s);
  const int n = task_.num_workers();
  x->resize(6 * n);
  dx->resize(6 * n);
  ddx->resize(6 * n);
  const double c = std::cos(L.yaw), sn = std::sin(L.yaw);
  for (int i = 0; i < n; ++i) {
    const GraspFrame& g = grasps_[static_cast<size_t>(i)];
    // Rz(yaw) g, its first and second derivatives with respect to yaw.
    const Vector3 Rg(c * g.p_LG.x() - sn * g.p_LG.y(), sn * g.p_LG.x() + c * g.p_LG.y(), g.p_LG.z());
    const Vector3 dRg(-Rg.y(), Rg.x(), 0.0);
    const Vector3 ddRg(-Rg.x(), -Rg.y(), 0.0);
    x->segment<3>(6 * i) = L.p + Rg;
    x->segment<3>(6 * i + 3) = g.o_G + Vector3(L.yaw, 0.0, 0.0);
    dx->segment<3>(6 * i) = L.dp + L.dyaw * dRg;
    dx->segment<3>(6 * i + 3) = Vector3(L.dyaw, 0.0, 0.0);
    ddx->segment<3>(6 * i) = L.ddp + L.ddyaw * dRg + L.dyaw * L.dyaw * ddRg;
    ddx->segment<3>(6 * i + 3) = Vector3(L.ddyaw, 0.0, 0.0);
  }
}

void LoadTransportPath::SampleAt(double s, PathSample* out) const {
  PosesAt(s, &x_, &dx_, &ddx_);
  task_.Apply(x_, &out->sigma);
  task_.Apply(dx_, &out->dsigma);
  task_.Apply(ddx_, &out->ddsigma);
}

}  // namespace safecell::control
