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

// out(p) = src(H_src_from_out * p) (homogeneous pixels). A near-identity H (a roll of at
// most 1/64 rad, positive depth over the frame: every stabiliser correction) takes two
// 1-D passes: each output row's preimage is a line y = alpha + beta * x in the source;
// pass A samples every source column vertically on that line, pass B that row buffer
// horizontally at the exact column x(u) (the map exact every 64 pixels, linear in
// between), positions rounded to 1/256 px, 16-bit fixed point, 64 pixels a block with
// contiguous loads. The position is exact; the value differs from 2-D bilinear only in
// that the two columns are sampled on the line, |beta| * (x0 - X) off the bilinear's row:
// within 1 DN on natural texture, ≈ 2-3 DN at most on uniform noise (the worst case,
// measured: warp_test TwoPassStaysCloseToBilinear and
// TwoPassLastBlockOfAnyWidthIsAsCloseAsTheOthers). Pixels outside
// the frame: above or below, the edge row at the clamped column; left or right, the edge column
// where the row's preimage line leaves the frame (both continuous at the valid boundary). The valid
// mask is exact (one interval per row, solved from H). Any other H: one pass of 2-D
// bilinear blends, exact every 64 output pixels of a row and linear in between, within
// 1 DN of the exact bilinear value, border pixels sampled one by one with the exact map
// (clamped 2-D position). Returns the number of invalid pixels.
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
