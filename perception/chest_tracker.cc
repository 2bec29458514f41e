#include "perception/chest_tracker.h"

#include <Eigen/Cholesky>

namespace safecell::perception {

void ChestTracker::Transition(double dt, Eigen::Matrix<double, 9, 9>* F, Eigen::Matrix<double, 9, 9>* Q) const {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  F->setIdentity();
  F->block<3, 3>(0, 3) = dt * I;
  F->block<3, 3>(0, 6) = 0.5 * dt * dt * I;
  F->block<3, 3>(3, 6) = dt * I;
  // Discrete white-jerk noise (per axis): q [dt^5/20 dt^4/8 dt^3/6; dt^4/8 dt^3/3 dt^2/2; dt^3/6 dt^2/2 dt].
  const double q = params_.jerk_psd, d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
  const double m[3][3] = {{d5 / 20, d4 / 8, d3 / 6}, {d4 / 8, d3 / 3, d2 / 2}, {d3 / 6, d2 / 2, dt}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Q->block<3, 3>(3 * r, 3 * c) = q * m[r][c] * I;
}

void ChestTracker::PredictTo(double t, Eigen::Matrix<double, 9, 1>* x, Eigen::Matrix<double, 9, 9>* P) const {
  Eigen::Matrix<double, 9, 9> F, Q;
  Transition(std::max(0.0, t - t_), &F, &Q);
  *x = F * x_;
  *P = F * P_ * F.transpose() + Q;
}

void ChestTracker::Update(double t, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  if (!initialized_) {
    x_.setZero();
    x_.head<3>() = p;
    P_.setZero();
    P_.block<3, 3>(0, 0) = R;
    P_.block<3, 3>(3, 3) = params_.initial_vel_std * params_.initial_vel_std * Eigen::Matrix3d::Identity();
    P_.block<3, 3>(6, 6) = params_.initial_acc_std * params_.initial_acc_std * Eigen::Matrix3d::Identity();
    t_ = t;
    initialized_ = true;
    return;
  }
  Eigen::Matrix<double, 9, 1> x;
  Eigen::Matrix<double, 9, 9> P;
  PredictTo(t, &x, &P);
  // H = [I 0 0].
  const Eigen::Matrix3d S = P.block<3, 3>(0, 0) + R;
  const Eigen::Matrix<double, 9, 3> K = P.block<9, 3>(0, 0) * S.llt().solve(Eigen::Matrix3d::Identity());
  x_ = x + K * (p - x.head<3>());
  P_ = P - K * P.block<3, 9>(0, 0);
  P_ = 0.5 * (P_ + P_.transpose());
  t_ = t;
}

}  // namespace safecell::perception
