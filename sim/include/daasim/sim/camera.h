#pragma once
// Pinhole camera with optional radial distortion, mounted on the ownship airframe.
// Projection: x_n = x/z, y_n = y/z, d = 1 + k1 r^2 + k2 r^4 (r^2 = x_n^2 + y_n^2),
// u = fx x_n d + cx, v = fy y_n d + cy (the model is core/lens.h's, shared with render). The centre
// of pixel (row r, col c) is at (u, v) = (c, r), so the image centre is ((W-1)/2, (H-1)/2).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>

#include "daasim/core/image.h"
#include "daasim/core/lens.h"
#include "daasim/core/pinhole.h"

namespace daasim::sim {

// Plain intrinsics, what the renderer takes.
struct CameraIntrinsics {
  int width = 1024;
  int height = 768;
  double fx = 0, fy = 0;  // px
  double cx = 0, cy = 0;  // px
  double k1 = 0, k2 = 0;  // radial distortion on normalised coordinates (core/lens.h)

  RadialDistortion distortion() const { return {k1, k2}; }
  Pinhole pinhole() const { return {fx, fy, cx, cy, distortion()}; }
  // Normalised (distorted) radius of the farthest pixel corner from the principal point.
  double CornerRadius() const;

  // fx = (W/2)/tan(fov_h/2), fy = (H/2)/tan(fov_v/2), principal point at the centre.
  static CameraIntrinsics FromFov(int width, int height, double fov_h_deg, double fov_v_deg);
};

// A camera pose in the world: p_W = R_WC * p_C + p_WC.
struct CameraPose {
  Eigen::Matrix3d R_WC = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();
};

// Projects a point in camera coordinates. Returns nullopt when z <= 0 (behind).
std::optional<PixelPos> Project(const CameraIntrinsics& k, const Eigen::Vector3d& p_C);

// The unit ray (camera frame, z > 0) through an image position; inverts Project for
// any point in front of the camera (Newton iteration on the distortion radius; the math
// is core's PinholeRay).
Eigen::Vector3d BackProject(const CameraIntrinsics& k, const PixelPos& px);

// True when (u, v) lies on the image: u in [-0.5, W-0.5), v in [-0.5, H-0.5).
bool InImage(const CameraIntrinsics& k, const PixelPos& px);

// How the camera sits on the airframe. Angles rotate the camera from "looking along
// body x" (camera x = body y, camera y = body z) by yaw (right), pitch (up), roll
// (clockwise as seen from behind), in that order, about body axes.
struct MountConfig {
  double yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  Eigen::Vector3d offset_B_m = Eigen::Vector3d::Zero();  // camera centre in body frame

  Eigen::Matrix3d R_BC() const;
  void Validate(std::string_view where = "MountConfig") const;
};

struct CameraConfig {
  std::string preset;  // the scenario's camera.preset, as loaded (scenarios/camera_preset.h)
  int width = 1024;
  int height = 768;
  double fov_h_deg = 51.4;
  double fov_v_deg = 39.5;
  std::optional<double> cx_px, cy_px;  // unset: the image centre
  double k1 = 0, k2 = 0;
  MountConfig mount;

  CameraIntrinsics Intrinsics() const;
  void Validate(std::string_view where = "CameraConfig") const;
};

}  // namespace daasim::sim
