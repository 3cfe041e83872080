#pragma once
// Test frames for the stabilisation tests: an analytic texture (a sum of sinusoids, so a
// sub-pixel shift is exact, not interpolated), featureless skies, sensor noise.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "daasim/core/image.h"
#include "daasim/core/rng.h"
#include "daasim/stabilize/stabilizer.h"

namespace daasim::stabilize::testing {

constexpr int kW = 1024, kH = 768;
constexpr double kNoiseDn = 3.5;

// A broadband textured scene with an exact sub-pixel shift: a few smooth sinusoids
// (shading) plus thousands of Gaussian blobs of 1.5..6 px (texture and corners), both
// analytic, so a shifted or rotated frame is sampled, not interpolated.
class Texture {
 public:
  explicit Texture(uint64_t seed, int blobs = 5000) {
    Rng rng(seed);
    for (int i = 0; i < 6; ++i) {
      const double f = rng.Uniform(0.004, 0.03), a = rng.Uniform(0, 2 * M_PI);
      w_.push_back({f * std::cos(a) * 2 * M_PI, f * std::sin(a) * 2 * M_PI,
                    rng.Uniform(0, 2 * M_PI), rng.Uniform(4, 9)});
    }
    cells_.resize(kCellsX * kCellsY);
    for (int i = 0; i < blobs; ++i) {
      Blob b{rng.Uniform(-kPad, kW + kPad), rng.Uniform(-kPad, kH + kPad), rng.Uniform(1.5, 6),
             (rng.Uniform() < 0.5 ? -1 : 1) * rng.Uniform(10, 40)};
      b_.push_back(b);
      cells_[Cell(b.x, b.y)].push_back(i);
    }
  }
  double At(double x, double y) const {
    double s = Waves(x, y);
    const int cx = static_cast<int>(std::floor((x + kPad) / kCell)),
              cy = static_cast<int>(std::floor((y + kPad) / kCell));
    for (int j = cy - 1; j <= cy + 1; ++j) {
      for (int i = cx - 1; i <= cx + 1; ++i) {
        if (i < 0 || j < 0 || i >= kCellsX || j >= kCellsY) continue;
        for (int k : cells_[j * kCellsX + i]) s += BlobAt(b_[k], x, y);
      }
    }
    return s;
  }
  // frame(u, v) = At(u - dx, v - dy), rendered by splatting.
  std::vector<double> Render(double dx, double dy, int w, int h) const {
    std::vector<double> f(static_cast<size_t>(w) * h);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) f[static_cast<size_t>(r) * w + c] = Waves(c - dx, r - dy);
    for (const Blob& b : b_) {
      const double bx = b.x + dx, by = b.y + dy, rad = 3.5 * b.sigma;
      const int c0 = std::max(0, static_cast<int>(std::ceil(bx - rad))),
                c1 = std::min(w - 1, static_cast<int>(std::floor(bx + rad)));
      const int r0 = std::max(0, static_cast<int>(std::ceil(by - rad))),
                r1 = std::min(h - 1, static_cast<int>(std::floor(by + rad)));
      for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c)
          f[static_cast<size_t>(r) * w + c] += BlobAt(b, c - dx, r - dy);
    }
    return f;
  }

 private:
  static constexpr double kPad = 64, kCell = 32;
  static constexpr int kCellsX = static_cast<int>((kW + 2 * kPad) / kCell) + 1;
  static constexpr int kCellsY = static_cast<int>((kH + 2 * kPad) / kCell) + 1;
  struct Wave {
    double kx, ky, phase, amp;
  };
  struct Blob {
    double x, y, sigma, amp;
  };
  static int Cell(double x, double y) {
    return static_cast<int>((y + kPad) / kCell) * kCellsX + static_cast<int>((x + kPad) / kCell);
  }
  static double BlobAt(const Blob& b, double x, double y) {
    const double d2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y), rad = 3.5 * b.sigma;
    return d2 > rad * rad ? 0.0 : b.amp * std::exp(-0.5 * d2 / (b.sigma * b.sigma));
  }
  double Waves(double x, double y) const {
    double s = 128;
    for (const Wave& w : w_) s += w.amp * std::sin(w.kx * x + w.ky * y + w.phase);
    return s;
  }
  std::vector<Wave> w_;
  std::vector<Blob> b_;
  std::vector<std::vector<int>> cells_;
};

inline uint8_t ToDn(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

// The texture moved by (+dx, +dy) + noise; noise: nullptr for a noise-free frame.
inline Image8 Shifted(const Texture& t, double dx, double dy, Rng* noise, int w = kW, int h = kH) {
  const std::vector<double> f = t.Render(dx, dy, w, h);
  Image8 im(w, h);
  for (size_t i = 0; i < im.size(); ++i)
    im.data()[i] = ToDn(f[i] + (noise ? noise->Normal(0, kNoiseDn) : 0.0));
  return im;
}

// Flat sky + noise, or a smooth vertical gradient sky + noise (the paper's blue-sky case).
inline Image8 Sky(bool gradient, Rng* noise) {
  Image8 im(kW, kH);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c)
      im.at(r, c) =
          ToDn((gradient ? 90 + 80.0 * r / kH + 6.0 * c / kW : 140) + noise->Normal(0, kNoiseDn));
  return im;
}

// The paper's camera (fx, fy from the lens angles; principal point at the centre).
inline const PinholeIntrinsics kK{1064, 1070, 511.5, 383.5};

// Camera rotation (previous -> current): roll about z, then pitch about x, yaw about y.
inline Eigen::Matrix3d Rot(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

// Known shifts, integer and sub-pixel, 0..8 px.
inline constexpr double kShifts[][2] = {
    {0, 0},   {1, 0},     {0, -2},      {3, 4},       {-5, 2},    {8, 0},       {0, 8},
    {-6, -5}, {0.3, 0.7}, {-1.45, 2.2}, {4.5, -3.25}, {7.8, 1.1}, {-2.6, -7.4}, {0.05, -0.5}};

// The RMS error of an estimator over kShifts, each from a fresh pair: frame(dx, dy) makes
// the frame moved by (dx, dy). Every estimate must be valid; per-shift errors are printed.
template <class Estimator, class MakeFrame>
double ShiftRms(Estimator* est, MakeFrame&& frame, const char* label) {
  double sum = 0;
  int n = 0;
  for (const auto& s : kShifts) {
    est->Reset();
    est->Estimate(frame(0.0, 0.0));
    const MotionEstimate e = est->Estimate(frame(s[0], s[1]));
    EXPECT_TRUE(e.valid) << s[0] << "," << s[1] << ": " << e.reason;
    if (!e.valid) continue;
    EXPECT_GT(e.confidence, 0.3);
    sum += std::pow(e.dx_px - s[0], 2) + std::pow(e.dy_px - s[1], 2);
    ++n;
    std::printf("  shift (%.2f, %.2f): error (%+.3f, %+.3f), support %d, confidence %.2f\n", s[0],
                s[1], e.dx_px - s[0], e.dy_px - s[1], e.support, e.confidence);
  }
  EXPECT_EQ(n, static_cast<int>(std::size(kShifts)));
  const double rms = std::sqrt(sum / std::max(1, n));
  std::printf("%s: RMS error %.4f px over %d shifts\n", label, rms, n);
  return rms;
}

inline std::string DataPath(const std::string& name) {
  return std::string(DAASIM_SOURCE_DIR) + "/tests/data/stabilize/" + name;
}

}  // namespace daasim::stabilize::testing
