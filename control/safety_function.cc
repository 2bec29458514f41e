#include "control/safety_function.h"

#include <cmath>

namespace safecell::control {

double SafetyWeightA2(const SafetyFunctionParams& p, double d, double d_dot) {
  return p.k_a2 * (1.0 + std::exp(-p.g1 * d - p.g2 * d_dot));
}

double SafetyWeightA1(const SafetyFunctionParams& p, double d) { return p.k_a1 * std::exp(-p.g3 * d); }

double SafetyFunction(const SafetyFunctionParams& p, double d, double d_dot, double d_ddot) {
  return SafetyWeightA2(p, d, d_dot) * d_ddot + SafetyWeightA1(p, d) * d_dot + p.a0 * d;
}

}  // namespace safecell::control
