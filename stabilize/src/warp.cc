#include "daasim/stabilize/warp.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace daasim::stabilize {
namespace {

// Positions this close outside the frame still count as inside (float round-off of an
// exact integer mapping).
constexpr double kEdgeTolerance = 1e-3;

bool Inside(double s, int n) { return s >= -kEdgeTolerance && s <= n - 1 + kEdgeTolerance; }

// Bilinear sample with clamped taps (the border fill).
inline uint8_t SampleClamped(const Image8& src, double sx, double sy) {
  const int w = src.width(), h = src.height();
  // A non-finite position (a degenerate homography) samples the corner: clamp passes NaN
  // through, and NaN cast to int is undefined.
  if (!std::isfinite(sx) || !std::isfinite(sy)) sx = sy = 0;
  sx = std::clamp(sx, 0.0, w - 1.0);
  sy = std::clamp(sy, 0.0, h - 1.0);
  const int x0 = std::min(static_cast<int>(sx), w - 1), y0 = std::min(static_cast<int>(sy), h - 1);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const double fx = sx - x0, fy = sy - y0;
  const double top = src.at(y0, x0) + fx * (src.at(y0, x1) - src.at(y0, x0));
  const double bot = src.at(y1, x0) + fx * (src.at(y1, x1) - src.at(y1, x0));
  // v >= 0: the same as std::lround, without the library call.
  return static_cast<uint8_t>(top + fy * (bot - top) + 0.5);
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
  // Columns whose taps (c + ox, and c + ox + 1 when ax > 0) are inside: [clo, chi). The
  // others clamp to column 0 (left) or w - 1 (right), where the horizontal weight is 0.
  const int clo = std::clamp(-ox, 0, w);
  const int chi = std::clamp(w - ox - (ax > 0 ? 1 : 0), clo, w);
  // The taps at c + 1 are read only with a nonzero weight: keep the last interior
  // column's read inside the row when ax == 0.
  const int xs = ax > 0 ? 1 : 0;
  // o[c] for c in [0, n): the four-tap blend (exact integers) of a[c], a[c + xs] and
  // b[c], b[c + xs] with weights (256 - ax, ax) x (256 - wy, wy), rounded half up.
  const auto blend = [ax, xs](const uint8_t* __restrict a, const uint8_t* __restrict b,
                              uint8_t* __restrict o, int n, int wy) {
    const uint32_t wx1 = ax, wx0 = 256 - ax, wy1 = wy, wy0 = 256 - wy;
    int c = 0;
#if defined(__AVX2__)
    if (n >= 16) {
      // 16-bit lanes: top = wx0 * a + wx1 * a1 <= 65280 is exact; biased by -32768 it is a
      // signed 16-bit value, so the vertical blend is one madd of (top, bot) pairs, the
      // bias added back as 32768 * 256.
      const __m256i vx0 = _mm256_set1_epi16(static_cast<int16_t>(wx0));
      const __m256i vx1 = _mm256_set1_epi16(static_cast<int16_t>(wx1));
      const __m256i vy = _mm256_set1_epi32(static_cast<int32_t>((wy1 << 16) | wy0));
      const __m256i bias = _mm256_set1_epi16(INT16_MIN);
      const __m256i round = _mm256_set1_epi32(32768 * 256 + 32768);
      const auto load = [](const uint8_t* p) {
        return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
      };
      const auto block = [&](int at) {
        const __m256i top =
            _mm256_xor_si256(_mm256_add_epi16(_mm256_mullo_epi16(load(a + at), vx0),
                                              _mm256_mullo_epi16(load(a + at + xs), vx1)),
                             bias);
        const __m256i bot =
            _mm256_xor_si256(_mm256_add_epi16(_mm256_mullo_epi16(load(b + at), vx0),
                                              _mm256_mullo_epi16(load(b + at + xs), vx1)),
                             bias);
        const __m256i lo = _mm256_srli_epi32(
            _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpacklo_epi16(top, bot), vy), round), 16);
        const __m256i hi = _mm256_srli_epi32(
            _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpackhi_epi16(top, bot), vy), round), 16);
        const __m256i r = _mm256_packus_epi32(lo, hi);  // back in pixel order per lane
        _mm_storeu_si128(
            reinterpret_cast<__m128i*>(o + at),
            _mm_packus_epi16(_mm256_castsi256_si128(r), _mm256_extracti128_si256(r, 1)));
      };
      for (; c + 16 <= n; c += 16) block(c);
      // The tail as one more block ending at n (its overlap recomputes the same values).
      if (c < n) block(n - 16);
      return;
    }
#endif
    for (; c < n; ++c) {
      const uint32_t top = wx0 * a[c] + wx1 * a[c + xs];
      const uint32_t bot = wx0 * b[c] + wx1 * b[c + xs];
      o[c] = static_cast<uint8_t>((wy0 * top + wy1 * bot + 32768u) >> 16);
    }
  };
  int invalid = 0;
  for (int r = 0; r < h; ++r) {
    const int y0 = r + oy;
    const bool row_inside = y0 >= 0 && y0 + (ay > 0 ? 1 : 0) <= h - 1;
    // A row outside clamps to row 0 or h - 1, where the vertical weight is 0.
    const int ya = row_inside ? y0 : (y0 < 0 ? 0 : h - 1);
    const int yb = row_inside ? std::min(y0 + 1, h - 1) : ya;
    const int wy = row_inside ? ay : 0;
    const uint8_t* a = src.row(ya);
    const uint8_t* b = src.row(yb);
    uint8_t* o = out->row(r);
    uint8_t* m = valid->row(r);
    if (clo < chi) blend(a + ox + clo, b + ox + clo, o + clo, chi - clo, wy);
    // The clamped columns all hold one value per side.
    const auto edge = [&](int x) {
      return static_cast<uint8_t>(((256 - wy) * a[x] + wy * b[x] + 128) >> 8);
    };
    if (clo > 0) std::memset(o, edge(0), clo);
    if (chi < w) std::memset(o + chi, edge(w - 1), w - chi);
    if (row_inside && clo < chi) {
      std::memset(m, 0, clo);
      std::memset(m + clo, 255, chi - clo);
      std::memset(m + chi, 0, w - chi);
      invalid += w - (chi - clo);
    } else {
      std::memset(m, 0, w);
      invalid += w;
    }
  }
  return invalid;
}

namespace {

// The homography warp's fixed point. A source position is X / 65536 px; it is rounded to
// 1/256 px, so with L = X + 128 the integer tap is L >> 16 and the weight of the next tap
// is (L >> 8) & 255. Within a run (one source row pair, consecutive source columns)
// u = L - 65536 * tap lies in [0, 65536), so it and its per-pixel step fit 16-bit lanes
// (modular arithmetic: the true value is always in range).
constexpr int64_t kOne = 65536;

// Steps s >= 1 until floor((L + s * E) / 65536) differs from floor(L / 65536).
int64_t StepsToChange(int64_t L, int64_t E) {
  if (E == 0) return INT64_MAX;
  const int64_t k = L >> 16;  // floor(L / 65536) (arithmetic shift)
  if (E > 0) return ((k + 1) * kOne - L + E - 1) / E;
  return (L - k * kOne + 1 - E - 1) / -E;
}

// One output pixel from taps a[0], a[1] (source row y) and b[0], b[1] (row y + 1);
// u, v: the run-relative fixed-point positions. The arithmetic is 16-bit (the SIMD lanes
// compute exactly this): the horizontal blend exact in 1/256 DN, halved to 15 bits, the
// vertical one rounded like _mm256_mulhrs_epi16.
inline uint8_t BlendOne(const uint8_t* a, const uint8_t* b, uint16_t u, uint16_t v) {
  const int wx = u >> 8, wy = v >> 8;
  const int top = ((a[0] << 8) + wx * (a[1] - a[0])) >> 1;  // [0, 32640]
  const int bot = ((b[0] << 8) + wx * (b[1] - b[0])) >> 1;
  const int m = ((bot - top) * (wy << 7) + 16384) >> 15;
  return static_cast<uint8_t>((top + m + 64) >> 7);
}

#if defined(__AVX2__)
__m128i Load16(const uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }

// BlendOne for 16 pixels: taps a0, a1 (row y), b0, b1 (row y + 1) as bytes, positions u, v.
__m128i Blend16(__m128i a0b, __m128i a1b, __m128i b0b, __m128i b1b, __m256i u, __m256i v) {
  const __m256i wx = _mm256_srli_epi16(u, 8);
  const __m256i wy7 = _mm256_slli_epi16(_mm256_srli_epi16(v, 8), 7);
  const __m256i a0 = _mm256_cvtepu8_epi16(a0b), a1 = _mm256_cvtepu8_epi16(a1b);
  const __m256i b0 = _mm256_cvtepu8_epi16(b0b), b1 = _mm256_cvtepu8_epi16(b1b);
  const __m256i top = _mm256_srli_epi16(
      _mm256_add_epi16(_mm256_slli_epi16(a0, 8), _mm256_mullo_epi16(wx, _mm256_sub_epi16(a1, a0))),
      1);
  const __m256i bot = _mm256_srli_epi16(
      _mm256_add_epi16(_mm256_slli_epi16(b0, 8), _mm256_mullo_epi16(wx, _mm256_sub_epi16(b1, b0))),
      1);
  const __m256i m = _mm256_mulhrs_epi16(_mm256_sub_epi16(bot, top), wy7);
  const __m256i r =
      _mm256_srli_epi16(_mm256_add_epi16(_mm256_add_epi16(top, m), _mm256_set1_epi16(64)), 7);
  return _mm_packus_epi16(_mm256_castsi256_si128(r), _mm256_extracti128_si256(r, 1));
}

const __m256i kIota16 = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);

// p0 + k * dp for the 16 lanes k = at .. at + 15 (mod 2^16).
__m256i Positions16(int at, uint16_t p0, uint16_t dp) {
  return _mm256_add_epi16(
      _mm256_set1_epi16(static_cast<int16_t>(p0 + static_cast<uint16_t>(at * dp))),
      _mm256_mullo_epi16(kIota16, _mm256_set1_epi16(static_cast<int16_t>(dp))));
}
#endif

// Output pixels o[0..n) of one run: pixel j has taps a[j], a[j+1], b[j], b[j+1] and
// positions u0 + j * du, v0 + j * dv (mod 2^16). kSimd: 16 pixels at a time where the build
// has AVX2 (the same values as BlendOne's).
template <bool kSimd>
void BlendRun(const uint8_t* __restrict a, const uint8_t* __restrict b, uint8_t* __restrict o,
              int n, uint16_t u0, uint16_t du, uint16_t v0, uint16_t dv) {
  int j = 0;
#if defined(__AVX2__)
  if (kSimd && n >= 16) {
    const auto block = [&](int at) {
      const __m128i r =
          Blend16(Load16(a + at), Load16(a + at + 1), Load16(b + at), Load16(b + at + 1),
                  Positions16(at, u0, du), Positions16(at, v0, dv));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(o + at), r);
    };
    for (; j + 16 <= n; j += 16) block(j);
    // The tail as one more block ending at n (its overlap recomputes the same values).
    if (j < n) block(n - 16);
    return;
  }
#endif
  for (; j < n; ++j) {
    o[j] = BlendOne(a + j, b + j, static_cast<uint16_t>(u0 + j * du),
                    static_cast<uint16_t>(v0 + j * dv));
  }
}

// A whole segment o[0..n) (n a multiple of 16) whose tap column minus j and tap row each
// change at most once: column (base + sx(j)) + j, row (p0's row) + sy(j), where sx(j) is 1
// from pixel jx on (or before jx when flip_x) and 0 elsewhere, likewise sy. The rows and
// columns are picked per pixel, so the segment needs no splitting into runs (the same
// values as BlendRun on each run).
template <bool kSimd, bool kSelX, bool kSelY>
void BlendSegment(const uint8_t* p0, ptrdiff_t stride, uint8_t* __restrict o, int n, uint16_t u0,
                  uint16_t du, uint16_t v0, uint16_t dv, int jx, bool flip_x, int jy, bool flip_y) {
#if defined(__AVX2__)
  if constexpr (kSimd) {
    const __m256i fx = _mm256_set1_epi16(flip_x ? -1 : 0), fy = _mm256_set1_epi16(flip_y ? -1 : 0);
    const __m256i ex = _mm256_set1_epi16(static_cast<int16_t>(jx - 1)),
                  ey = _mm256_set1_epi16(static_cast<int16_t>(jy - 1));
    const auto bytes = [](__m256i m16) {
      return _mm_packs_epi16(_mm256_castsi256_si128(m16), _mm256_extracti128_si256(m16, 1));
    };
    for (int at = 0; at < n; at += 16) {
      const __m256i J = _mm256_add_epi16(kIota16, _mm256_set1_epi16(static_cast<int16_t>(at)));
      __m128i mx = _mm_setzero_si128(), my = _mm_setzero_si128();
      if constexpr (kSelX) mx = bytes(_mm256_xor_si256(_mm256_cmpgt_epi16(J, ex), fx));
      if constexpr (kSelY) my = bytes(_mm256_xor_si256(_mm256_cmpgt_epi16(J, ey), fy));
      const auto taps = [&](const uint8_t* row, __m128i* t0, __m128i* t1) {
        const __m128i l0 = Load16(row + at), l1 = Load16(row + at + 1);
        if constexpr (kSelX) {
          const __m128i l2 = Load16(row + at + 2);
          *t0 = _mm_blendv_epi8(l0, l1, mx);
          *t1 = _mm_blendv_epi8(l1, l2, mx);
        } else {
          *t0 = l0;
          *t1 = l1;
        }
      };
      __m128i a0, a1, b0, b1;
      taps(p0, &a0, &a1);
      taps(p0 + stride, &b0, &b1);
      if constexpr (kSelY) {
        __m128i c0, c1;
        taps(p0 + 2 * stride, &c0, &c1);
        a0 = _mm_blendv_epi8(a0, b0, my);
        a1 = _mm_blendv_epi8(a1, b1, my);
        b0 = _mm_blendv_epi8(b0, c0, my);
        b1 = _mm_blendv_epi8(b1, c1, my);
      }
      _mm_storeu_si128(reinterpret_cast<__m128i*>(o + at),
                       Blend16(a0, a1, b0, b1, Positions16(at, u0, du), Positions16(at, v0, dv)));
    }
    return;
  }
#endif
  for (int j = 0; j < n; ++j) {
    const int sx = kSelX ? ((j >= jx) != flip_x) : 0, sy = kSelY ? ((j >= jy) != flip_y) : 0;
    const uint8_t* a = p0 + sy * stride + j + sx;
    o[j] = BlendOne(a, a + stride, static_cast<uint16_t>(u0 + j * du),
                    static_cast<uint16_t>(v0 + j * dv));
  }
}

// WarpHomography with the SIMD blends (kSimd, where the build has AVX2) or without.
template <bool kSimd>
int WarpHomographyOn(const Image8& src, const Eigen::Matrix3d& H, Image8* out, Image8* valid) {
  PrepareOutputs(src, out, valid);
  const int w = src.width(), h = src.height();
  if (src.empty()) return 0;
  // The map is evaluated exactly every kRun pixels and linearly in between: its bend over
  // a run is ~ theta / f * kRun^2 / 4 px for a rotation theta (0.01 px at 0.01 rad, ~10 px).
  constexpr int kRun = 64;
  const auto map = [&](double u, double v, double* x, double* y) {
    const double iz = 1.0 / (H(2, 0) * u + H(2, 1) * v + H(2, 2));
    *x = (H(0, 0) * u + H(0, 1) * v + H(0, 2)) * iz;
    *y = (H(1, 0) * u + H(1, 1) * v + H(1, 2)) * iz;
  };
  // Positions beyond this (px) take the exact per-pixel path (no fixed-point overflow).
  const double limit = 4.0 * (w + h) + 1024;
  const auto fixed = [](double s) { return static_cast<int64_t>(std::floor(s * kOne + 0.5)); };
  int invalid = 0;
  // Output pixels c in [c_lo, c_hi) of row r one by one: the exact map, clamped taps.
  const auto exact = [&](int r, int c_lo, int c_hi) {
    uint8_t* o = out->row(r);
    uint8_t* m = valid->row(r);
    for (int c = c_lo; c < c_hi; ++c) {
      double x, y;
      map(c, r, &x, &y);
      o[c] = SampleClamped(src, x, y);
      const bool in = Inside(x, w) && Inside(y, h);
      m[c] = in ? 255 : 0;
      invalid += in ? 0 : 1;
    }
  };
  for (int r = 0; r < h; ++r) {
    uint8_t* o = out->row(r);
    std::fill(valid->row(r), valid->row(r) + w, uint8_t{255});
    double sx1, sy1;
    map(0, r, &sx1, &sy1);
    for (int c0 = 0; c0 < w; c0 += kRun) {
      const int n = std::min(kRun, w - c0);
      const double sx0 = sx1, sy0 = sy1;
      map(c0 + kRun, r, &sx1, &sy1);
      if (!(std::abs(sx0) < limit && std::abs(sy0) < limit && std::abs(sx1) < limit &&
            std::abs(sy1) < limit)) {
        exact(r, c0, c0 + n);
        continue;
      }
      // Pixel j of the segment: x = (X0 + j * DX) / 65536, likewise y.
      const int64_t X0 = fixed(sx0), Y0 = fixed(sy0);
      const int64_t DX = fixed((sx1 - sx0) / kRun), DY = fixed((sy1 - sy0) / kRun);
      // Lx(j) = X(j) + 128 - 65536 j: its integer part is the tap column minus j.
      const int64_t Ax = X0 + 128, Ex = DX - kOne, Ay = Y0 + 128;
      if (n % 16 == 0) {
        // A full segment inside the frame (one pixel margin) whose keys change at most
        // once each (a roll below ~1/64 rad): one pass, no runs.
        const int64_t kx0 = Ax >> 16, kxn = (Ax + (n - 1) * Ex) >> 16;
        const int64_t ky0 = Ay >> 16, kyn = (Ay + (n - 1) * DY) >> 16;
        const int64_t kxmin = std::min(kx0, kxn), kymin = std::min(ky0, kyn);
        if (std::abs(kxn - kx0) <= 1 && std::abs(kyn - ky0) <= 1 && kymin >= 1 &&
            std::max(ky0, kyn) <= h - 3 && kxmin >= 1 && std::max(kx0, kxn) + n <= w - 2) {
          const int jx = kxn != kx0 ? static_cast<int>(StepsToChange(Ax, Ex)) : 0;
          const int jy = kyn != ky0 ? static_cast<int>(StepsToChange(Ay, DY)) : 0;
          const uint8_t* p0 = src.row(static_cast<int>(kymin)) + kxmin;
          const auto u0 = static_cast<uint16_t>(Ax - kxmin * kOne);
          const auto v0 = static_cast<uint16_t>(Ay - kymin * kOne);
          const auto du = static_cast<uint16_t>(Ex), dv = static_cast<uint16_t>(DY);
          const bool fx = kxn < kx0, fy = kyn < ky0;
          if (kxn == kx0 && kyn == ky0) {
            BlendRun<kSimd>(p0, p0 + w, o + c0, n, u0, du, v0, dv);
          } else if (kyn == ky0) {
            BlendSegment<kSimd, true, false>(p0, w, o + c0, n, u0, du, v0, dv, jx, fx, jy, fy);
          } else if (kxn == kx0) {
            BlendSegment<kSimd, false, true>(p0, w, o + c0, n, u0, du, v0, dv, jx, fx, jy, fy);
          } else {
            BlendSegment<kSimd, true, true>(p0, w, o + c0, n, u0, du, v0, dv, jx, fx, jy, fy);
          }
          continue;
        }
      }
      for (int l = 0; l < n;) {
        const int64_t lx = Ax + l * Ex, ly = Ay + l * DY;
        const int64_t kx = lx >> 16, ky = ly >> 16;  // floor division by 65536
        // Monotone in j: one key at both ends holds over the whole rest of the segment.
        int64_t e = n;
        if (((Ax + (n - 1) * Ex) >> 16) != kx || ((Ay + (n - 1) * DY) >> 16) != ky)
          e = std::min<int64_t>(n, l + std::min(StepsToChange(lx, Ex), StepsToChange(ly, DY)));
        // The fixed-point path keeps one pixel off the frame edge (taps and round-off
        // inside by a margin); the rest is sampled exactly.
        int64_t j_lo = e, j_hi = e;
        if (ky >= 1 && ky <= h - 3) {
          j_lo = std::clamp<int64_t>(1 - kx, l, e);
          j_hi = std::clamp<int64_t>(w - 2 - kx, j_lo, e);
        }
        exact(r, c0 + l, c0 + static_cast<int>(j_lo));
        if (j_hi > j_lo) {
          const uint8_t* a = src.row(static_cast<int>(ky)) + (kx + j_lo);
          const int64_t ux = lx + (j_lo - l) * Ex - kx * kOne;
          const int64_t uy = ly + (j_lo - l) * DY - ky * kOne;
          BlendRun<kSimd>(a, a + w, o + c0 + j_lo, static_cast<int>(j_hi - j_lo),
                          static_cast<uint16_t>(ux), static_cast<uint16_t>(Ex),
                          static_cast<uint16_t>(uy), static_cast<uint16_t>(DY));
        }
        exact(r, c0 + static_cast<int>(j_hi), c0 + static_cast<int>(e));
        l = static_cast<int>(e);
      }
    }
  }
  return invalid;
}

}  // namespace

int WarpHomography(const Image8& src, const Eigen::Matrix3d& H, Image8* out, Image8* valid) {
  return WarpHomographyOn<true>(src, H, out, valid);
}

namespace internal {
int WarpHomographyScalar(const Image8& src, const Eigen::Matrix3d& H, Image8* out, Image8* valid) {
  return WarpHomographyOn<false>(src, H, out, valid);
}
}  // namespace internal

}  // namespace daasim::stabilize
