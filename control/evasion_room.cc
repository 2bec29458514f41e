#include "control/evasion_room.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace safecell::control {
namespace {

// The stretches of s over which the load does not move in plan: the dwells
// and the moves between waypoints with the same plan pose.
std::vector<std::pair<double, double>> StillStretches(const LoadTransportPath& path) {
  std::vector<std::pair<double, double>> out;
  const auto& wp = path.waypoints();
  for (size_t k = 0; k < wp.size(); ++k) {
    const double arrive = path.ArrivalS(static_cast<int>(k));
    out.push_back({arrive, arrive + wp[k].dwell});
    if (k == 0) continue;
    const double leave = path.ArrivalS(static_cast<int>(k) - 1) + wp[k - 1].dwell;
    const bool moves = (wp[k].p_WL.head<2>() - wp[k - 1].p_WL.head<2>()).norm() > 1e-9 ||
                       std::abs(wp[k].yaw - wp[k - 1].yaw) > 1e-12;
    if (!moves) out.push_back({leave, arrive});
  }
  return out;
}

}  // namespace

EvasionRoom::EvasionRoom(const LoadTransportPath& path, double max_offset, double slope)
    : max_offset_(max_offset), slope_(max_offset > 0.0 ? slope / max_offset : 0.0) {
  if (!(max_offset >= 0.0) || !(slope >= 0.0)) {
    throw std::invalid_argument("EvasionRoom: max_offset and slope must be >= 0");
  }
  const int n = static_cast<int>(std::ceil(path.final_s() / step_)) + 1;
  const auto still = StillStretches(path);
  w_.assign(static_cast<size_t>(n), max_offset > 0.0 ? 1.0 : 0.0);
  for (int k = 0; k < n; ++k) {
    const double s = k * step_;
    for (const auto& [a, b] : still) {
      if (a <= s + step_ && s - step_ <= b) w_[static_cast<size_t>(k)] = 0.0;
    }
  }
  // The slope limit, both ways (it only ever lowers a sample).
  const double dw = slope_ * step_;
  for (int k = 1; k < n; ++k) w_[k] = std::min(w_[k], w_[k - 1] + dw);
  for (int k = n - 2; k >= 0; --k) w_[k] = std::min(w_[k], w_[k + 1] + dw);
}

double EvasionRoom::W(double s) const {
  if (w_.empty()) return 0.0;
  if (w_.size() == 1) return w_[0];
  const double x = std::clamp(s / step_, 0.0, static_cast<double>(w_.size() - 1));
  const size_t k = std::min(static_cast<size_t>(x), w_.size() - 2);
  const double f = x - static_cast<double>(k);
  return w_[k] + f * (w_[k + 1] - w_[k]);
}

double EvasionRoom::dW(double s) const {
  if (w_.size() < 2) return 0.0;
  const double x = std::clamp(s / step_, 0.0, static_cast<double>(w_.size() - 1));
  size_t k = static_cast<size_t>(x);
  if (k > 0 && static_cast<double>(k) == x) --k;  // the left slope at a sample
  k = std::min(k, w_.size() - 2);
  return (w_[k + 1] - w_[k]) / step_;
}

}  // namespace safecell::control
