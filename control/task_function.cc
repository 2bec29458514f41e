#include "control/task_function.h"

#include <Eigen/LU>
#include <stdexcept>
#include <string>

namespace safecell::control {

TaskFunction::TaskFunction(int num_workers, int pose_dim) : n_(num_workers), p_(pose_dim) {
  if (n_ < 2) throw std::invalid_argument("TaskFunction: need N >= 2 workers, got " + std::to_string(n_));
  if (p_ < 1 || p_ > kPoseDim) {
    throw std::invalid_argument("TaskFunction: need 1 <= pose_dim <= 6, got " + std::to_string(p_));
  }
  const int m = n_ * p_;
  J_ = Matrix::Zero(m, m);
  const Matrix I = Matrix::Identity(p_, p_);
  for (int i = 0; i < n_; ++i) J_.block(0, i * p_, p_, p_) = I / n_;
  // Row block r (1-based, r = 1..N-1) of sigma_2 is x_{N-r+1} - x_{N-r}.
  for (int r = 1; r < n_; ++r) {
    const int hi = n_ - r;  // 0-based index of x_{N-r+1}
    J_.block(r * p_, hi * p_, p_, p_) = I;
    J_.block(r * p_, (hi - 1) * p_, p_, p_) = -I;
  }
  J_inv_ = J_.partialPivLu().inverse();
}

void TaskFunction::Apply(const Vector& x, Vector* sigma) const {
  sigma->resize(dim());
  auto s1 = sigma->head(p_);
  s1.setZero();
  for (int i = 0; i < n_; ++i) s1 += x.segment(i * p_, p_);
  s1 /= n_;
  for (int r = 1; r < n_; ++r) {
    const int hi = n_ - r;
    sigma->segment(r * p_, p_) = x.segment(hi * p_, p_) - x.segment((hi - 1) * p_, p_);
  }
}

// With delta_k = x_{k+1} - x_k (k = 1..N-1, stored in sigma row block N-k):
//   x_1 = sigma_1 - (1/N) sum_k (N-k) delta_k,   x_{k+1} = x_k + delta_k.
void TaskFunction::ApplyInverse(const Vector& sigma, Vector* x) const {
  x->resize(dim());
  Vector6 acc = Vector6::Zero();
  for (int k = 1; k < n_; ++k) acc.head(p_) += (n_ - k) * sigma.segment((n_ - k) * p_, p_);
  x->head(p_) = sigma.head(p_) - acc.head(p_) / n_;
  for (int k = 1; k < n_; ++k) {
    x->segment(k * p_, p_) = x->segment((k - 1) * p_, p_) + sigma.segment((n_ - k) * p_, p_);
  }
}

void TaskFunction::ApplyInverseBlock(const Vector& sigma, int i, Vector6* x_i) const {
  // x_{i+1} (0-based i) = sigma_1 + sum_k ([k <= i] - (N-k)/N) delta_k.
  Vector6 out = Vector6::Zero();
  out.head(p_) = sigma.head(p_);
  for (int k = 1; k < n_; ++k) {
    const double c = (k <= i ? 1.0 : 0.0) - static_cast<double>(n_ - k) / n_;
    out.head(p_) += c * sigma.segment((n_ - k) * p_, p_);
  }
  *x_i = out;
}

}  // namespace safecell::control
