#include "daasim/sim/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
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
  double x = p_C.x() / p_C.z(), y = p_C.y() / p_C.z();
  k.distortion().Distort(&x, &y);
  return PixelPos{k.fx * x + k.cx, k.fy * y + k.cy};
}

Eigen::Vector3d BackProject(const CameraIntrinsics& k, const PixelPos& px) {
  return PinholeRay(k.pinhole(), px);
}

double CameraIntrinsics::CornerRadius() const {
  return daasim::CornerRadius(width, height, fx, fy, cx, cy);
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
  // Distortion must stay invertible out to the image corners, else back-projection is
  // ambiguous (core/lens.h, InvertibleTo).
  const CameraIntrinsics k = Intrinsics();
  RequireInvertibleLens(k.distortion(), k.CornerRadius(), std::string(where));
  mount.Validate(Field(where, "mount"));
}

}  // namespace daasim::sim
