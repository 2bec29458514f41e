#pragma once
// The operator as an articulated body driven by the scripted path: a
// procedural walking gait (phase from the speed, speed-dependent step
// length, hip/knee by two-link IK to foot targets that never go below the
// floor, arm swing, torso bob and sway, heading along the walk), standing,
// and scheduled reaching gestures. The chest point's position, velocity and
// acceleration come from one model written in second-order jets, so they
// are exact derivatives of each other.

#include <array>
#include <vector>

#include "twin/human_body.h"
#include "twin/operator_script.h"

namespace safecell::twin {

struct ReachGesture {
  double t_start = 0.0;   // s
  double duration = 2.0;  // s, including 0.5 s to reach out and 0.5 s back
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // world point the right hand reaches for
};

struct HumanGaitParams {
  double walk_ratio = 0.39;     // m s: step length / cadence (steps/s), Sekiya & Nagasaki 1998 (0.0065 m min)
  double duty_factor = 0.6;     // fraction of a stride a foot is on the floor
  double bob = 0.015;           // m, vertical chest oscillation at full speed (twice per stride)
  double drop = 0.02;           // m, pelvis lowering at full speed
  double sway = 0.01;           // m, lateral chest oscillation at full speed (once per stride)
  double arm_swing = 0.35;      // rad, shoulder swing amplitude at full speed
  double foot_lift = 0.07;      // m, swing-foot clearance at full speed
  double speed_scale = 0.6;     // m/s: amplitudes scale with v / (v + speed_scale)
};

using HumanPose = std::array<Eigen::Isometry3d, kNumHumanParts>;  // X_W_part

class HumanAvatar {
 public:
  HumanAvatar(const OperatorScriptConfig& script, double stature, std::vector<ReachGesture> gestures = {},
              const HumanGaitParams& gait = {});

  const HumanBodyDims& dims() const { return dims_; }
  const OperatorScript& script() const { return script_; }

  // The chest point (the operator's position for the rest of the system).
  OperatorState Chest(double t) const;
  HumanPose Pose(double t) const;
  // Both at once (one evaluation of the gait).
  void Sample(double t, OperatorState* chest, HumanPose* pose) const;
  // Gait phase in strides at t (grows with distance walked).
  double Phase(double t) const;
  double StepLength(double speed) const;

 private:
  double PhaseRate(double speed) const;  // strides per second
  struct Body;                           // pelvis pose and gait state at t
  Body BodyAt(double t) const;
  OperatorState ChestOf(double t, const Body& b) const;
  HumanPose PoseOf(double t, const Body& b) const;

  OperatorScript script_;
  HumanBodyDims dims_;
  std::vector<ReachGesture> gestures_;
  HumanGaitParams gait_;
  double phase_dt_ = 0.01;
  std::vector<double> phase_table_;  // phase at k * phase_dt_
};

}  // namespace safecell::twin
