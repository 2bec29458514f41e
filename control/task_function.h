#pragma once
// The absolute/relative task function (3)-(6): sigma = J_sigma x with
//   sigma_1 = (1/N) sum_i x_i                         (centroid pose, p rows)
//   sigma_2 = [x_N - x_{N-1}; ...; x_2 - x_1]         (formation, (N-1)p rows)
// J_sigma = S (x) I_p is square and invertible for N >= 2. It is inverted
// once (dense, for reference and checks); the hot path applies J_sigma and
// its inverse in O(Np) through their structure (prefix sums), which keeps a
// worker's cost linear in N.

#include "control/types.h"

namespace safecell::control {

class TaskFunction {
 public:
  // Throws std::invalid_argument for num_workers < 2 or pose_dim < 1.
  TaskFunction(int num_workers, int pose_dim = kPoseDim);

  int num_workers() const { return n_; }
  int pose_dim() const { return p_; }
  int dim() const { return n_ * p_; }

  const Matrix& J_sigma() const { return J_; }          // (Np x Np)
  const Matrix& J_sigma_inverse() const { return J_inv_; }  // (Np x Np), computed once

  // sigma = J_sigma x.
  void Apply(const Vector& x, Vector* sigma) const;
  // x = J_sigma^-1 sigma.
  void ApplyInverse(const Vector& sigma, Vector* x) const;
  // Block i (p entries) of J_sigma^-1 sigma, i.e. Gamma_i J_sigma^-1 sigma.
  void ApplyInverseBlock(const Vector& sigma, int i, Vector6* x_i) const;

 private:
  int n_;
  int p_;
  Matrix J_;
  Matrix J_inv_;
};

}  // namespace safecell::control
