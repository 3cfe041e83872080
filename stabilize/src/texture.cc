#include "daasim/stabilize/texture.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <opencv2/imgproc.hpp>
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "cv_view.h"

namespace daasim::stabilize {

namespace {

// cv::resize INTER_AREA by 4 in both directions, bit for bit (its integer-scale path: the
// 16-pixel sum times 1/16f, rounded half to even), in one pass over the frame that also
// copies it to `copy` (the same size) when kCopy.
template <bool kCopy>
void Reduce4(const Image8& frame, cv::Mat* reduced, Image8* copy) {
  const int w = frame.width(), rw = w / 4, rh = frame.height() / 4;
  reduced->create(rh, rw, CV_8UC1);
  for (int r = 0; r < rh; ++r) {
    const uint8_t* p[4] = {frame.row(4 * r), frame.row(4 * r + 1), frame.row(4 * r + 2),
                           frame.row(4 * r + 3)};
    uint8_t* q[4] = {};
    if constexpr (kCopy) {
      for (int k = 0; k < 4; ++k) q[k] = copy->row(4 * r + k);
    }
    uint8_t* d = reduced->ptr<uint8_t>(r);
    int c = 0;
#if defined(__AVX2__)
    // 32 pixels of each row -> 8 sums of 4 (maddubs, madd keep the order within a lane).
    const __m256i ones8 = _mm256_set1_epi8(1), ones16 = _mm256_set1_epi16(1);
    const __m256 sixteenth = _mm256_set1_ps(1.0f / 16);
    for (; c + 32 <= w; c += 32) {
      __m256i sum = _mm256_setzero_si256();
      for (int k = 0; k < 4; ++k) {
        const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p[k] + c));
        if constexpr (kCopy) _mm256_storeu_si256(reinterpret_cast<__m256i*>(q[k] + c), b);
        sum = _mm256_add_epi32(sum, _mm256_madd_epi16(_mm256_maddubs_epi16(b, ones8), ones16));
      }
      // The default rounding mode is OpenCV's cvRound: to nearest, ties to even.
      const __m256i v = _mm256_cvtps_epi32(_mm256_mul_ps(_mm256_cvtepi32_ps(sum), sixteenth));
      const __m128i v16 =
          _mm_packus_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(d + c / 4), _mm_packus_epi16(v16, v16));
    }
#endif
    for (; c / 4 < rw; c += 4) {
      int s = 0;
      for (int k = 0; k < 4; ++k) {
        s += p[k][c] + p[k][c + 1] + p[k][c + 2] + p[k][c + 3];
        if constexpr (kCopy) std::memcpy(q[k] + c, p[k] + c, 4);
      }
      const int quotient = s >> 4, rem = s & 15;
      d[c / 4] = static_cast<uint8_t>(quotient + (rem > 8 || (rem == 8 && (quotient & 1))));
    }
  }
}

// One reduced row's Sobel products at columns [1, c_last). The pointers do not alias
// (restrict), so the loop vectorises; the products are exact integers.
void GradientProducts(const uint8_t* __restrict up, const uint8_t* __restrict mid,
                      const uint8_t* __restrict dn, int c_last, int32_t* __restrict pxx,
                      int32_t* __restrict pyy, int32_t* __restrict pxy) {
  for (int c = 1; c < c_last; ++c) {
    const int32_t gx =
        (up[c + 1] - up[c - 1]) + 2 * (mid[c + 1] - mid[c - 1]) + (dn[c + 1] - dn[c - 1]);
    const int32_t gy = (dn[c - 1] - up[c - 1]) + 2 * (dn[c] - up[c]) + (dn[c + 1] - up[c + 1]);
    pxx[c] = gx * gx;
    pyy[c] = gy * gy;
    pxy[c] = gx * gy;
  }
}

}  // namespace

void TextureMap::Compute(const Image8& frame, int tile_px, Image8* copy) {
  DAASIM_CHECK(tile_px % (2 * kReduce) == 0 && tile_px > 0 && copy != &frame);
  width_ = frame.width();
  height_ = frame.height();
  tile_px_ = tile_px;
  static_assert(kReduce == 4);
  if (width_ % kReduce == 0 && height_ % kReduce == 0) {
    if (copy == nullptr) {
      Reduce4<false>(frame, &reduced_, nullptr);
    } else {
      if (!copy->SameSize(frame)) copy->Resize(width_, height_);
      Reduce4<true>(frame, &reduced_, copy);
    }
  } else {
    cv::resize(internal::View(frame), reduced_, cv::Size(width_ / kReduce, height_ / kReduce), 0, 0,
               cv::INTER_AREA);
    if (copy != nullptr) *copy = frame;
  }
  tiles_x_ = width_ / tile_px;
  tiles_y_ = height_ / tile_px;
  const size_t n = static_cast<size_t>(tiles_x_) * tiles_y_;
  score_.assign(n, 0.0);
  sxx_.assign(n, 0.0);
  syy_.assign(n, 0.0);
  sxy_.assign(n, 0.0);
  const int rt = tile_px / kReduce;  // tile side in reduced px
  const int rw = reduced_.cols, rh = reduced_.rows;
  // Sobel / 8 (a smoothed central difference, DN per reduced px) at interior pixels: per
  // row the products in a row buffer (vectorised), then summed per tile (integer sums, so
  // the order does not matter).
  gxx_.resize(rw);
  gyy_.resize(rw);
  gxy_.resize(rw);
  const int c_last = std::min(rw - 1, tiles_x_ * rt);  // columns [1, c_last)
  for (int r = 1; r < std::min(rh - 1, tiles_y_ * rt); ++r) {
    GradientProducts(reduced_.ptr<uint8_t>(r - 1), reduced_.ptr<uint8_t>(r),
                     reduced_.ptr<uint8_t>(r + 1), c_last, gxx_.data(), gyy_.data(), gxy_.data());
    const int32_t* pxx = gxx_.data();
    const int32_t* pyy = gyy_.data();
    const int32_t* pxy = gxy_.data();
    const size_t trow = static_cast<size_t>(r / rt) * tiles_x_;
    for (int t = 0; t < tiles_x_; ++t) {
      int xx = 0, yy = 0, xy = 0;
      const int c_end = std::min((t + 1) * rt, c_last);
      for (int c = std::max(t * rt, 1); c < c_end; ++c) {
        xx += pxx[c];
        yy += pyy[c];
        xy += pxy[c];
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
