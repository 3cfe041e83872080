#pragma once
// Rotation vectors (axis · angle, rad) and rotation matrices, both ways: the one
// implementation the gyro model (sim) and the stabiliser (stabilize) share.

#include <Eigen/Core>

namespace daasim {

// The rotation vector of a rotation matrix, angle in [0, pi].
Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R);
// The rotation matrix of a rotation vector (Rodrigues).
Eigen::Matrix3d RotationExp(const Eigen::Vector3d& w);

}  // namespace daasim
