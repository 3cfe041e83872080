#include "daasim/stabilize/warp.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "daasim/stabilize/stabilizer.h"
#include "frames.h"

namespace daasim::stabilize {
namespace {

using testing::Texture;

// Reference bilinear sample in double.
double Bilinear(const Image8& im, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int r, int c) {
    return static_cast<double>(
        im.at(std::clamp(r, 0, im.height() - 1), std::clamp(c, 0, im.width() - 1)));
  };
  return (1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)) +
         fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1));
}

Image8 Frame(int w = 200, int h = 150) {
  Rng noise(3);
  return testing::Shifted(Texture(11), 0, 0, &noise, w, h);
}

TEST(WarpTranslate, IntegerShiftMovesContentExactly) {
  const Image8 src = Frame();
  Image8 out, valid;
  const int invalid = WarpTranslate(src, 3, -2, &out, &valid);
  EXPECT_EQ(invalid, 200 * 150 - 197 * 148);
  for (int r = 0; r < 148; ++r)
    for (int c = 3; c < 200; ++c) ASSERT_EQ(out.at(r, c), src.at(r + 2, c - 3)) << r << "," << c;
  EXPECT_EQ(valid.at(10, 2), 0);
  EXPECT_EQ(valid.at(10, 3), 255);
  EXPECT_EQ(valid.at(148, 50), 0);
  EXPECT_EQ(valid.at(147, 50), 255);
  // The border holds the nearest edge pixel, not black.
  EXPECT_EQ(out.at(10, 0), src.at(12, 0));
}

TEST(WarpTranslate, SubPixelShiftMatchesBilinearReference) {
  const Image8 src = Frame();
  Image8 out, valid;
  const double tx = 2.3, ty = -1.7;
  WarpTranslate(src, tx, ty, &out, &valid);
  double worst = 0;
  for (int r = 0; r < 150; ++r) {
    for (int c = 0; c < 200; ++c) {
      const double sx = c - tx, sy = r - ty;
      const bool inside = sx >= 0 && sx <= 199 && sy >= 0 && sy <= 149;
      ASSERT_EQ(valid.at(r, c), inside ? 255 : 0) << r << "," << c;
      if (inside) worst = std::max(worst, std::abs(out.at(r, c) - Bilinear(src, sx, sy)));
    }
  }
  EXPECT_LE(worst, 1.0);
}

TEST(WarpTranslate, ZeroShiftIsACopy) {
  const Image8 src = Frame();
  Image8 out, valid;
  EXPECT_EQ(WarpTranslate(src, 0, 0, &out, &valid), 0);
  EXPECT_EQ(out, src);
}

// WarpTranslate pixel by pixel, by its definition: the shift rounded to 1/256 px, bilinear
// with clamped taps (double), rounded half up; valid where both taps of each axis are inside.
TEST(WarpTranslate, EveryPixelIsTheClampedBilinearSampleOfTheQuantisedShift) {
  const double shifts[][2] = {{2.3, -1.7},  {-4.6, 3.9},     {0.5, -0.5},    {7, 0.25},
                              {0, -3.75},   {-0.999, 0.999}, {0.001, 0},     {250, 10},
                              {-1000, 300}, {-12.5, -7.25},  {3.998, -2.002}};
  for (const auto& size :
       {std::pair{200, 150}, std::pair{13, 9}, std::pair{17, 5}, std::pair{1, 1}}) {
    const Image8 src = Frame(size.first, size.second);
    const int w = src.width(), h = src.height();
    for (const auto& t : shifts) {
      Image8 out, valid;
      const int invalid = WarpTranslate(src, t[0], t[1], &out, &valid);
      const double qx = std::floor(-t[0] * 256 + 0.5) / 256,
                   qy = std::floor(-t[1] * 256 + 0.5) / 256;
      int want_invalid = 0;
      for (int r = 0; r < h; ++r) {
        for (int c = 0; c < w; ++c) {
          const double x = c + qx, y = r + qy;
          const bool inside = x >= 0 && x <= w - 1 && y >= 0 && y <= h - 1;
          want_invalid += inside ? 0 : 1;
          const double sx = std::clamp(x, 0.0, w - 1.0), sy = std::clamp(y, 0.0, h - 1.0);
          const int x0 = static_cast<int>(sx), y0 = static_cast<int>(sy);
          const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
          const double fx = sx - x0, fy = sy - y0;
          const double top = src.at(y0, x0) + fx * (src.at(y0, x1) - src.at(y0, x0));
          const double bot = src.at(y1, x0) + fx * (src.at(y1, x1) - src.at(y1, x0));
          const int want = static_cast<int>(std::floor(top + fy * (bot - top) + 0.5));
          ASSERT_EQ(out.at(r, c), want)
              << w << "x" << h << " shift " << t[0] << "," << t[1] << " at " << r << "," << c;
          ASSERT_EQ(valid.at(r, c), inside ? 255 : 0) << r << "," << c;
        }
      }
      EXPECT_EQ(invalid, want_invalid);
    }
  }
}

TEST(WarpHomography, IdentityIsACopyAndTranslationMatchesWarpTranslate) {
  const Image8 src = Frame(301, 120);
  Image8 out, valid, out2, valid2;
  EXPECT_EQ(WarpHomography(src, Eigen::Matrix3d::Identity(), &out, &valid), 0);
  EXPECT_EQ(out, src);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(0, 2) = -4.25;  // src_from_out: out(u) = src(u - 4.25): content moves by +4.25
  H(1, 2) = 1.5;
  const int a = WarpHomography(src, H, &out, &valid);
  const int b = WarpTranslate(src, 4.25, -1.5, &out2, &valid2);
  EXPECT_EQ(a, b);
  EXPECT_EQ(valid, valid2);
  for (size_t i = 0; i < out.size(); ++i)
    ASSERT_LE(std::abs(out.data()[i] - out2.data()[i]), 1) << i;
}

TEST(WarpHomography, RotationMatchesBilinearReference) {
  const Image8 src = Frame(320, 240);
  const double a = 0.03;
  Eigen::Matrix3d H;
  H << std::cos(a), -std::sin(a), 12, std::sin(a), std::cos(a), -7, 1e-5, -2e-5, 1;
  Image8 out, valid;
  WarpHomography(src, H, &out, &valid);
  double worst = 0;
  int inside_count = 0;
  for (int r = 0; r < 240; ++r) {
    for (int c = 0; c < 320; ++c) {
      const Eigen::Vector3d p = H * Eigen::Vector3d(c, r, 1);
      const double sx = p.x() / p.z(), sy = p.y() / p.z();
      const bool inside = sx >= 0 && sx <= 319 && sy >= 0 && sy <= 239;
      ASSERT_EQ(valid.at(r, c), inside ? 255 : 0) << r << "," << c;
      if (!inside) continue;
      ++inside_count;
      worst = std::max(worst, std::abs(out.at(r, c) - Bilinear(src, sx, sy)));
    }
  }
  EXPECT_GT(inside_count, 240 * 320 / 2);
  EXPECT_LE(worst, 1.01);
}

// The fixed-point runs (16 pixels at a time where a run is long enough, pixel by pixel
// where a roll cuts it short) against the double bilinear reference: a full-size frame
// with the benchmark's small roll and pan, a large roll (runs of a few pixels, both
// directions), and a perspective map that shrinks (source steps below one pixel).
TEST(WarpHomography, FixedPointRunsMatchBilinearReferenceAtEveryRollAndScale) {
  struct Case {
    int w, h;
    double roll, tx, ty, g, s;
  };
  for (const Case& k :
       {Case{1024, 768, 0.0035, 3.7, -2.2, 2e-6, 1.0}, Case{320, 240, -0.25, -5.5, 9.25, 0, 1.0},
        Case{320, 240, 0.4, 20, -30, 0, 1.0}, Case{256, 200, 0.01, 2, 3, 1e-5, 0.9}}) {
    const Image8 src = Frame(k.w, k.h);
    Eigen::Matrix3d H;
    H << k.s * std::cos(k.roll), -k.s * std::sin(k.roll), k.tx, k.s * std::sin(k.roll),
        k.s * std::cos(k.roll), k.ty, k.g, -k.g, 1;
    Image8 out, valid;
    const int invalid = WarpHomography(src, H, &out, &valid);
    double worst = 0;
    int outside = 0;
    for (int r = 0; r < k.h; ++r) {
      for (int c = 0; c < k.w; ++c) {
        const Eigen::Vector3d p = H * Eigen::Vector3d(c, r, 1);
        const double sx = p.x() / p.z(), sy = p.y() / p.z();
        // As in warp.cc: positions within 1e-3 px outside the frame count as inside.
        const double e = 1e-3;
        const bool inside = sx >= -e && sx <= k.w - 1 + e && sy >= -e && sy <= k.h - 1 + e;
        ASSERT_EQ(valid.at(r, c), inside ? 255 : 0) << k.roll << ": " << r << "," << c;
        outside += inside ? 0 : 1;
        if (inside) worst = std::max(worst, std::abs(out.at(r, c) - Bilinear(src, sx, sy)));
      }
    }
    EXPECT_EQ(invalid, outside) << k.roll;
    EXPECT_LE(worst, 1.01) << k.roll;
  }
}

// The SIMD path (a build with AVX2) and the portable one agree to the pixel: rolls both
// ways (runs cut short, segments with one key change), scales, perspective, pans that put
// frame borders and the outside in view, widths that are not multiples of 16 or 64. The
// frames: the texture, and uniform noise (neighbours 0 and 255: the 16-bit blends'
// extremes). On the texture the portable path is also within 1 DN of the exact bilinear
// value; on noise the linear map between exact points (a perspective term) moves a tap's
// weight enough for up to ~1.5 DN there, in both paths alike.
TEST(WarpHomography, TheScalarPathGivesTheSamePixelsAsTheSimdOne) {
#if !defined(__AVX2__)
  GTEST_SKIP() << "built without AVX2: WarpHomography is the scalar path itself";
#endif
  struct Size {
    int w, h;
  };
  int cases = 0, compared_inside = 0;
  for (const Size& z : {Size{333, 217}, Size{1024, 768}, Size{64, 48}, Size{17, 9}}) {
    const bool full = z.w == 1024;
    Image8 noise(z.w, z.h);
    Rng rng(7);
    for (int r = 0; r < z.h; ++r) {
      for (int c = 0; c < z.w; ++c) noise.at(r, c) = static_cast<uint8_t>(rng.UniformInt(0, 255));
    }
    const Image8 texture = Frame(z.w, z.h);
    const Image8* const sources[] = {&noise, &texture};
    for (const Image8* src : sources) {
      const Image8& in = *src;
      for (const double roll : {0.0, 0.0035, -0.003, 0.02, -0.1, 0.4, 1.2}) {
        for (const double scale : {1.0, 0.9, 1.13}) {
          for (const double g : {0.0, 2e-6, -1e-5}) {
            for (const Eigen::Vector2d& t :
                 {Eigen::Vector2d(0, 0), Eigen::Vector2d(3.7, -2.2), Eigen::Vector2d(-0.5, 0.25),
                  Eigen::Vector2d(0.3 * z.w, -0.4 * z.h), Eigen::Vector2d(-1.5 * z.w, 2.0 * z.h)}) {
              if (full && (scale != 1.0 || g != 0.0)) continue;  // the big frame: rolls, pans
              // Out from source: a roll and scale about the centre, a pan, a tilt.
              const Eigen::Vector2d centre((z.w - 1) / 2.0, (z.h - 1) / 2.0);
              Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
              H.topLeftCorner<2, 2>() = scale * Eigen::Rotation2Dd(roll).toRotationMatrix();
              H.topRightCorner<2, 1>() = centre - H.topLeftCorner<2, 2>() * centre + t;
              H(2, 0) = g;
              H(2, 1) = -g;
              Image8 simd, simd_valid, scalar, scalar_valid;
              const int a = WarpHomography(in, H, &simd, &simd_valid);
              const int b = internal::WarpHomographyScalar(in, H, &scalar, &scalar_valid);
              ++cases;
              ASSERT_EQ(a, b) << z.w << " roll " << roll << " scale " << scale << " t "
                              << t.transpose();
              ASSERT_EQ(simd_valid, scalar_valid);
              int differing = 0;
              double worst = 0;
              for (int r = 0; r < z.h; ++r) {
                for (int c = 0; c < z.w; ++c) {
                  differing += simd.at(r, c) != scalar.at(r, c);
                  if (scalar_valid.at(r, c) == 0 || src == &noise) continue;
                  ++compared_inside;
                  const Eigen::Vector3d p = H * Eigen::Vector3d(c, r, 1);
                  worst = std::max(worst, std::abs(scalar.at(r, c) -
                                                   Bilinear(in, p.x() / p.z(), p.y() / p.z())));
                }
              }
              ASSERT_EQ(differing, 0) << z.w << " roll " << roll << " scale " << scale << " g " << g
                                      << " t " << t.transpose();
              ASSERT_LE(worst, 1.01) << z.w << " roll " << roll << " scale " << scale << " g " << g
                                     << " t " << t.transpose();
            }
          }
        }
      }
    }
  }
  EXPECT_GT(cases, 500);
  EXPECT_GT(compared_inside, 10'000'000);
}

// The two-pass scheme (rolls up to 1/64 rad) against the exact 2-D bilinear value on full
// frames: the benchmark's inter-frame roll, the stabiliser's accumulated one and the
// largest the scheme takes, with pans and the perspective of a yaw of a few px. Its
// positions are exact to ~0.01 px; the two columns' vertical samples sit on the row's
// preimage line, |beta| * (x0 - X) off the bilinear's row, which moves a value by at most
// |beta| / 4 times the change of the vertical slope between the columns. On the texture
// that stays within 1 DN, the RMS at the 8-bit rounding's 0.29 DN. Uniform noise (slopes
// of +-255 DN/px) is the worst case: the two 1/256 px position roundings and the output's
// (0.5 DN each) plus |beta| / 4 * 510 DN (2 DN at 1/64 rad) plus the chord model's
// ~0.002 px (0.5 DN). The edge fill follows the row's preimage line to the frame edge
// (it differs from clamping the 2-D position by |beta| times the distance outside).
TEST(WarpHomography, TwoPassStaysCloseToBilinear) {
  struct Case {
    double roll, tx, ty, g;
  };
  Image8 noise(1024, 768);
  Rng rng(5);
  for (int r = 0; r < 768; ++r)
    for (int c = 0; c < 1024; ++c) noise.at(r, c) = static_cast<uint8_t>(rng.UniformInt(0, 255));
  const Image8 texture = Frame(1024, 768);
  for (const bool on_noise : {false, true}) {
    const Image8& src = on_noise ? noise : texture;
    for (const Case& k : {Case{0.0035, 3.7, -2.2, 2e-6}, Case{-0.009, -5.8, 8.9, -4e-6},
                          Case{0.0155, 20.3, -11.6, 5e-6}, Case{-0.0155, -40.5, 30.2, -7e-6}}) {
      const Eigen::Vector2d centre(511.5, 383.5);
      Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
      H.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(k.roll).toRotationMatrix();
      H.topRightCorner<2, 1>() =
          centre - H.topLeftCorner<2, 2>() * centre + Eigen::Vector2d(k.tx, k.ty);
      H(2, 0) = k.g;
      H(2, 1) = -0.5 * k.g;
      Image8 out, valid;
      WarpHomography(src, H, &out, &valid);
      double worst = 0, sum2 = 0, worst_edge = 0;
      long count = 0;
      for (int r = 0; r < 768; ++r) {
        for (int c = 0; c < 1024; ++c) {
          const Eigen::Vector3d p = H * Eigen::Vector3d(c, r, 1);
          if (valid.at(r, c) == 0) {
            // The edge fill: where the row's preimage line (through this pixel's source
            // position and the next one's) crosses the clamped column, at the clamped row.
            const Eigen::Vector3d q = H * Eigen::Vector3d(c + 1, r, 1);
            const double x = p.x() / p.z(), y = p.y() / p.z();
            const double slope = (q.y() / q.z() - y) / (q.x() / q.z() - x);
            const double xc = std::clamp(x, 0.0, 1023.0);
            const double yc = std::clamp(y + slope * (xc - x), 0.0, 767.0);
            worst_edge = std::max(worst_edge, std::abs(out.at(r, c) - Bilinear(src, xc, yc)));
            continue;
          }
          const double d = out.at(r, c) - Bilinear(src, p.x() / p.z(), p.y() / p.z());
          worst = std::max(worst, std::abs(d));
          sum2 += d * d;
          ++count;
        }
      }
      const double rms = std::sqrt(sum2 / static_cast<double>(count));
      std::printf("%s, roll %+.4f: max %.3f DN, RMS %.3f DN over %ld pixels; edge fill %.3f\n",
                  on_noise ? "noise" : "texture", k.roll, worst, rms, count, worst_edge);
      EXPECT_GT(count, 700'000);
      const double bound = on_noise ? 2.0 + std::abs(k.roll) / 4 * 510 : 1.01;
      EXPECT_LE(worst, bound) << k.roll;
      EXPECT_LE(worst_edge, bound) << k.roll;
      EXPECT_LE(rms, on_noise ? 0.7 : 0.3) << k.roll;
    }
  }
}

// A width off the 64-px grid ends in a block that overlaps its neighbour: it takes its own
// chord of the map. It once extrapolated the neighbour's chord up to 126 px, 5-11 DN off
// on noise where the blocks on the grid stay within 2-3 DN; now the tail is no worse.
TEST(WarpHomography, TwoPassLastBlockOfAnyWidthIsAsCloseAsTheOthers) {
  for (const int w : {123, 250, 1000, 2448}) {
    const int h = 96, tail = 64 * (w / 64);  // columns from here: only the last block
    Image8 noise(w, h);
    Rng rng(9);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) noise.at(r, c) = static_cast<uint8_t>(rng.UniformInt(0, 255));
    const double roll = 1.9e-4, g = 7.6e-6;
    const Eigen::Vector2d centre(0.5 * (w - 1), 0.5 * (h - 1));
    Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
    H.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(roll).toRotationMatrix();
    H.topRightCorner<2, 1>() =
        centre - H.topLeftCorner<2, 2>() * centre + Eigen::Vector2d(1.3, -0.6);
    H(2, 0) = g;
    Image8 out, valid;
    WarpHomography(noise, H, &out, &valid);
    double worst_grid = 0, worst_tail = 0;
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        if (valid.at(r, c) == 0) continue;
        const Eigen::Vector3d p = H * Eigen::Vector3d(c, r, 1);
        const double d = std::abs(out.at(r, c) - Bilinear(noise, p.x() / p.z(), p.y() / p.z()));
        double& worst = c < tail ? worst_grid : worst_tail;
        worst = std::max(worst, d);
      }
    }
    EXPECT_LE(worst_grid, 3.5) << "width " << w;
    EXPECT_LE(worst_tail, std::max(worst_grid, 1.0) + 0.5) << "width " << w;
  }
}

// The mask is the per-pixel definition (the source position inside the frame, within
// warp.cc's 1e-3 px edge tolerance) and the count its zeros, also where whole rows map
// beside the frame: an interval solved wholly right or left of it once collapsed onto the
// edge pixel and marked it valid. Widths off the 64-px block, shifts past the frame.
TEST(WarpHomography, TheMaskIsTheSourcePositionInsideTheFrame) {
  struct Case {
    int w, h;
    double roll, tx, ty;
  };
  for (const Case& k : {Case{640, 480, 0.0125, 40, 8.2}, Case{640, 480, 0.0, 650, 0},
                        Case{640, 480, 0.002, -660.5, 3}, Case{250, 73, 0.01, 230.3, -60},
                        Case{123, 64, -0.015, -118.7, 50.5}, Case{1024, 768, 0.0155, -3.2, 700}}) {
    const Image8 src = Frame(k.w, k.h);
    const Eigen::Vector2d centre(0.5 * (k.w - 1), 0.5 * (k.h - 1));
    Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
    H.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(k.roll).toRotationMatrix();
    H.topRightCorner<2, 1>() =
        centre - H.topLeftCorner<2, 2>() * centre + Eigen::Vector2d(k.tx, k.ty);
    Image8 out, valid;
    const int invalid = WarpHomography(src, H, &out, &valid);
    int wrong = 0, zeros = 0;
    for (int r = 0; r < k.h; ++r) {
      for (int c = 0; c < k.w; ++c) {
        const Eigen::Vector3d p = H * Eigen::Vector3d(c, r, 1);
        const double x = p.x() / p.z(), y = p.y() / p.z(), e = 1e-3;
        const bool in = x >= -e && x <= k.w - 1 + e && y >= -e && y <= k.h - 1 + e;
        wrong += (valid.at(r, c) != 0) != in;
        zeros += valid.at(r, c) == 0;
      }
    }
    EXPECT_EQ(wrong, 0) << k.w << "x" << k.h << " roll " << k.roll << " shift " << k.tx << ", "
                        << k.ty;
    EXPECT_EQ(invalid, zeros);
  }
}

TEST(ErodeValid, ShrinksTheValidRegionAndKeepsTheFrameEdge) {
  Image8 valid(50, 40, 255), out;
  ErodeValid(valid, 3, &out);
  EXPECT_EQ(out, valid);  // outside the frame counts as valid
  for (int r = 0; r < 40; ++r) valid.at(r, 0) = valid.at(r, 1) = 0;
  ErodeValid(valid, 3, &out);
  for (int c = 0; c < 50; ++c) EXPECT_EQ(out.at(20, c), c <= 4 ? 0 : 255) << c;
  EXPECT_THROW(ErodeValid(valid, -1, &out), Error);
}

}  // namespace
}  // namespace daasim::stabilize
