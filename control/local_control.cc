#include "control/local_control.h"

#include <algorithm>
#include <cmath>

namespace safecell::control {

double SmallestEigenvalueSpd(const Eigen::Matrix<double, 6, 6>& A, Eigen::LLT<Eigen::Matrix<double, 6, 6>>* llt,
                             Vector6* v) {
  llt->compute(A);
  if (llt->info() != Eigen::Success) return 0.0;
  double lambda = v->dot(A * (*v));
  for (int it = 0; it < 50; ++it) {
    Vector6 u = llt->solve(*v);
    const double norm = u.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return 0.0;
    *v = u / norm;
    const double next = v->dot(A * (*v));  // Rayleigh quotient, >= lambda_min
    const bool converged = std::abs(next - lambda) <= 1e-8 * std::abs(next);
    lambda = next;
    if (converged) break;
  }
  return lambda;
}

void CalcLocalControl(const LocalControlParams& params, const Matrix6X& J, const Vector6& Jdot_qdot,
                      const Vector& q, const Vector& q_dot, const Vector6& v, const Vector6& v_dot,
                      const Vector& q_posture, const Vector& posture_weight, LocalControlWorkspace* ws, Vector* y,
                      LocalControlInfo* info) {
  // Smallest singular value of J from the smallest eigenvalue of J J^T, and
  // the damping factor (zero away from singularities, growing smoothly to
  // damping_max at sigma_min = 0).
  ws->JJt.noalias() = J * J.transpose();
  const double sigma_min = std::sqrt(std::max(SmallestEigenvalueSpd(ws->JJt, &ws->llt, &ws->v_min), 0.0));
  double mu = 0.0;
  if (sigma_min < params.damping_threshold) {
    const double r = sigma_min / params.damping_threshold;
    mu = params.damping_max * (1.0 - r * r);
    ws->JJt.diagonal().array() += mu * mu;
    ws->llt.compute(ws->JJt);
  }
  info->sigma_min = sigma_min;
  info->mu = mu;

  // J^+ a = J^T (J J^T + mu^2 I)^-1 a.
  auto pinv = [&](const Vector6& a, Vector* out) {
    ws->tmp6 = ws->llt.solve(a);
    out->noalias() = J.transpose() * ws->tmp6;
  };
  auto null_project = [&](Vector* a) {  // a <- (I - J^+ J) a
    ws->tmp6.noalias() = J * (*a);
    ws->tmp6 = ws->llt.solve(ws->tmp6);
    a->noalias() -= J.transpose() * ws->tmp6;
  };

  pinv(v, &ws->qd_sig);
  pinv(v_dot - Jdot_qdot, &ws->qdd_sig);
  if (params.null_space_gain > 0.0) {
    ws->xi = params.null_space_gain * posture_weight.cwiseProduct(q_posture - q);
    null_project(&ws->xi);
    ws->qd_sig += ws->xi;
    ws->tmp_n = -params.null_space_gain * q_dot;
    null_project(&ws->tmp_n);
    ws->qdd_sig += ws->tmp_n;
  }
  *y = ws->qdd_sig + params.lambda_sigma * (ws->qd_sig - q_dot);
}

}  // namespace safecell::control
