#include "sim/plant_stage.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/format.h"

namespace safecell::sim {

namespace {
constexpr double kFree = std::numeric_limits<double>::infinity();
}  // namespace

void PlantStage::Run(double t_next, const std::vector<Eigen::VectorXd>& y, std::vector<RobotState>* robots,
                     control::EventSink* events) {
  const double dt = model_.dt;
  const auto& joints = model_.robot->joints();
  for (size_t i = 0; i < robots->size(); ++i) {
    RobotState& r = (*robots)[i];
    r.q_dot += dt * y[i];
    for (size_t j = 0; j < joints.size(); ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      const twin::JointInfo& info = joints[j];
      // Velocity limit.
      const bool v_hit = std::abs(r.q_dot(jj)) > info.velocity;
      if (v_hit) r.q_dot(jj) = std::copysign(info.velocity, r.q_dot(jj));
      if (v_hit && t_next - r.last_velocity_limit[j] > kRearm_s) {
        ++limit_hits_;
        if (events) {
          events->Emit(t_next, control::EventKind::kVelocityLimit, Fmt("worker %zu joint %s at %.4f %s", i + 1, info.name.c_str(),
                                                     r.q_dot(jj), info.prismatic ? "m/s" : "rad/s"));
        }
      }
      if (v_hit) r.last_velocity_limit[j] = t_next;
      joint_speed_share_max_ = std::max(joint_speed_share_max_, std::abs(r.q_dot(jj)) / info.velocity);
      // Position limit: stop at the limit.
      double q_new = r.q(jj) + dt * r.q_dot(jj);
      const bool p_hit = q_new < info.lower || q_new > info.upper;
      if (p_hit) {
        q_new = std::clamp(q_new, info.lower, info.upper);
        r.q_dot(jj) = 0.0;
      }
      if (p_hit && t_next - r.last_position_limit[j] > kRearm_s) {
        ++limit_hits_;
        if (events) {
          events->Emit(t_next, control::EventKind::kPositionLimit,
                       Fmt("worker %zu joint %s at %.4f %s", i + 1, info.name.c_str(), q_new, info.prismatic ? "m" : "rad"));
        }
      }
      if (p_hit) r.last_position_limit[j] = t_next;
      if (r.pinned_since.size() != joints.size()) r.pinned_since.assign(joints.size(), kFree);
      if (!p_hit) r.pinned_since[j] = kFree;
      else if (r.pinned_since[j] == kFree) r.pinned_since[j] = t_next;
      r.q(jj) = q_new;
    }
  }
}

}  // namespace safecell::sim
