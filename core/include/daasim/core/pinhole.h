#pragma once
// The pinhole camera's image geometry on its own (docs/sim.md, "Camera"): the ray through
// an image position with the radial lens undone, and an image position carried through a
// homography. sim's camera, eval's horizon split and pipeline's stabilised frames share it.

#include <Eigen/Core>

#include "daasim/core/image.h"
#include "daasim/core/lens.h"

namespace daasim {

// Intrinsics and lens: u = fx·x_d + cx, v = fy·y_d + cy on distorted normalised coordinates.
struct Pinhole {
  double fx = 0, fy = 0;  // px
  double cx = 0, cy = 0;  // px
  RadialDistortion lens;
};

// The unit ray (camera frame, z > 0) through an image position: the lens undone
// (RadialDistortion::Undistort), then normalised.
Eigen::Vector3d PinholeRay(const Pinhole& k, const PixelPos& px);

// Image position through a homography: (u, v, 1) ~ H · (u', v', 1).
PixelPos ApplyHomography(const Eigen::Matrix3d& H, const PixelPos& p);

}  // namespace daasim
