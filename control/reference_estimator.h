#pragma once
// The finite-time reference estimator (7)-(9) of one worker: (z_i, w_i)
// estimate (zeta_d, zeta_dot_d), zeta_d = sigma_dot_d + k_sigma sigma_d.
//   z' = w,  w' = u,  u = k1 sign(alpha_dot + k2 sig(alpha)^0.5)
//   alpha     = sum_{j in N_i} (z_j - z_i) + b_i (zeta_d - z_i)
//   alpha_dot = sum_{j in N_i} (w_j - w_i) + b_i (zeta_dot_d - w_i)

#include <vector>

#include "control/types.h"

namespace safecell::control {

struct EstimatorGains {
  double k1 = 200.0;
  double k2 = 10.0;
};

// The leader's knowledge of the reference (b_i = 1); followers pass nullptr.
struct ReferenceSignal {
  const Vector* zeta_d = nullptr;
  const Vector* zeta_dot_d = nullptr;
};

// u_i from the agent's own (z, w), its neighbours' (z_j, w_j) and, for the
// leader, the reference. Writes alpha_i to *alpha (for diagnostics).
void CalcEstimatorInput(const EstimatorGains& gains, const Vector& z, const Vector& w,
                        const std::vector<const Vector*>& z_neighbours, const std::vector<const Vector*>& w_neighbours,
                        const ReferenceSignal& reference, Vector* alpha, Vector* u);

}  // namespace safecell::control
