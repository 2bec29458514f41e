#pragma once
// The error a correlated measurement bias leaves in a filter that takes it
// for white noise: a consider covariance analysis (Schmidt 1966; Gelb,
// Applied Optimal Estimation, 1974, sec. 7.3). The watchers' tracker fuses
// each measurement with its whole covariance R = N + B (noise and the vest
// centroid's bias, perception/view_footprint.h), as if both were white; its
// covariance P then holds the bias as averaged-down white noise. The bias
// is not white: while she stands it stays, and while she walks part of it
// stays over metres (measured, BiasCorrelation). This class runs, beside
// the filter and with the filter's own gain and transition, the error the
// true bias leaves (D) and the error the filter believes it leaves (D0, the
// same bias taken as white); the estimate's covariance is P - D0 + D.
//
// The bias b = sum of components c (BiasCorrelation), each with covariance
// share_c B_k at measurement k and correlation rho_c = exp(-travel / length_c)
// with the previous measurement's (travel: her estimated walk between them,
// zero below the standing speed), rescaled to the new B_k through its
// Cholesky factors (b_k = rho T b_{k-1} + w, T = L_k L_{k-1}^-1, so that
// Cov(b_k) = share B_k). With e the estimate's error, A = I - K H:
//   predict  D_ee <- F D_ee F^T,  D_eb,c <- rho_c F D_eb,c T^T,  D0 <- F D0 F^T
//   update   D_ee <- A D_ee A^T + sum_c (A D_eb,c K^T + K D_eb,c^T A^T) + K B_k K^T
//            D_eb,c <- A D_eb,c + K share_c B_k,  D0 <- A D0 A^T + K B_k K^T
// For a bias that stays (rho = 1) in a steady filter, D tends to B_k: the
// estimate follows the biased measurement; for a white one (rho = 0), D = D0.
// Eigen only.

#include <array>

#include <Eigen/Core>

namespace safecell::perception {

// How long the vest centroid's bias stays while she walks. Measured on the
// paper cell's seven random walks (34,700 views; the bias normalised by its
// model's std, its correlation between two views of one camera against her
// walk between them): 0.99 while she stands (under 5 cm in over 0.3 s),
// 0.55-0.68 once she has walked 5-50 cm (her arms swing, the fast part is
// gone), 0.59-0.64 at 0.5-1.5 m and 0.45-0.61 at 2-3 m (the slow part: her
// build and heading against the camera).
struct BiasCorrelation {
  double slow_share = 0.62;    // of the bias's variance: the part that stays over metres
  double slow_length_m = 8.0;   // its correlation length along her walk (5.5 m across her body, 13 m up it)
  double fast_length_m = 0.03;  // the rest's
  double still_speed = 0.1;     // m/s: below this estimated speed she is standing (the bias stays)
};

class BiasConsider {
 public:
  using Matrix9 = Eigen::Matrix<double, 9, 9>;
  using Matrix93 = Eigen::Matrix<double, 9, 3>;
  explicit BiasConsider(const BiasCorrelation& correlation = {}) : correlation_(correlation) {}

  // Forgets the past (a new track).
  void Reset();
  // One filter update: F the filter's transition since its last update, K
  // its gain (the measurement is the position, H = [I 0 0]), B the fused
  // measurement's bias covariance (m^2), travel_m her walk since the last
  // update (0 while standing: Travel below).
  void Update(const Matrix9& F, const Matrix93& K, const Eigen::Matrix3d& B, double travel_m);
  // What the correlated bias adds to the filter's position covariance,
  // carried to the estimate's time by G, the transition's position rows
  // (ChestTracker::ExtrapolationRows): G (D - D0) G^T. Zero before the first update.
  Eigen::Matrix3d PositionExcess(const Eigen::Matrix<double, 3, 9>& G) const;
  // Her walk over dt at the estimated horizontal speed, zero below the standing speed.
  double Travel(double speed, double dt) const { return speed > correlation_.still_speed ? speed * dt : 0.0; }

 private:
  BiasCorrelation correlation_;
  bool started_ = false;
  Matrix9 D_ = Matrix9::Zero();   // the true bias's share of the error covariance
  Matrix9 D0_ = Matrix9::Zero();  // the same bias taken as white (as the filter does)
  std::array<Matrix93, 2> D_eb_{Matrix93::Zero(), Matrix93::Zero()};  // error x bias component (slow, fast)
  Eigen::Matrix3d L_prev_ = Eigen::Matrix3d::Zero();  // the last B's Cholesky factor
};

}  // namespace safecell::perception
