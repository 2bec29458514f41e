#pragma once
// The protective separation rule of the leader's protective layer, after
// ISO/TS 15066's speed and separation monitoring, in path terms. With the
// path rate s_dot (1 = nominal speed), a braking deceleration a_b of the path
// rate (1/s^2), the reaction time T_r (control, tracking and the estimate's
// age) and an upper bound lambda on how fast any envelope point moves per
// unit path rate over the braking (m), a person assumed to approach at v_h:
//   S_p(s_dot) = v_h (T_r + s_dot / a_b)            her travel until standstill
//              + lambda s_dot T_r                    the formation's, reacting
//              + lambda s_dot^2 / (2 a_b)            the formation's, braking
//              + C                                   intrusion distance
// The rule is D >= S_p(s_dot), D the plan distance between the formation's
// envelope and her disc (already inflated by the estimate's uncertainty).
// Guarantee: while it holds, braking at a_b brings the formation to a
// standstill before its envelope comes within C of her disc, if she moves no
// faster than v_h; under braking d(D - S_p)/dt >= lambda a_b T_r > 0, so the
// rule, once true, stays true until the standstill.

namespace safecell::control {

struct SeparationParams {
  double v_human = 1.6;      // m/s: ISO 13855's walking speed, the least speed ever assumed
  double t_reaction = 0.25;  // s: control + tracking lag; the estimate's age is added per person
  double brake_accel = 2.0;  // 1/s^2: path-rate deceleration the rule counts on
  double intrusion = 0.1;    // m: C
};

// S_p for the given person speed v_h, reaction time t_r, speed bound lambda.
double ProtectiveSeparation(const SeparationParams& p, double v_h, double t_r, double lambda, double s_dot);

// The largest s_dot >= 0 with S_p(s_dot) <= D; a negative number (the
// shortfall S_p(0) - D, negated) when even a standstill breaks the rule.
double AllowedRate(const SeparationParams& p, double v_h, double t_r, double lambda, double distance);

}  // namespace safecell::control
