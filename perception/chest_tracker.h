#pragma once
// A constant-acceleration Kalman filter (Eigen) on the chest point: state
// [p; v; a] (9), white-jerk process noise, position measurements with their
// covariance. Measurements may arrive at any rate; the filter predicts to
// each measurement's capture time.

#include <Eigen/Core>

namespace safecell::perception {

struct TrackerParams {
  double jerk_psd = 30.0;        // m^2/s^5: spectral density of the white jerk
  double initial_pos_std = 0.5;  // m
  double initial_vel_std = 1.0;  // m/s
  double initial_acc_std = 2.0;  // m/s^2
};

class ChestTracker {
 public:
  explicit ChestTracker(const TrackerParams& params = {}) : params_(params) {}

  bool initialized() const { return initialized_; }
  double time() const { return t_; }
  // Predicts to t (>= time()), then fuses p (m) with covariance R.
  void Update(double t, const Eigen::Vector3d& p, const Eigen::Matrix3d& R);
  // The state extrapolated to t without changing the filter.
  void PredictTo(double t, Eigen::Matrix<double, 9, 1>* x, Eigen::Matrix<double, 9, 9>* P) const;
  const Eigen::Matrix<double, 9, 1>& x() const { return x_; }
  const Eigen::Matrix<double, 9, 9>& P() const { return P_; }

 private:
  void Transition(double dt, Eigen::Matrix<double, 9, 9>* F, Eigen::Matrix<double, 9, 9>* Q) const;
  TrackerParams params_;
  bool initialized_ = false;
  double t_ = 0.0;
  Eigen::Matrix<double, 9, 1> x_ = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 9, 9> P_ = Eigen::Matrix<double, 9, 9>::Identity();
};

}  // namespace safecell::perception
