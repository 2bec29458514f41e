#pragma once
// The operator's scripted motion: the chest walks between points of the
// floor (base stations and other waypoints) at given speeds, with pauses.
// Each walk accelerates from rest over `ramp_time` with a smoothstep speed
// profile (continuous acceleration), cruises, and decelerates the same way:
// position, velocity and acceleration are analytic at every t.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace safecell::twin {

struct OperatorAction {
  enum class Kind { kWalk, kPause };
  Kind kind = Kind::kPause;
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  // walk: destination (x, y), m
  double speed = 1.0;                                // walk: cruise speed, m/s (> 0)
  double duration = 0.0;                             // pause: s (>= 0)
  std::string label;                                 // for logs ("walk to bs2")
};

struct OperatorScriptConfig {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  double chest_height = 1.30;  // m above the floor
  double ramp_time = 0.8;      // s to reach cruise speed from rest
  std::vector<OperatorAction> actions;
};

struct OperatorState {
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();  // chest position
  Eigen::Vector3d v_WC = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_WC = Eigen::Vector3d::Zero();
  Eigen::Vector3d j_WC = Eigen::Vector3d::Zero();  // jerk, m/s^3
  Eigen::Vector2d heading = Eigen::Vector2d::UnitX();  // unit direction of the current or last walk
  // The way the body faces (rad about z): the heading, except that she turns
  // towards a new walk's direction while she sets off (over its ramp, a
  // smoothstep), instead of spinning in one tick.
  double facing_yaw = 0.0;
  int action = -1;  // index of the action in progress, -1 before/after all
};

class OperatorScript {
 public:
  // Throws std::invalid_argument for a non-positive speed or ramp time, or
  // a negative pause.
  explicit OperatorScript(const OperatorScriptConfig& config);

  OperatorState At(double t) const;
  double end_time() const { return legs_.empty() ? 0.0 : legs_.back().t1; }
  // Whether t is within the script's time (a script of no time: always; a
  // random walk's ends when she reaches its exit).
  bool Within(double t) const { return !(end_time() > 0.0) || t <= end_time(); }

  struct Leg {
    double t0 = 0.0, t1 = 0.0;
    Eigen::Vector2d from, to;
    double length = 0.0, speed = 0.0, ramp = 0.0;  // walk only (length > 0)
    int action = -1;
  };
  const std::vector<Leg>& legs() const { return legs_; }

 private:
  OperatorScriptConfig config_;
  std::vector<Leg> legs_;
  Eigen::Vector2d initial_heading_ = Eigen::Vector2d::UnitX();  // towards the first walk
};

}  // namespace safecell::twin
