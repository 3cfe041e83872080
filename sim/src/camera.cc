#include "daasim/sim/camera.h"

#include <Eigen/Geometry>
#include <cmath>

#include "daasim/core/units.h"
#include "validate.h"

namespace daasim::sim {

CameraIntrinsics CameraIntrinsics::FromFov(int width, int height, double fov_h_deg,
                                           double fov_v_deg) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = (width / 2.0) / std::tan(DegToRad(fov_h_deg) / 2);
  k.fy = (height / 2.0) / std::tan(DegToRad(fov_v_deg) / 2);
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  return k;
}

std::optional<PixelPos> Project(const CameraIntrinsics& k, const Eigen::Vector3d& p_C) {
  if (!(p_C.z() > 0)) return std::nullopt;
  const double xn = p_C.x() / p_C.z(), yn = p_C.y() / p_C.z();
  const double r2 = xn * xn + yn * yn;
  const double d = 1 + r2 * (k.k1 + r2 * k.k2);
  return PixelPos{k.fx * xn * d + k.cx, k.fy * yn * d + k.cy};
}

Eigen::Vector3d BackProject(const CameraIntrinsics& k, const PixelPos& px) {
  const double xd = (px.u - k.cx) / k.fx, yd = (px.v - k.cy) / k.fy;
  const double rd = std::hypot(xd, yd);
  double scale = 1;  // undistorted / distorted radius
  if ((k.k1 != 0 || k.k2 != 0) && rd > 0) {
    // Newton on f(r) = r (1 + k1 r^2 + k2 r^4) - rd, from r = rd.
    double r = rd;
    for (int i = 0; i < 30; ++i) {
      const double r2 = r * r;
      const double f = r * (1 + r2 * (k.k1 + r2 * k.k2)) - rd;
      const double df = 1 + r2 * (3 * k.k1 + 5 * k.k2 * r2);
      const double step = f / df;
      r -= step;
      if (std::abs(step) < 1e-15 * (1 + r)) break;
    }
    scale = r / rd;
  }
  return Eigen::Vector3d(xd * scale, yd * scale, 1).normalized();
}

bool InImage(const CameraIntrinsics& k, const PixelPos& px) {
  return px.u >= -0.5 && px.u < k.width - 0.5 && px.v >= -0.5 && px.v < k.height - 0.5;
}

Eigen::Matrix3d MountConfig::R_BC() const {
  // Camera looking along body x: columns are camera x, y, z in body axes.
  Eigen::Matrix3d r_bc0;
  r_bc0 << 0, 0, 1,  //
      1, 0, 0,       //
      0, 1, 0;
  // Body axes: yaw about z (down) turns right, pitch about y (right) turns up, roll about x.
  const Eigen::Matrix3d mount = (Eigen::AngleAxisd(DegToRad(yaw_deg), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(DegToRad(pitch_deg), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(DegToRad(roll_deg), Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  return mount * r_bc0;
}

void MountConfig::Validate(std::string_view where) const {
  using internal::RequireRange;
  RequireRange(where, "yaw_deg", yaw_deg, -360, 360, "must be within [-360, 360]");
  RequireRange(where, "pitch_deg", pitch_deg, -90, 90, "must be within [-90, 90]");
  RequireRange(where, "roll_deg", roll_deg, -360, 360, "must be within [-360, 360]");
  internal::RequireFinite(where, "offset_B_m.x", offset_B_m.x());
  internal::RequireFinite(where, "offset_B_m.y", offset_B_m.y());
  internal::RequireFinite(where, "offset_B_m.z", offset_B_m.z());
}

CameraIntrinsics CameraConfig::Intrinsics() const {
  CameraIntrinsics k = CameraIntrinsics::FromFov(width, height, fov_h_deg, fov_v_deg);
  if (cx_px) k.cx = *cx_px;
  if (cy_px) k.cy = *cy_px;
  k.k1 = k1;
  k.k2 = k2;
  return k;
}

void CameraConfig::Validate(std::string_view where) const {
  using internal::Field;
  DAASIM_REQUIRE(width > 0, Field(where, "width"), width, "must be > 0");
  DAASIM_REQUIRE(height > 0, Field(where, "height"), height, "must be > 0");
  internal::RequireFinite(where, "fov_h_deg", fov_h_deg);
  internal::RequireFinite(where, "fov_v_deg", fov_v_deg);
  DAASIM_REQUIRE(fov_h_deg > 0 && fov_h_deg < 180, Field(where, "fov_h_deg"), fov_h_deg,
                 "must be in (0, 180) degrees for a pinhole camera");
  DAASIM_REQUIRE(fov_v_deg > 0 && fov_v_deg < 180, Field(where, "fov_v_deg"), fov_v_deg,
                 "must be in (0, 180) degrees for a pinhole camera");
  if (cx_px) internal::RequireFinite(where, "cx_px", *cx_px);
  if (cy_px) internal::RequireFinite(where, "cy_px", *cy_px);
  internal::RequireFinite(where, "k1", k1);
  internal::RequireFinite(where, "k2", k2);
  // Distortion must stay monotonic out to the image corners, else back-projection is
  // ambiguous: d(r * (1 + k1 r^2 + k2 r^4))/dr > 0 on [0, r_corner].
  const CameraIntrinsics k = Intrinsics();
  const double r_corner =
      std::hypot(std::max(k.cx, width - 1 - k.cx) / k.fx, std::max(k.cy, height - 1 - k.cy) / k.fy);
  for (int i = 1; i <= 64; ++i) {
    const double r2 = std::pow(r_corner * i / 64.0, 2);
    DAASIM_REQUIRE(1 + r2 * (3 * k1 + 5 * k2 * r2) > 0, Field(where, "k1"),
                   ToText(k1) + ", k2 = " + ToText(k2),
                   "radial distortion must be monotonic across the image");
  }
  mount.Validate(Field(where, "mount"));
}

}  // namespace daasim::sim
