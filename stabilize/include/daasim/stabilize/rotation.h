#pragma once
// Rotation-only geometry between consecutive frames (background at infinity).

#include <Eigen/Core>

#include "daasim/stabilize/stabilizer.h"

namespace daasim::stabilize {

Eigen::Matrix3d IntrinsicMatrix(const PinholeIntrinsics& k);

// Where the previous frame's principal point appears in the current frame for the
// rotation R_prev_cur, minus the principal point (MotionEstimate's dx, dy).
Eigen::Vector2d CentreShift(const PinholeIntrinsics& k, const Eigen::Matrix3d& R_prev_cur);

// The rotation's angle about the optical axis: the z component of its rotation vector
// (log map). Positive turns the camera's x axis towards its y axis.
double RollOf(const Eigen::Matrix3d& R);

// R scaled along its geodesic from the identity: exp(s * log(R)).
Eigen::Matrix3d ScaleRotation(const Eigen::Matrix3d& R, double s);

// The rotation R' = A * R_prev_cur, A a rotation about an axis perpendicular to the
// previous frame's optical axis (no roll added), whose CentreShift is `shift_px`.
Eigen::Matrix3d WithCentreShift(const PinholeIntrinsics& k, const Eigen::Matrix3d& R_prev_cur,
                                const Eigen::Vector2d& shift_px);

// The largest displacement of the frame's centre and four corners under the pixel map H.
double MaxDisplacement(const Eigen::Matrix3d& H, int width, int height);

}  // namespace daasim::stabilize
