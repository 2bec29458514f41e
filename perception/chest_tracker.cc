#include "perception/chest_tracker.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace safecell::perception {

void ChestTracker::Transition(int m, double dt, Matrix9* F, Matrix9* Q) const {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  F->setIdentity();
  Q->setZero();
  const double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
  F->block<3, 3>(0, 3) = dt * I;
  if (m == 0) {
    // Constant velocity: the acceleration state is held at zero; white
    // acceleration q [dt^3/3 dt^2/2; dt^2/2 dt] on (p, v).
    F->block<3, 3>(6, 6).setZero();
    const double q = params_.accel_psd;
    Q->block<3, 3>(0, 0) = q * d3 / 3 * I;
    Q->block<3, 3>(0, 3) = Q->block<3, 3>(3, 0) = q * d2 / 2 * I;
    Q->block<3, 3>(3, 3) = q * dt * I;
    Q->block<3, 3>(6, 6) = 1e-9 * I;  // keeps P positive definite
    return;
  }
  F->block<3, 3>(0, 6) = 0.5 * d2 * I;
  F->block<3, 3>(3, 6) = dt * I;
  // Discrete white-jerk noise (per axis): q [dt^5/20 dt^4/8 dt^3/6; dt^4/8 dt^3/3 dt^2/2; dt^3/6 dt^2/2 dt].
  const double q = params_.jerk_psd;
  const double k[3][3] = {{d5 / 20, d4 / 8, d3 / 6}, {d4 / 8, d3 / 3, d2 / 2}, {d3 / 6, d2 / 2, dt}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Q->block<3, 3>(3 * r, 3 * c) = q * k[r][c] * I;
}

void ChestTracker::PositionTransition(int m, double dt, Eigen::Matrix<double, 3, 9>* G, double* q_pp) const {
  // Transition's first three rows: p + dt v + dt^2/2 a (constant
  // acceleration), without the acceleration for constant velocity.
  *G = ExtrapolationRows(dt);
  const double d3 = dt * dt * dt;
  if (m == 0) {
    G->block<3, 3>(0, 6).setZero();
    *q_pp = params_.accel_psd * d3 / 3;
    return;
  }
  *q_pp = params_.jerk_psd * d3 * dt * dt / 20;
}

void ChestTracker::MixingWeights(double dt, double c[2], double w[2][2]) const {
  // The Markov chain over dt: stay with probability exp(-dt / sojourn).
  const double stay = std::exp(-dt / params_.mean_sojourn_s);
  const double pi[2][2] = {{stay, 1.0 - stay}, {1.0 - stay, stay}};
  for (int j = 0; j < 2; ++j) {
    c[j] = pi[0][j] * mu_[0] + pi[1][j] * mu_[1];
    for (int i = 0; i < 2; ++i) w[i][j] = pi[i][j] * mu_[i] / c[j];
  }
}

void ChestTracker::MixAndPredict(double dt, Vector9 xs[2], Matrix9 Ps[2], double c[2]) const {
  Matrix9 F, Q;
  if (!interacting()) {
    Transition(1, dt, &F, &Q);
    xs[1] = F * xm_[1];
    Ps[1] = F * Pm_[1] * F.transpose() + Q;
    c[0] = 0.0;
    c[1] = 1.0;
    return;
  }
  double w[2][2];
  MixingWeights(dt, c, w);
  for (int j = 0; j < 2; ++j) {
    Vector9 x0 = Vector9::Zero();
    for (int i = 0; i < 2; ++i) x0 += w[i][j] * xm_[i];
    Matrix9 P0 = Matrix9::Zero();
    for (int i = 0; i < 2; ++i) {
      const Vector9 d = xm_[i] - x0;
      P0 += w[i][j] * (Pm_[i] + d * d.transpose());
    }
    Transition(j, dt, &F, &Q);
    xs[j] = F * x0;
    Ps[j] = F * P0 * F.transpose() + Q;
  }
}

void ChestTracker::Combine() {
  if (!interacting()) {
    x_ = xm_[1];
    P_ = Pm_[1];
    return;
  }
  x_ = mu_[0] * xm_[0] + mu_[1] * xm_[1];
  P_.setZero();
  for (int j = 0; j < 2; ++j) {
    const Vector9 d = xm_[j] - x_;
    P_ += mu_[j] * (Pm_[j] + d * d.transpose());
  }
}

void ChestTracker::PredictTo(double t, Vector9* x, Matrix9* P) const {
  Vector9 xs[2];
  Matrix9 Ps[2];
  double c[2];
  MixAndPredict(std::max(0.0, t - t_), xs, Ps, c);
  if (!interacting()) {
    *x = xs[1];
    *P = Ps[1];
    return;
  }
  *x = c[0] * xs[0] + c[1] * xs[1];
  P->setZero();
  for (int j = 0; j < 2; ++j) {
    const Vector9 d = xs[j] - *x;
    *P += c[j] * (Ps[j] + d * d.transpose());
  }
}

Eigen::Matrix3d ChestTracker::PredictPositionCovariance(double t) const {
  // PredictTo's mixture with each model's prediction reduced to its position
  // rows G: G P0 G^T + q_pp I = sum_i w_ij (G Pm_i G^T + (G d_i)(G d_i)^T) + q_pp I.
  const double dt = std::max(0.0, t - t_);
  Eigen::Matrix<double, 3, 9> G;
  double q_pp = 0.0;
  if (!interacting()) {
    PositionTransition(1, dt, &G, &q_pp);
    const Eigen::Matrix3d P = G * Pm_[1] * G.transpose();
    return 0.5 * (P + P.transpose()) + q_pp * Eigen::Matrix3d::Identity();
  }
  double c[2], w[2][2];
  MixingWeights(dt, c, w);
  Eigen::Vector3d xs[2];
  Eigen::Matrix3d Ps[2];
  for (int j = 0; j < 2; ++j) {
    PositionTransition(j, dt, &G, &q_pp);
    Vector9 x0 = Vector9::Zero();
    for (int i = 0; i < 2; ++i) x0 += w[i][j] * xm_[i];
    xs[j] = G * x0;
    Ps[j] = q_pp * Eigen::Matrix3d::Identity();
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d d = G * (xm_[i] - x0);
      Ps[j] += w[i][j] * (G * Pm_[i] * G.transpose() + d * d.transpose());
    }
  }
  const Eigen::Vector3d x = c[0] * xs[0] + c[1] * xs[1];
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  for (int j = 0; j < 2; ++j) {
    const Eigen::Vector3d d = xs[j] - x;
    P += c[j] * (Ps[j] + d * d.transpose());
  }
  return 0.5 * (P + P.transpose());
}

void ChestTracker::Update(double t, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  if (!initialized_) {
    Vector9 x = Vector9::Zero();
    x.head<3>() = p;
    Matrix9 P = Matrix9::Zero();
    P.block<3, 3>(0, 0) = R;
    P.block<3, 3>(3, 3) = params_.initial_vel_std * params_.initial_vel_std * Eigen::Matrix3d::Identity();
    P.block<3, 3>(6, 6) = params_.initial_acc_std * params_.initial_acc_std * Eigen::Matrix3d::Identity();
    for (int j = 0; j < 2; ++j) {
      xm_[j] = x;
      Pm_[j] = P;
    }
    mu_[0] = mu_[1] = 0.5;
    Combine();
    gain_.setZero();
    gain_.topRows<3>().setIdentity();
    transition_.setIdentity();
    t_ = t;
    initialized_ = true;
    return;
  }
  Vector9 xs[2];
  Matrix9 Ps[2];
  double c[2];
  MixAndPredict(std::max(0.0, t - t_), xs, Ps, c);
  double log_l[2] = {0.0, 0.0};
  Eigen::Matrix<double, 9, 3> K_model[2] = {Eigen::Matrix<double, 9, 3>::Zero(), Eigen::Matrix<double, 9, 3>::Zero()};
  transition_ = WeightedTransition(t - t_, c);
  for (int j = 0; j < 2; ++j) {
    if (c[j] <= 0.0) continue;
    // H = [I 0 0].
    const Eigen::Matrix3d S = Ps[j].block<3, 3>(0, 0) + R;
    const Eigen::LLT<Eigen::Matrix3d> llt(S);
    const Eigen::Vector3d y = p - xs[j].head<3>();
    const Eigen::Matrix<double, 9, 3> K = Ps[j].block<9, 3>(0, 0) * llt.solve(Eigen::Matrix3d::Identity());
    K_model[j] = K;
    xm_[j] = xs[j] + K * y;
    Pm_[j] = Ps[j] - K * Ps[j].block<3, 9>(0, 0);
    Pm_[j] = 0.5 * (Pm_[j] + Pm_[j].transpose());
    const Eigen::Matrix3d L = llt.matrixL();
    log_l[j] = -0.5 * y.dot(llt.solve(y)) - L.diagonal().array().log().sum();  // up to a shared constant
  }
  if (interacting()) {
    const double top = std::max(log_l[0], log_l[1]);
    double w[2];
    for (int j = 0; j < 2; ++j) w[j] = std::max(c[j] * std::exp(log_l[j] - top), 1e-12);
    mu_[0] = w[0] / (w[0] + w[1]);
    mu_[1] = 1.0 - mu_[0];
  }
  gain_ = interacting() ? Eigen::Matrix<double, 9, 3>(mu_[0] * K_model[0] + mu_[1] * K_model[1]) : K_model[1];
  Combine();
  t_ = t;
}

ChestTracker::Matrix9 ChestTracker::WeightedTransition(double dt, const double w[2]) const {
  Matrix9 F, Q;
  if (!interacting()) {
    Transition(1, std::max(0.0, dt), &F, &Q);
    return F;
  }
  Matrix9 out = Matrix9::Zero();
  for (int j = 0; j < 2; ++j) {
    Transition(j, std::max(0.0, dt), &F, &Q);
    out += w[j] * F;
  }
  return out;
}

Eigen::Matrix<double, 3, 9> ChestTracker::ExtrapolationRows(double dt) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 9> G;
  G << I, dt * I, 0.5 * dt * dt * I;
  return G;
}

}  // namespace safecell::perception
