// gcc 12 flags AVX-512 intrinsics' internal "undefined" operands inside Eigen as
// maybe-uninitialized once inlined at -O3, and as uninitialized at the ASan build's -O1
// (false positives located in the header).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>

#include "daasim/core/rotation.h"
#include "daasim/stabilize/rotation.h"

namespace daasim::stabilize {

Eigen::Matrix3d IntrinsicMatrix(const PinholeIntrinsics& k) {
  Eigen::Matrix3d K;
  K << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
  return K;
}

Eigen::Matrix3d RotationHomography(const PinholeIntrinsics& k, const Eigen::Matrix3d& R_prev_cur) {
  const Eigen::Matrix3d K = IntrinsicMatrix(k);
  return K * R_prev_cur * K.inverse();
}

Eigen::Vector2d CentreShift(const PinholeIntrinsics& k, const Eigen::Matrix3d& R_prev_cur) {
  // A direction on the previous optical axis, e_z in the previous camera, is R^T e_z in
  // the current camera.
  const Eigen::Vector3d d = R_prev_cur.transpose().col(2);
  return {k.fx * d.x() / d.z(), k.fy * d.y() / d.z()};
}

double RollOf(const Eigen::Matrix3d& R) { return RotationLog(R).z(); }

Eigen::Matrix3d ScaleRotation(const Eigen::Matrix3d& R, double s) {
  return RotationExp(s * RotationLog(R));
}

Eigen::Matrix3d WithCentreShift(const PinholeIntrinsics& k, const Eigen::Matrix3d& R_prev_cur,
                                const Eigen::Vector2d& shift_px) {
  // Wanted: R'^T e_z = w, the current-camera direction of pixel c + shift. With
  // R' = A R: A (R w) = e_z, the minimal rotation taking R w onto the optical axis.
  const Eigen::Vector3d w =
      Eigen::Vector3d(shift_px.x() / k.fx, shift_px.y() / k.fy, 1).normalized();
  const Eigen::Quaterniond A =
      Eigen::Quaterniond::FromTwoVectors(R_prev_cur * w, Eigen::Vector3d::UnitZ());
  return A.toRotationMatrix() * R_prev_cur;
}

double MaxDisplacement(const Eigen::Matrix3d& H, int width, int height) {
  const double us[5] = {0, width - 1.0, 0, width - 1.0, (width - 1) / 2.0};
  const double vs[5] = {0, 0, height - 1.0, height - 1.0, (height - 1) / 2.0};
  double worst = 0;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d p = H * Eigen::Vector3d(us[i], vs[i], 1);
    worst = std::max(worst, std::hypot(p.x() / p.z() - us[i], p.y() / p.z() - vs[i]));
  }
  return worst;
}

}  // namespace daasim::stabilize
