#pragma once
// The leader's model of how the formation moves along its path: the load
// frame's plan pose at path parameter s (plus a plan offset), and a bound on
// how fast any point of the declared envelope moves per unit path rate over
// a stretch of the path. Shared by the protective layer and the shield.

#include <vector>

#include "control/formation_envelope.h"
#include "control/load_transport_path.h"

namespace safecell::control {

class FormationMotion {
 public:
  FormationMotion(const LoadTransportPath& path, FormationEnvelope envelope);

  const LoadTransportPath& path() const { return path_; }
  const FormationEnvelope& envelope() const { return envelope_; }
  // The formation's pose at path parameter s with plan offset dp.
  FormationPose PoseAt(double s, const Vector2& dp) const;
  // lambda: the largest envelope speed per unit rate over path parameters
  // [s0, s1] (m per unit s), from a table every `table_step` of s.
  double SpeedBound(double s0, double s1) const;

 private:
  const LoadTransportPath& path_;
  FormationEnvelope envelope_;
  std::vector<double> speed_table_;  // SpeedPerRate at s = k * table_step_
  double table_step_ = 0.02;
};

}  // namespace safecell::control
