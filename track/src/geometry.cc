#include "daasim/track/geometry.h"

#include <cmath>

#include "daasim/core/units.h"

namespace daasim::track {

Eigen::Vector3d PixelToLos_W(double u, double v, double fx, double fy, double cx, double cy,
                             const Eigen::Matrix3d& R_WC) {
  const Eigen::Vector3d d_C((u - cx) / fx, (v - cy) / fy, 1.0);
  return R_WC * d_C.normalized();
}

AzEl LosToAzEl(const Eigen::Vector3d& los_W) {
  const double horizontal = std::hypot(los_W.x(), los_W.y());
  return {WrapPi(std::atan2(los_W.x(), los_W.y())), std::atan2(los_W.z(), horizontal)};
}

Eigen::Vector3d AzElToLos_W(const AzEl& a) {
  const double c = std::cos(a.el_rad);
  return {c * std::sin(a.az_rad), c * std::cos(a.az_rad), std::sin(a.el_rad)};
}

double WrapPi(double x) {
  if (x > -kPi && x <= kPi) return x;
  const double y = std::remainder(x, 2 * kPi);  // in [−pi, pi]
  return y <= -kPi ? y + 2 * kPi : y;
}

}  // namespace daasim::track
