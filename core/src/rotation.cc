#include "daasim/core/rotation.h"

#include <algorithm>
#include <cmath>

namespace daasim {

// By hand (Rodrigues) rather than through Eigen::AngleAxisd: its quaternion path trips
// GCC 12's -Wmaybe-uninitialized inside the AVX-512 intrinsics at -O1 (the ASan build).
Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double s = 0.5 * w.norm();                                // sin(angle)
  const double c = std::clamp(0.5 * (R.trace() - 1), -1.0, 1.0);  // cos(angle)
  const double angle = std::atan2(s, c);
  if (s > 1e-6) return w * (angle / (2 * s));
  if (c > 0) return 0.5 * w;  // tiny angle: sin(angle) ~ angle
  // Near a half turn: the axis from the diagonal, signs from the symmetric part.
  Eigen::Vector3d axis;
  int k = 0;
  for (int i = 0; i < 3; ++i) {
    axis[i] = std::sqrt(std::max(0.0, (R(i, i) - c) / (1 - c)));
    if (axis[i] > axis[k]) k = i;
  }
  for (int i = 0; i < 3; ++i) {
    if (i != k && R(i, k) + R(k, i) < 0) axis[i] = -axis[i];
  }
  return axis.normalized() * angle;
}

Eigen::Matrix3d RotationExp(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  Eigen::Matrix3d K;
  K << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  if (angle < 1e-8) return Eigen::Matrix3d::Identity() + K + 0.5 * K * K;
  return Eigen::Matrix3d::Identity() + std::sin(angle) / angle * K +
         (1 - std::cos(angle)) / (angle * angle) * K * K;
}

}  // namespace daasim
