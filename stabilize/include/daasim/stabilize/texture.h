#pragma once
// Where a frame has texture that pins a translation down in both directions: the smaller
// eigenvalue of the structure tensor per square tile, measured on a 4x-reduced copy (area
// average, so sensor noise is 4x weaker there and the score separates texture from noise).
// A flat or smoothly graded sky, or a single straight edge, scores at the noise level.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "daasim/core/image.h"

namespace daasim::stabilize {

struct Tile {
  int x = 0, y = 0;    // top-left, full-resolution px
  double texture = 0;  // smaller structure-tensor eigenvalue, DN^2 per reduced pixel
};

class TextureMap {
 public:
  static constexpr int kReduce = 4;
  // tile_px: a multiple of 8. Reuses its buffers across frames of one size. copy: when
  // given, receives the frame, written in the same pass that reads it for the reduction.
  void Compute(const Image8& frame, int tile_px, Image8* copy = nullptr);
  // The reduced frame (width/4 x height/4, CV_8UC1).
  const cv::Mat& reduced() const { return reduced_; }
  int tile_px() const { return tile_px_; }
  int tiles_x() const { return tiles_x_; }
  int tiles_y() const { return tiles_y_; }
  double score(int tx, int ty) const { return score_[static_cast<size_t>(ty) * tiles_x_ + tx]; }
  // Up to `count` tiles with score >= min_texture, best first, no two touching (8-neighbours),
  // each at least margin_px inside the frame.
  void Best(int count, double min_texture, int margin_px, std::vector<Tile>* out) const;

 private:
  cv::Mat reduced_;
  int tile_px_ = 0, tiles_x_ = 0, tiles_y_ = 0, width_ = 0, height_ = 0;
  std::vector<double> score_, sxx_, syy_, sxy_;
  std::vector<int32_t> gxx_, gyy_, gxy_;  // one row's gradient products
  mutable std::vector<int> order_;
  mutable std::vector<char> taken_;
};

}  // namespace daasim::stabilize
