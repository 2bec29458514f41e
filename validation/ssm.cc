#include "validation/ssm.h"

#include <algorithm>

namespace safecell::validation {

SsmTerms ProtectiveSeparation(const SsmParams& p, double v_h_measured, double v_r_toward, double z_d) {
  HumanApproach h;
  h.v_body = std::max(p.human_speed, v_h_measured);
  return ProtectiveSeparation(p, h, v_r_toward, z_d);
}

SsmTerms ProtectiveSeparation(const SsmParams& p, const HumanApproach& h, double v_r_toward, double z_d) {
  SsmTerms s;
  s.v_h = h.v_body;
  s.v_r = std::max(0.0, v_r_toward);
  s.T_s = s.v_r / p.robot_deceleration;
  s.S_h = control::Closing(h, p.reaction_time + s.T_s);
  s.S_r = s.v_r * p.reaction_time;
  s.S_s = s.v_r * s.v_r / (2.0 * p.robot_deceleration);
  s.C = p.intrusion;
  s.Z_d = z_d;
  s.Z_r = p.robot_uncertainty;
  s.S_p = s.S_h + s.S_r + s.S_s + s.C + s.Z_d + s.Z_r;
  return s;
}

}  // namespace safecell::validation
