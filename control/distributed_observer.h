#pragma once
// The distributed observer (10)-(11) of worker i: xh_i in R^{Np} estimates
// the whole cell state x.
//   xh_i' = k_o ( sum_{j in N_i} (xh_j - xh_i) + Pi_i (x - xh_i) ) + uh_i
//   uh_i  = J_sigma^-1 ( z_i - k_sigma J_sigma xh_i ) = J_sigma^-1 z_i - k_sigma xh_i
// Pi_i selects block i: worker i measures only its own pose x_i.

#include <vector>

#include "control/task_function.h"
#include "control/types.h"

namespace safecell::control {

struct ObserverGains {
  double k_o = 20.0;
  double k_sigma = 10.0;
};

// xh_i' given the agent's estimate, its own measured pose x_i, its z_i and
// its neighbours' estimates. `scratch` is any Np vector (avoids allocation).
void CalcObserverRate(const TaskFunction& task, const ObserverGains& gains, int i, const Vector& xh,
                      const Vector6& x_i, const Vector& z, const std::vector<const Vector*>& xh_neighbours,
                      Vector* scratch, Vector* xh_dot);

}  // namespace safecell::control
