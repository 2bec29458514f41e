#include "control/reference_estimator.h"

#include <cmath>

namespace safecell::control {
namespace {
inline double Sign(double v) { return (v > 0.0) - (v < 0.0); }
}  // namespace

void CalcEstimatorInput(const EstimatorGains& gains, const Vector& z, const Vector& w,
                        const std::vector<const Vector*>& z_neighbours, const std::vector<const Vector*>& w_neighbours,
                        const ReferenceSignal& reference, Vector* alpha, Vector* u) {
  const Eigen::Index m = z.size();
  alpha->setZero(m);
  Vector& a = *alpha;
  u->resize(m);
  // alpha and alpha_dot, component by component; alpha_dot lands in u first.
  u->setZero();
  for (size_t k = 0; k < z_neighbours.size(); ++k) {
    a += *z_neighbours[k] - z;
    *u += *w_neighbours[k] - w;
  }
  if (reference.zeta_d) {
    a += *reference.zeta_d - z;
    *u += *reference.zeta_dot_d - w;
  }
  for (Eigen::Index c = 0; c < m; ++c) {
    const double s = (*u)(c) + gains.k2 * Sign(a(c)) * std::sqrt(std::abs(a(c)));
    (*u)(c) = gains.k1 * Sign(s);
  }
}

}  // namespace safecell::control
