#include "daasim/core/pinhole.h"

namespace daasim {

Eigen::Vector3d PinholeRay(const Pinhole& k, const PixelPos& px) {
  double x = (px.u - k.cx) / k.fx, y = (px.v - k.cy) / k.fy;
  k.lens.Undistort(&x, &y);
  return Eigen::Vector3d(x, y, 1).normalized();
}

PixelPos ApplyHomography(const Eigen::Matrix3d& H, const PixelPos& p) {
  const Eigen::Vector3d x = H * Eigen::Vector3d(p.u, p.v, 1);
  return {x.x() / x.z(), x.y() / x.z()};
}

}  // namespace daasim
