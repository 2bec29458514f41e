#include "control/distributed_observer.h"

namespace safecell::control {

void CalcObserverRate(const TaskFunction& task, const ObserverGains& gains, int i, const Vector& xh,
                      const Vector6& x_i, const Vector& z, const std::vector<const Vector*>& xh_neighbours,
                      Vector* scratch, Vector* xh_dot) {
  const int p = task.pose_dim();
  // Consensus with the neighbours plus the agent's own measurement.
  xh_dot->setZero(xh.size());
  for (const Vector* xh_j : xh_neighbours) *xh_dot += *xh_j - xh;
  xh_dot->segment(i * p, p) += x_i.head(p) - xh.segment(i * p, p);
  *xh_dot *= gains.k_o;
  // Feed-forward of the estimated task motion, uh_i.
  task.ApplyInverse(z, scratch);
  *xh_dot += *scratch - gains.k_sigma * xh;
}

}  // namespace safecell::control
