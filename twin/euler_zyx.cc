#include "twin/euler_zyx.h"

#include <cmath>

namespace safecell::twin {
namespace {

// The representative of angle a closest to ref (a and ref differ by 2*pi*k).
double NearestBranch(double a, double ref) {
  constexpr double kTwoPi = 2.0 * M_PI;
  return a + kTwoPi * std::round((ref - a) / kTwoPi);
}

}  // namespace

Vector3 EulerZyxFromRotation(const Matrix3& R, const Vector3& o_hint) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(1,0)/R(0,0) = tan y,
  // R(2,1)/R(2,2) = tan r.
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  return Vector3(NearestBranch(yaw, o_hint.x()), pitch, NearestBranch(roll, o_hint.z()));
}

Matrix3 RotationFromEulerZyx(const Vector3& o) {
  return (Eigen::AngleAxisd(o.x(), Vector3::UnitZ()) * Eigen::AngleAxisd(o.y(), Vector3::UnitY()) *
          Eigen::AngleAxisd(o.z(), Vector3::UnitX()))
      .toRotationMatrix();
}

Matrix3 EulerZyxRateMatrix(const Vector3& o) {
  // omega = yaw_dot e_z + pitch_dot Rz(yaw) e_y + roll_dot Rz(yaw) Ry(pitch) e_x.
  const double cy = std::cos(o.x()), sy = std::sin(o.x());
  const double cp = std::cos(o.y()), sp = std::sin(o.y());
  Matrix3 T;
  T << 0.0, -sy, cy * cp,  //
      0.0, cy, sy * cp,    //
      1.0, 0.0, -sp;
  return T;
}

Vector3 EulerZyxRateMatrixDotTimesRate(const Vector3& o, const Vector3& o_dot) {
  const double cy = std::cos(o.x()), sy = std::sin(o.x());
  const double cp = std::cos(o.y()), sp = std::sin(o.y());
  const double yd = o_dot.x(), pd = o_dot.y(), rd = o_dot.z();
  // Column-wise time derivatives of T times the matching rate.
  const Vector3 dcol1(-cy * yd, -sy * yd, 0.0);
  const Vector3 dcol2(-sy * cp * yd - cy * sp * pd, cy * cp * yd - sy * sp * pd, -cp * pd);
  return dcol1 * pd + dcol2 * rd;
}

}  // namespace safecell::twin
