#pragma once
// The local control (12)-(14) of worker i: second-order inverse kinematics
// of the velocity command v_i = Gamma_i J_sigma^-1 (z_i - k_sigma J_sigma xh_i).
//   qd_sig  = J^+ v + N xi                      (N = I - J^+ J)
//   qdd_sig = J^+ (v_dot - J_dot q_dot) - N lambda_n q_dot
//   y       = qdd_sig + lambda_sigma (qd_sig - q_dot)
// J^+ = J^T (J J^T + mu^2 I)^-1 is damped near singularities (mu > 0 when the
// smallest singular value of J drops below `damping_threshold`), and xi =
// k_n W (q_posture - q) is an optional posture task in the null space of J
// (not in the paper; k_n = 0 gives the paper's law exactly). The null-space
// terms do not act on the task: J N = 0 for the undamped inverse.

#include <Eigen/Cholesky>
#include <cmath>

#include "control/types.h"

namespace safecell::control {

struct LocalControlParams {
  double lambda_sigma = 10.0;       // 1/s
  double damping_threshold = 0.05;  // sigma_min of J below which mu > 0
  double damping_max = 0.05;        // mu at sigma_min = 0
  double null_space_gain = 0.0;     // k_n, 1/s
};

struct LocalControlWorkspace {
  Eigen::Matrix<double, 6, 6> JJt;
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt;
  // Warm start of the inverse iteration for the smallest eigenvector of J J^T.
  Vector6 v_min = Vector6::Constant(1.0 / std::sqrt(6.0));
  Vector xi, qd_sig, qdd_sig, tmp_n;
  Vector6 tmp6;
};

struct LocalControlInfo {
  double sigma_min = 0.0;  // smallest singular value of J
  double mu = 0.0;         // damping used (0: plain pseudo-inverse)
};

// Smallest eigenvalue of the SPD matrix A (6 x 6) by inverse iteration on
// its Cholesky factor, warm-started from *v (updated): converges in one or
// two iterations when A changes little between ticks. Returns 0 when A is
// not positive definite. `llt` receives the factorization of A.
double SmallestEigenvalueSpd(const Eigen::Matrix<double, 6, 6>& A, Eigen::LLT<Eigen::Matrix<double, 6, 6>>* llt,
                             Vector6* v);

// q_posture and posture_weight (W's diagonal) have the robot's joint count.
void CalcLocalControl(const LocalControlParams& params, const Matrix6X& J, const Vector6& Jdot_qdot,
                      const Vector& q, const Vector& q_dot, const Vector6& v, const Vector6& v_dot,
                      const Vector& q_posture, const Vector& posture_weight, LocalControlWorkspace* ws, Vector* y,
                      LocalControlInfo* info);

}  // namespace safecell::control
