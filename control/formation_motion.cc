#include "control/formation_motion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace safecell::control {

FormationMotion::FormationMotion(const LoadTransportPath& path, FormationEnvelope envelope)
    : path_(path), envelope_(std::move(envelope)) {
  if (envelope_.empty()) throw std::invalid_argument("FormationMotion: the formation envelope has no parts");
  const int n = static_cast<int>(std::ceil(path.final_s() / table_step_)) + 1;
  speed_table_.resize(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    speed_table_[static_cast<size_t>(k)] = envelope_.SpeedPerRate(PoseAt(k * table_step_, Vector2::Zero()));
  }
}

FormationPose FormationMotion::PoseAt(double s, const Vector2& dp) const {
  const LoadTransportPath::LoadSample L = path_.LoadAt(s);
  FormationPose pose;
  pose.p_WL = L.p;
  pose.p_WL.head<2>() += dp;
  pose.yaw = L.yaw;
  pose.dp_ds = L.dp.head<2>();
  pose.dyaw_ds = L.dyaw;
  return pose;
}

double FormationMotion::SpeedBound(double s0, double s1) const {
  // The table's samples bracketing [s0, s1]; the envelope's speed is smooth
  // (quintic timing), so the samples one step beyond each end bound it.
  const int last = static_cast<int>(speed_table_.size()) - 1;
  const int k0 = std::clamp(static_cast<int>(std::floor(s0 / table_step_)) - 1, 0, last);
  const int k1 = std::clamp(static_cast<int>(std::ceil(s1 / table_step_)) + 1, 0, last);
  double lambda = 0.0;
  for (int k = k0; k <= k1; ++k) lambda = std::max(lambda, speed_table_[static_cast<size_t>(k)]);
  return lambda;
}

}  // namespace safecell::control
