#pragma once
// Bilinear warps of an 8-bit frame with a validity mask. A sample whose source position
// lies outside the frame takes the nearest edge pixel's value (so the detector's kernels
// see no artificial edge) and is marked 0 in `valid`; every other pixel is 255.

#include <Eigen/Core>

#include "daasim/core/image.h"

namespace daasim::stabilize {

// out(u, v) = src(u - tx, v - ty): the content moves by (+tx, +ty). The sub-pixel weights
// are the same for every pixel (1/256 px steps), so the interior is a fixed-point
// four-tap blend of two source rows. Returns the number of invalid pixels.
int WarpTranslate(const Image8& src, double tx, double ty, Image8* out, Image8* valid);

// out(p) = src(H_src_from_out * p) (homogeneous pixels, bilinear). The map is exact every
// 64 output pixels of a row and linear in between; positions are rounded to 1/256 px and
// blended in 16-bit fixed point (within 1 DN of the exact bilinear value), 16 pixels at a
// time with contiguous loads. Pixels within a pixel of the frame edge or outside it are
// sampled one by one with the exact map. Returns the number of invalid pixels.
int WarpHomography(const Image8& src, const Eigen::Matrix3d& H_src_from_out, Image8* out,
                   Image8* valid);

namespace internal {
// WarpHomography on its portable path alone, the one a build without AVX2 runs (the same
// values: the SIMD lanes compute its 16-bit arithmetic); for the test that compares the
// two in a build with AVX2.
int WarpHomographyScalar(const Image8& src, const Eigen::Matrix3d& H_src_from_out, Image8* out,
                         Image8* valid);
}  // namespace internal

}  // namespace daasim::stabilize
