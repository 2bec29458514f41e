#pragma once
// The formation's declared extent, as the leader knows it: a few plan-view
// capsules fixed in the load frame (each robot's base, each arm from its
// base to its grasp, the load), built once from the scenario's start layout
// and the URDF's meshes (sim/formation_geometry.h). The leader poses them
// from its own reference (the load pose at s_r, plus the avoidance offset);
// it never looks at the robots' true state.

#include <string>
#include <vector>

#include "control/plan_geometry.h"
#include "control/types.h"

namespace safecell::control {

struct EnvelopePart {
  std::string name;                          // e.g. "wo1/base", "wo1/arm", "load"
  Vector2 a_L = Vector2::Zero(), b_L = Vector2::Zero();  // segment in the load frame's plan, m
  double radius = 0.0;                       // m
  double z_lo = 0.0, z_hi = 0.0;             // m
  bool z_relative = true;                    // heights above the load frame's origin (else world)
};

// The load frame's plan pose and its rates: position and yaw with their
// derivatives along the path (per unit s), plus the rate of the avoidance
// offset (m/s, added to the motion along the path).
struct FormationPose {
  Vector3 p_WL = Vector3::Zero();
  double yaw = 0.0;
  Vector2 dp_ds = Vector2::Zero();
  double dyaw_ds = 0.0;
};

// A person's plan disc: the estimated chest position, the body's radius
// inflated by the estimate's uncertainty, and the estimated velocity.
struct PersonDisc {
  Vector2 p = Vector2::Zero(), v = Vector2::Zero();
  double radius = 0.0;
};

// The signed plan distance D from the formation's envelope to a person's
// disc and its rates, following the witness point w of the binding part:
//   dD/ds = n . (p_L' + yaw' z x (w - p_L))   (path motion at fixed person)
//   dD/dt = -n . v_person                     (the person's motion)
// n is the unit normal from the person towards the formation.
struct EnvelopeProximity {
  double distance = 0.0;
  int part = -1;
  Vector2 normal = Vector2::UnitX();
  Vector2 witness = Vector2::Zero();
  double dD_ds = 0.0;
  double dD_dt_person = 0.0;
};

class FormationEnvelope {
 public:
  FormationEnvelope() = default;
  explicit FormationEnvelope(std::vector<EnvelopePart> parts);

  bool empty() const { return parts_.empty(); }
  const std::vector<EnvelopePart>& parts() const { return parts_; }
  // Largest plan distance of any envelope surface point from the load origin.
  double plan_radius() const { return plan_radius_; }

  // The parts in the world plan at `pose`.
  void Pose(const FormationPose& pose, std::vector<PlanCapsule>* out) const;
  EnvelopeProximity Proximity(const FormationPose& pose, const PersonDisc& person) const;
  // The speed bound of any envelope point per unit path rate at `pose`:
  // |p_L'| + |yaw'| plan_radius (m per unit s).
  double SpeedPerRate(const FormationPose& pose) const;

 private:
  std::vector<EnvelopePart> parts_;
  double plan_radius_ = 0.0;
  mutable std::vector<PlanCapsule> posed_;  // scratch
};

}  // namespace safecell::control
