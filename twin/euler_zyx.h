#pragma once
// The orientation chart of the end-effector pose x_i = [p; o]: ZYX Euler
// angles o = (yaw, pitch, roll), R = Rz(yaw) Ry(pitch) Rx(roll).
// The chart is singular at pitch = +-pi/2; safecell keeps tool frames near
// pitch = 0 (see assets/worker/*.urdf) and reports |pitch| near the limit.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace safecell::twin {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

// o = (yaw, pitch, roll) of R. yaw_hint chooses the 2*pi branch of yaw and
// roll closest to a previous value, so a continuous motion gives continuous
// angles (pass 0 when there is none).
Vector3 EulerZyxFromRotation(const Matrix3& R, const Vector3& o_hint = Vector3::Zero());

Matrix3 RotationFromEulerZyx(const Vector3& o);

// T(o) with omega_W = T(o) o_dot (angular velocity in the world frame).
Matrix3 EulerZyxRateMatrix(const Vector3& o);

// d/dt T(o) applied to o_dot: T_dot(o, o_dot) o_dot.
Vector3 EulerZyxRateMatrixDotTimesRate(const Vector3& o, const Vector3& o_dot);

}  // namespace safecell::twin
