#include "daasim/stabilize/texture.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "cv_view.h"

namespace daasim::stabilize {

void TextureMap::Compute(const Image8& frame, int tile_px) {
  DAASIM_CHECK(tile_px % (2 * kReduce) == 0 && tile_px > 0);
  width_ = frame.width();
  height_ = frame.height();
  tile_px_ = tile_px;
  cv::resize(internal::View(frame), reduced_, cv::Size(width_ / kReduce, height_ / kReduce), 0, 0,
             cv::INTER_AREA);
  tiles_x_ = width_ / tile_px;
  tiles_y_ = height_ / tile_px;
  const size_t n = static_cast<size_t>(tiles_x_) * tiles_y_;
  score_.assign(n, 0.0);
  sxx_.assign(n, 0.0);
  syy_.assign(n, 0.0);
  sxy_.assign(n, 0.0);
  const int rt = tile_px / kReduce;  // tile side in reduced px
  const int rw = reduced_.cols, rh = reduced_.rows;
  // Sobel / 8 (a smoothed central difference, DN per reduced px) at interior pixels.
  for (int r = 1; r < std::min(rh - 1, tiles_y_ * rt); ++r) {
    const uint8_t* up = reduced_.ptr<uint8_t>(r - 1);
    const uint8_t* mid = reduced_.ptr<uint8_t>(r);
    const uint8_t* dn = reduced_.ptr<uint8_t>(r + 1);
    const size_t trow = static_cast<size_t>(r / rt) * tiles_x_;
    for (int t = 0; t < tiles_x_; ++t) {
      int xx = 0, yy = 0, xy = 0;
      const int c_end = std::min((t + 1) * rt, rw - 1);
      for (int c = std::max(t * rt, 1); c < c_end; ++c) {
        const int gx =
            (up[c + 1] - up[c - 1]) + 2 * (mid[c + 1] - mid[c - 1]) + (dn[c + 1] - dn[c - 1]);
        const int gy = (dn[c - 1] - up[c - 1]) + 2 * (dn[c] - up[c]) + (dn[c + 1] - up[c + 1]);
        xx += gx * gx;
        yy += gy * gy;
        xy += gx * gy;
      }
      sxx_[trow + t] += xx;
      syy_[trow + t] += yy;
      sxy_[trow + t] += xy;
    }
  }
  const double norm = 1.0 / (64.0 * rt * rt);
  for (size_t i = 0; i < n; ++i) {
    const double a = sxx_[i] * norm, b = syy_[i] * norm, c = sxy_[i] * norm;
    score_[i] = 0.5 * (a + b) - std::sqrt(0.25 * (a - b) * (a - b) + c * c);
  }
}

void TextureMap::Best(int count, double min_texture, int margin_px, std::vector<Tile>* out) const {
  out->clear();
  const size_t n = score_.size();
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    return score_[a] > score_[b] || (score_[a] == score_[b] && a < b);
  });
  taken_.assign(n, 0);
  for (int i : order_) {
    if (static_cast<int>(out->size()) >= count || score_[i] < min_texture) break;
    const int tx = i % tiles_x_, ty = i / tiles_x_;
    const int x = tx * tile_px_, y = ty * tile_px_;
    if (x < margin_px || y < margin_px || x + tile_px_ > width_ - margin_px ||
        y + tile_px_ > height_ - margin_px)
      continue;
    bool touching = false;
    for (int dy = -1; dy <= 1 && !touching; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int ax = tx + dx, ay = ty + dy;
        if (ax >= 0 && ay >= 0 && ax < tiles_x_ && ay < tiles_y_ && taken_[ay * tiles_x_ + ax]) {
          touching = true;
          break;
        }
      }
    }
    if (touching) continue;
    taken_[i] = 1;
    out->push_back({x, y, score_[i]});
  }
}

}  // namespace daasim::stabilize
