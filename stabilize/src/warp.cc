#include "daasim/stabilize/warp.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace daasim::stabilize {
namespace {

// Positions this close outside the frame still count as inside (float round-off of an
// exact integer mapping).
constexpr double kEdgeTolerance = 1e-3;

bool Inside(double s, int n) { return s >= -kEdgeTolerance && s <= n - 1 + kEdgeTolerance; }

// Bilinear sample with clamped taps (the border fill).
uint8_t SampleClamped(const Image8& src, double sx, double sy) {
  const int w = src.width(), h = src.height();
  sx = std::clamp(sx, 0.0, w - 1.0);
  sy = std::clamp(sy, 0.0, h - 1.0);
  const int x0 = std::min(static_cast<int>(sx), w - 1), y0 = std::min(static_cast<int>(sy), h - 1);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const double fx = sx - x0, fy = sy - y0;
  const double top = src.at(y0, x0) + fx * (src.at(y0, x1) - src.at(y0, x0));
  const double bot = src.at(y1, x0) + fx * (src.at(y1, x1) - src.at(y1, x0));
  return static_cast<uint8_t>(std::lround(top + fy * (bot - top)));
}

void PrepareOutputs(const Image8& src, Image8* out, Image8* valid) {
  DAASIM_CHECK(out != nullptr && valid != nullptr && out != &src && valid != &src);
  if (!out->SameSize(src)) out->Resize(src.width(), src.height());
  if (!valid->SameSize(src)) valid->Resize(src.width(), src.height());
}

// Splits a shift into an integer source offset and a weight of the next tap in 1/256
// steps: sample position = index + offset + frac / 256.
void SplitShift(double s, int* offset, int* frac) {
  double f = std::floor(s);
  int q = static_cast<int>(std::lround((s - f) * 256.0));
  if (q == 256) {
    q = 0;
    f += 1;
  }
  *offset = static_cast<int>(f);
  *frac = q;
}

}  // namespace

int WarpTranslate(const Image8& src, double tx, double ty, Image8* out, Image8* valid) {
  PrepareOutputs(src, out, valid);
  const int w = src.width(), h = src.height();
  if (src.empty()) return 0;
  int ox, ax, oy, ay;
  SplitShift(-tx, &ox, &ax);
  SplitShift(-ty, &oy, &ay);
  // Columns whose taps (c + ox, and c + ox + 1 when ax > 0) are inside: [clo, chi).
  const int clo = std::clamp(-ox, 0, w);
  const int chi = std::clamp(w - ox - (ax > 0 ? 1 : 0), clo, w);
  const uint32_t wx1 = ax, wx0 = 256 - ax, wy1 = ay, wy0 = 256 - ay;
  int invalid = 0;
  for (int r = 0; r < h; ++r) {
    const int y0 = r + oy;
    const bool row_inside = y0 >= 0 && y0 + (ay > 0 ? 1 : 0) <= h - 1;
    uint8_t* o = out->row(r);
    uint8_t* m = valid->row(r);
    if (!row_inside || clo >= chi) {
      for (int c = 0; c < w; ++c) o[c] = SampleClamped(src, c + ox + ax / 256.0, y0 + ay / 256.0);
      std::fill(m, m + w, uint8_t{0});
      invalid += w;
      continue;
    }
    const uint8_t* a = src.row(y0) + ox;
    const uint8_t* b = src.row(std::min(y0 + 1, h - 1)) + ox;
    // The taps at c + 1 are read only with a nonzero weight: keep the last interior
    // column's read inside the row when ax == 0.
    const int xs = ax > 0 ? 1 : 0;
#pragma omp simd
    for (int c = clo; c < chi; ++c) {
      const uint32_t top = wx0 * a[c] + wx1 * a[c + xs];
      const uint32_t bot = wx0 * b[c] + wx1 * b[c + xs];
      o[c] = static_cast<uint8_t>((wy0 * top + wy1 * bot + 32768u) >> 16);
    }
    std::fill(m + clo, m + chi, uint8_t{255});
    for (int c = 0; c < clo; ++c) o[c] = SampleClamped(src, c + ox + ax / 256.0, y0 + ay / 256.0);
    for (int c = chi; c < w; ++c) o[c] = SampleClamped(src, c + ox + ax / 256.0, y0 + ay / 256.0);
    std::fill(m, m + clo, uint8_t{0});
    std::fill(m + chi, m + w, uint8_t{0});
    invalid += w - (chi - clo);
  }
  return invalid;
}

namespace {

// One run of output pixels o[0..n) whose taps are a[j], a[j+1] (row y) and b[j], b[j+1]
// (row y+1), with sub-pixel weights linear in j (fixed point: positions in 1/65536 px,
// weights in 1/256). fx, fy may leave [0, 1] by round-off only; they are clamped.
void BlendRun(const uint8_t* __restrict a, const uint8_t* __restrict b, uint8_t* __restrict o,
              uint8_t* __restrict m, int n, double fx0, double dfx, double fy0, double dfy) {
  const int32_t qx0 = static_cast<int32_t>(std::lround(fx0 * 65536)),
                qdx = static_cast<int32_t>(std::lround(dfx * 65536)),
                qy0 = static_cast<int32_t>(std::lround(fy0 * 65536)),
                qdy = static_cast<int32_t>(std::lround(dfy * 65536));
#pragma omp simd
  for (int j = 0; j < n; ++j) {
    const int32_t wx = std::clamp((qx0 + j * qdx + 128) >> 8, 0, 256);
    const int32_t wy = std::clamp((qy0 + j * qdy + 128) >> 8, 0, 256);
    const int32_t top = (256 - wx) * a[j] + wx * a[j + 1];
    const int32_t bot = (256 - wx) * b[j] + wx * b[j + 1];
    o[j] = static_cast<uint8_t>(((256 - wy) * top + wy * bot + 32768) >> 16);
    m[j] = 255;
  }
}

// The first l > l0 (or `limit`) at which floor(v0 + l * dv) leaves `base`.
int RunEnd(double v0, double dv, double base, int l0, int limit) {
  double l;
  if (dv > 1e-12) {
    l = std::ceil((base + 1 - v0) / dv);
  } else if (dv < -1e-12) {
    l = std::floor((base - v0) / dv) + 1;
  } else {
    return limit;
  }
  return static_cast<int>(std::clamp(l, l0 + 1.0, static_cast<double>(limit)));
}

}  // namespace

int WarpHomography(const Image8& src, const Eigen::Matrix3d& H, Image8* out, Image8* valid) {
  PrepareOutputs(src, out, valid);
  const int w = src.width(), h = src.height();
  if (src.empty()) return 0;
  // The map is evaluated exactly every kRun pixels and linearly in between: its bend over
  // a run is ~ theta / f * kRun^2 / 4 px for a rotation theta (0.01 px at 0.01 rad, ~10 px).
  constexpr int kRun = 64;
  const auto map = [&](double u, double v, double* x, double* y) {
    const double z = H(2, 0) * u + H(2, 1) * v + H(2, 2);
    *x = (H(0, 0) * u + H(0, 1) * v + H(0, 2)) / z;
    *y = (H(1, 0) * u + H(1, 1) * v + H(1, 2)) / z;
  };
  int invalid = 0;
  for (int r = 0; r < h; ++r) {
    uint8_t* o = out->row(r);
    uint8_t* m = valid->row(r);
    for (int c0 = 0; c0 < w; c0 += kRun) {
      const int n = std::min(kRun, w - c0);
      double sx0, sy0, sx1, sy1;
      map(c0, r, &sx0, &sy0);
      map(c0 + n - 1, r, &sx1, &sy1);
      const double dsx = n > 1 ? (sx1 - sx0) / (n - 1) : 1, dsy = n > 1 ? (sy1 - sy0) / (n - 1) : 0;
      // Split into sub-runs with one source row pair and consecutive source columns.
      for (int l = 0; l < n;) {
        const double px = sx0 + l * dsx, py = sy0 + l * dsy;
        const double yb = std::floor(py), xb = std::floor(px) - l;  // x base relative to l
        const int e = std::min(RunEnd(sy0, dsy, yb, l, n), RunEnd(sx0 - 0.0, dsx - 1, xb, l, n));
        const int x_first = static_cast<int>(xb) + l, x_last = static_cast<int>(xb) + e - 1;
        if (yb >= 0 && yb + 1 <= h - 1 && x_first >= 0 && x_last + 1 <= w - 1) {
          const uint8_t* a = src.row(static_cast<int>(yb)) + x_first;
          BlendRun(a, a + w, o + c0 + l, m + c0 + l, e - l, px - std::floor(px), dsx - 1, py - yb,
                   dsy);
        } else {
          for (int j = l; j < e; ++j) {
            // The border: exact map, clamped taps.
            double x, y;
            map(c0 + j, r, &x, &y);
            o[c0 + j] = SampleClamped(src, x, y);
            const bool in = Inside(x, w) && Inside(y, h);
            m[c0 + j] = in ? 255 : 0;
            invalid += in ? 0 : 1;
          }
        }
        l = e;
      }
    }
  }
  return invalid;
}

}  // namespace daasim::stabilize
