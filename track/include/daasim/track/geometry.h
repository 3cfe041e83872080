#pragma once
// Lines of sight in the world frame (ENU: x east, y north, z up) and their azimuth and
// elevation. The platform knows its camera's orientation R_WC, so a declared pixel becomes
// a camera-independent bearing that a tracker can follow while the ownship turns.

#include <Eigen/Core>

namespace daasim::track {

struct AzEl {
  double az_rad = 0;  // clockwise from north: atan2(east, north), in (−pi, pi]
  double el_rad = 0;  // above the horizontal plane, in [−pi/2, pi/2]
};

// The unit line of sight through image point (u, v) in world ENU. Camera frame C: x right,
// y down, z forward; the centre of pixel (row r, col c) is (u, v) = (c, r).
Eigen::Vector3d PixelToLos_W(double u, double v, double fx, double fy, double cx, double cy,
                             const Eigen::Matrix3d& R_WC);

// Azimuth and elevation of a (not necessarily unit) direction in ENU.
AzEl LosToAzEl(const Eigen::Vector3d& los_W);
// The unit direction of an azimuth and elevation.
Eigen::Vector3d AzElToLos_W(const AzEl& a);

// x wrapped into (−pi, pi].
double WrapPi(double x);

}  // namespace daasim::track
