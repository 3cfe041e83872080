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

int WarpHomography(const Image8& src, const Eigen::Matrix3d& H, Image8* out, Image8* valid) {
  PrepareOutputs(src, out, valid);
  const int w = src.width(), h = src.height();
  if (src.empty()) return 0;
  constexpr int kRun = 16;
  const float h00 = H(0, 0), h10 = H(1, 0), h20 = H(2, 0);
  int invalid = 0;
  alignas(64) float sx[kRun], sy[kRun];
  alignas(64) int ix[kRun], iy[kRun];
  for (int r = 0; r < h; ++r) {
    // Row constants in double: the per-pixel terms stay small, so float keeps ~1e-4 px.
    const float bx = H(0, 1) * r + H(0, 2), by = H(1, 1) * r + H(1, 2), bz = H(2, 1) * r + H(2, 2);
    uint8_t* o = out->row(r);
    uint8_t* m = valid->row(r);
    for (int c0 = 0; c0 < w; c0 += kRun) {
      const int n = std::min(kRun, w - c0);
#pragma omp simd
      for (int l = 0; l < kRun; ++l) {
        const float u = static_cast<float>(c0 + l);
        const float inv = 1.0f / (h20 * u + bz);
        sx[l] = (h00 * u + bx) * inv;
        sy[l] = (h10 * u + by) * inv;
        ix[l] = static_cast<int>(std::floor(sx[l]));
        iy[l] = static_cast<int>(std::floor(sy[l]));
      }
      // Fast run: one source row pair, consecutive columns, all taps inside.
      bool fast =
          n == kRun && ix[0] >= 0 && iy[0] >= 0 && iy[0] + 1 <= h - 1 && ix[0] + kRun <= w - 1;
      for (int l = 1; l < kRun && fast; ++l) fast = iy[l] == iy[0] && ix[l] == ix[0] + l;
      if (fast) {
        const uint8_t* a = src.row(iy[0]) + ix[0];
        const uint8_t* b = a + w;
#pragma omp simd
        for (int l = 0; l < kRun; ++l) {
          const float fx = sx[l] - static_cast<float>(ix[0] + l);
          const float fy = sy[l] - static_cast<float>(iy[0]);
          const float top = a[l] + fx * (static_cast<float>(a[l + 1]) - a[l]);
          const float bot = b[l] + fx * (static_cast<float>(b[l + 1]) - b[l]);
          o[c0 + l] = static_cast<uint8_t>(top + fy * (bot - top) + 0.5f);
          m[c0 + l] = 255;
        }
        continue;
      }
      for (int l = 0; l < n; ++l) {
        // Recompute in double at the border so the inside test is exact for integer maps.
        const double u = c0 + l;
        const double z = H(2, 0) * u + H(2, 1) * r + H(2, 2);
        const double px = (H(0, 0) * u + H(0, 1) * r + H(0, 2)) / z;
        const double py = (H(1, 0) * u + H(1, 1) * r + H(1, 2)) / z;
        o[c0 + l] = SampleClamped(src, px, py);
        const bool in = Inside(px, w) && Inside(py, h);
        m[c0 + l] = in ? 255 : 0;
        invalid += in ? 0 : 1;
      }
    }
  }
  return invalid;
}

}  // namespace daasim::stabilize
