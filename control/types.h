#pragma once
// Plain Eigen types shared by the control module. control/ depends on Eigen
// and the standard library only.

#include <Eigen/Core>

namespace safecell::control {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// Dimension of one end-effector pose x_i = [position; ZYX Euler angles].
inline constexpr int kPoseDim = 6;

}  // namespace safecell::control
