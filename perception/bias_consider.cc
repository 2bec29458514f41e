#include "perception/bias_consider.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace safecell::perception {

void BiasConsider::Reset() {
  started_ = false;
  D_.setZero();
  D0_.setZero();
  for (auto& d : D_eb_) d.setZero();
  L_prev_.setZero();
}

void BiasConsider::Update(const Matrix9& F, const Matrix93& K, const Eigen::Matrix3d& B, double travel_m) {
  const Eigen::LLT<Eigen::Matrix3d> llt(B);
  const bool factored = llt.info() == Eigen::Success;
  const Eigen::Matrix3d L = factored ? Eigen::Matrix3d(llt.matrixL()) : Eigen::Matrix3d::Zero();
  const std::array<double, 2> share = {correlation_.slow_share, 1.0 - correlation_.slow_share};
  const std::array<double, 2> length = {correlation_.slow_length_m, correlation_.fast_length_m};
  // Predict: the error carried by the filter's transition; each bias
  // component kept with its correlation, rescaled to the new B.
  D_ = F * D_ * F.transpose();
  D0_ = F * D0_ * F.transpose();
  // T = L L_prev^-1 (T^T = L_prev^-T L^T); without both factors the old bias is taken as gone.
  const bool carry = started_ && factored && L_prev_.diagonal().minCoeff() > 0.0;
  Eigen::Matrix3d T_t = Eigen::Matrix3d::Zero();
  if (carry) T_t = L_prev_.transpose().triangularView<Eigen::Upper>().solve(L.transpose());
  for (size_t c = 0; c < D_eb_.size(); ++c) {
    const double rho = carry && length[c] > 0.0 ? std::exp(-travel_m / length[c]) : 0.0;
    D_eb_[c] = rho * F * D_eb_[c] * T_t;
  }
  // Update: e <- A e + K b (+ K v, the noise, which the filter's P holds).
  Matrix9 A = Matrix9::Identity();
  A.leftCols<3>() -= K;
  Matrix9 D = A * D_ * A.transpose() + K * B * K.transpose();
  for (size_t c = 0; c < D_eb_.size(); ++c) {
    const Matrix9 cross = A * D_eb_[c] * K.transpose();
    D += cross + cross.transpose();
    D_eb_[c] = A * D_eb_[c] + share[c] * K * B;
  }
  D_ = 0.5 * (D + D.transpose());
  D0_ = A * D0_ * A.transpose() + K * B * K.transpose();
  D0_ = 0.5 * (D0_ + D0_.transpose());
  L_prev_ = L;
  started_ = true;
}

Eigen::Matrix3d BiasConsider::PositionExcess(const Eigen::Matrix<double, 3, 9>& G) const {
  if (!started_) return Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d p = G * (D_ - D0_) * G.transpose();
  return 0.5 * (p + p.transpose());
}

}  // namespace safecell::perception
