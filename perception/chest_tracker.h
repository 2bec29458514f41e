#pragma once
// The chest point's tracker (Eigen): state [p; v; a] (9), position
// measurements with their covariance, at any rate (it predicts to each
// measurement's capture time). Two motion models:
//  - constant acceleration (white jerk): follows a manoeuvre, but at an
//    onset (she sets off or stops) its acceleration overshoots far beyond
//    what a walking person does (-8.5 m/s^2 seen for a true 2 m/s^2);
//  - the default, an interacting multiple-model filter (IMM, Blom and
//    Bar-Shalom 1988) of that model and a constant-velocity one (white
//    acceleration, its acceleration state held at zero), mixed at each
//    step by a Markov chain of mean sojourn `mean_sojourn_s` and weighted by
//    each model's measurement likelihood: standing and cruising, the
//    constant-velocity model dominates (probability 0.86 on the avatar's
//    gait with 2 cm noise at 30 Hz); through set-offs and stops the other
//    model's share rises (0.36) and the mixture's acceleration overshoots
//    as that filter's does (tests/perception/tracker_onset_test.cc).
// The estimate (x(), P()) is the models' mixture.

#include <Eigen/Core>

namespace safecell::perception {

struct TrackerParams {
  enum class Motion { kConstantAcceleration, kInteracting };
  Motion motion = Motion::kInteracting;
  double jerk_psd = 30.0;        // m^2/s^5: the constant-acceleration model's white jerk
  // m^2/s^3: the constant-velocity model's white acceleration. At 0.8 its
  // position noise over a 33 ms frame (q dt^3 / 3 = 1e-5 m^2 an axis)
  // spread its prediction wider than the constant-acceleration model's, so
  // that model won standstills too (probability 0.70-0.83) and held the
  // velocity covariance 10-20 times wider than the error; at 0.02 (2.5e-7)
  // the constant-velocity model wins standing and cruising (docs/PERCEPTION.md).
  double accel_psd = 0.02;
  double mean_sojourn_s = 1.0;   // s: the IMM's mean time in one model
  double initial_pos_std = 0.5;  // m
  double initial_vel_std = 1.0;  // m/s
  double initial_acc_std = 2.0;  // m/s^2
};

class ChestTracker {
 public:
  using Vector9 = Eigen::Matrix<double, 9, 1>;
  using Matrix9 = Eigen::Matrix<double, 9, 9>;
  explicit ChestTracker(const TrackerParams& params = {}) : params_(params) {}

  bool initialized() const { return initialized_; }
  double time() const { return t_; }
  // Predicts to t (>= time()), then fuses p (m) with covariance R.
  void Update(double t, const Eigen::Vector3d& p, const Eigen::Matrix3d& R);
  // The state extrapolated to t without changing the filter.
  void PredictTo(double t, Vector9* x, Matrix9* P) const;
  // PredictTo(t)'s position block alone (the same mixture from the models' position rows).
  Eigen::Matrix3d PredictPositionCovariance(double t) const;
  const Vector9& x() const { return x_; }
  const Matrix9& P() const { return P_; }
  // The last update as a linear map (perception/bias_consider.h): its gain
  // on the measured position (the models' gains weighted by their updated
  // probabilities; the first measurement's: the position itself) and the
  // transition it predicted over (the models' weighted by their predicted ones).
  const Eigen::Matrix<double, 9, 3>& gain() const { return gain_; }
  const Matrix9& transition() const { return transition_; }
  // The position rows of the extrapolation p + v dt + a dt^2 / 2 that the
  // leader applies to an estimate (the map from the state to the position
  // dt later; PredictTo's mean weighs the acceleration by the chance of
  // staying in the constant-acceleration model, exp(-dt / mean_sojourn_s)).
  static Eigen::Matrix<double, 3, 9> ExtrapolationRows(double dt);
  // The IMM's probability of the constant-velocity model (0 with the constant-acceleration filter alone).
  double constant_velocity_probability() const { return interacting() ? mu_[0] : 0.0; }

 private:
  bool interacting() const { return params_.motion == TrackerParams::Motion::kInteracting; }
  // Model m's transition over dt: 0 constant velocity, 1 constant acceleration.
  void Transition(int m, double dt, Matrix9* F, Matrix9* Q) const;
  // Its position rows G (3 x 9) and the position block of Q, q_pp I.
  void PositionTransition(int m, double dt, Eigen::Matrix<double, 3, 9>* G, double* q_pp) const;
  // The Markov chain's predicted probabilities over dt, c, and the mixing weights w[i][j] (from i into j).
  void MixingWeights(double dt, double c[2], double w[2][2]) const;
  // The models' transitions over dt weighted by w (model 1's alone without the IMM).
  Matrix9 WeightedTransition(double dt, const double w[2]) const;
  // The models' states mixed for the step (IMM), predicted over dt.
  void MixAndPredict(double dt, Vector9 xs[2], Matrix9 Ps[2], double c[2]) const;
  void Combine();
  TrackerParams params_;
  bool initialized_ = false;
  double t_ = 0.0;
  Vector9 xm_[2] = {Vector9::Zero(), Vector9::Zero()};  // per model
  Matrix9 Pm_[2] = {Matrix9::Identity(), Matrix9::Identity()};
  double mu_[2] = {0.5, 0.5};
  Vector9 x_ = Vector9::Zero();  // the mixture
  Matrix9 P_ = Matrix9::Identity();
  Eigen::Matrix<double, 9, 3> gain_ = Eigen::Matrix<double, 9, 3>::Zero();
  Matrix9 transition_ = Matrix9::Identity();
};

}  // namespace safecell::perception
