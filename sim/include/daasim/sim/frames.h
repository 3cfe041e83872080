#pragma once
// Frames and rotations shared by the sim. World W is ENU (x east, y north, z up); body
// B is aerospace (x forward, y right, z down); camera C is OpenCV (x right, y down,
// z along the optical axis). Heading is clockwise from north; a rotation R_AB maps
// vectors expressed in B into A.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace daasim::sim {

// Rotation from NED axes to ENU axes (both are world frames; swaps x/y, flips z).
inline Eigen::Matrix3d R_EnuFromNed() {
  Eigen::Matrix3d r;
  r << 0, 1, 0,  //
      1, 0, 0,   //
      0, 0, -1;
  return r;
}

// Body attitude from aerospace Euler angles (Z-Y-X: yaw = heading clockwise from north,
// pitch nose up, roll right wing down), as R_WB with W = ENU.
inline Eigen::Matrix3d R_WB_FromEuler(double yaw_rad, double pitch_rad, double roll_rad) {
  const Eigen::Matrix3d r_ned_b = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
  return R_EnuFromNed() * r_ned_b;
}

// Unit ENU direction of flight for a heading and flight-path angle.
inline Eigen::Vector3d DirectionW(double heading_rad, double flight_path_rad) {
  const double c = std::cos(flight_path_rad);
  return {std::sin(heading_rad) * c, std::cos(heading_rad) * c, std::sin(flight_path_rad)};
}

// Wraps an angle to (-pi, pi].
double WrapPi(double angle_rad);

}  // namespace daasim::sim
