// The targets' affine maps L ← a·L + b (render/src/composite.h), without a GL context.
#include "composite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace daasim::render::internal {
namespace {

constexpr int kW = 40, kH = 30;

// A (P, A) tile stored in a wider atlas (stride and first column off zero, as in a frame).
struct TestTile {
  static constexpr int kStride = 23, kFirstCol = 3;
  std::vector<float> pairs;
  MeshTile tile;
  explicit TestTile(const PixelRect& roi) : pairs(size_t(kStride) * roi.height() * 2, 0.0f) {
    EXPECT_LE(kFirstCol + roi.width(), kStride);
    tile = {nullptr, kStride, kFirstCol, roi};
  }
  void Set(int x, int y, float p, float a) {  // image pixel (x, y) of the ROI
    const size_t i = (size_t(y - tile.roi_px.y0) * kStride + kFirstCol + x - tile.roi_px.x0) * 2;
    pairs[i] = p;
    pairs[i + 1] = a;
  }
  const MeshTile& Get() {
    tile.pairs = pairs.data();
    return tile;
  }
};

// The image after the maps: background value `bg` everywhere, kGuard extra floats past
// the right edge of every row to catch writes outside the image.
constexpr int kGuard = 8;
std::vector<std::vector<float>> Apply(const Compositor& c, float bg) {
  std::vector<std::vector<float>> rows(kH, std::vector<float>(kW + kGuard, bg));
  for (int y = 0; y < kH; ++y) c.ApplyRow(y, rows[y].data());
  return rows;
}

PsfKernel Psf(double sigma_px) {
  PsfKernel k;
  k.Set(sigma_px);
  return k;
}

TEST(PsfKernel, IsNormalisedWithItsRadiusCapped) {
  const PsfKernel none = Psf(0);
  EXPECT_EQ(none.radius_px, 0);
  EXPECT_EQ(none.weights[0], 1.0);
  for (double sigma : {0.7, 2.5, 8.0}) {
    const PsfKernel k = Psf(sigma);
    EXPECT_EQ(k.radius_px, std::min(PsfKernel::kMaxRadiusPx, int(std::ceil(3 * sigma))));
    double sum = k.weights[0];
    for (int j = 1; j <= k.radius_px; ++j) sum += 2 * k.weights[j];
    EXPECT_NEAR(sum, 1.0, 1e-12) << sigma;
    EXPECT_GT(k.weights[0], k.weights[1]);
    EXPECT_NEAR(k.weights[1] / k.weights[0], std::exp(-0.5 / (sigma * sigma)), 1e-12);
  }
  EXPECT_EQ(Psf(8.0).radius_px, 23);  // ⌈24⌉ capped
}

TEST(Compositor, IdentityMapLeavesTheBackgroundUntouched) {
  // A map whose tile covers nothing (A = 0, P = 0) is a = 1, b = 0: every value,
  // including ones that are not exact in a few bits, comes back bit for bit.
  Compositor c;
  const PixelRect rect{2, 3, 30, 20};
  ASSERT_TRUE(c.Begin(rect));
  TestTile t({5, 5, 15, 12});
  c.SetMesh(t.Get(), Psf(1.5), nullptr, 0);
  std::vector<float> row(kW), orig(kW);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) row[x] = orig[x] = 0.1f * float(x) + 1e-3f * float(y) + 1e-7f;
    c.ApplyRow(y, row.data());
    for (int x = 0; x < kW; ++x) ASSERT_EQ(row[x], orig[x]) << x << "," << y;
  }
}

TEST(Compositor, EmptyRectangleAddsNoMap) {
  Compositor c;
  EXPECT_FALSE(c.Begin({5, 5, 5, 9}));
  EXPECT_FALSE(c.Begin({5, 9, 8, 9}));
  EXPECT_EQ(c.size(), 0);
}

TEST(Compositor, MeshWithoutPsfMapsEachPixelWhereItIs) {
  // σ = 0: a = 1 − A, b = P at exactly the tile's pixels, a = 1, b = 0 elsewhere.
  Compositor c;
  ASSERT_TRUE(c.Begin({4, 6, 20, 16}));
  TestTile t({7, 8, 10, 11});  // 3×3 ROI inside the map
  t.Set(7, 8, 0.25f, 0.5f);
  t.Set(9, 10, 0.0f, 1.0f);  // fully covered, black
  t.Set(8, 9, 0.125f, 0.25f);
  c.SetMesh(t.Get(), Psf(0), nullptr, 0);
  const float bg = 0.75f;
  const auto img = Apply(c, bg);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW + kGuard; ++x) {
      float want = bg;
      if (x == 7 && y == 8) want = 0.5f * bg + 0.25f;
      if (x == 9 && y == 10) want = 0.0f;
      if (x == 8 && y == 9) want = 0.75f * bg + 0.125f;
      EXPECT_FLOAT_EQ(img[y][x], want) << x << "," << y;
    }
}

TEST(Compositor, PsfSpreadsTheTileAndKeepsItsSum) {
  Compositor c;
  const PixelRect rect{0, 0, kW, kH};
  ASSERT_TRUE(c.Begin(rect));
  TestTile t({15, 12, 18, 14});
  t.Set(16, 13, 0.5f, 1.0f);  // one covered pixel
  const PsfKernel psf = Psf(1.0);
  c.SetMesh(t.Get(), psf, nullptr, 0);
  // With L = 0 the image is b; with L = 1 it is a + b, so the coverage 1 − a is
  // 1 − (image(1) − image(0)).
  const auto b = Apply(c, 0.0f);
  const auto ab = Apply(c, 1.0f);
  double sum_p = 0, sum_cov = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      sum_p += b[y][x];
      sum_cov += 1.0 - (ab[y][x] - b[y][x]);
      const double want = psf.weights[std::abs(x - 16)] * psf.weights[std::abs(y - 13)];
      EXPECT_NEAR(
          b[y][x],
          0.5 *
              (std::abs(x - 16) <= psf.radius_px && std::abs(y - 13) <= psf.radius_px ? want : 0.0),
          1e-7)
          << x << "," << y;
    }
  EXPECT_NEAR(sum_p, 0.5, 1e-5);
  EXPECT_NEAR(sum_cov, 1.0, 1e-5);
}

TEST(Compositor, MapsClipAtTheImageBorder) {
  // A covered pixel in the corner: the blurred tile reaches columns and rows < 0 and the
  // map stops at column 0 and at the right edge; nothing past the row is written.
  Compositor c;
  ASSERT_TRUE(c.Begin({0, 0, kW, kH}));
  TestTile t({0, 0, 2, 2});
  t.Set(0, 0, 1.0f, 1.0f);
  const PsfKernel psf = Psf(1.0);
  c.SetMesh(t.Get(), psf, nullptr, 0);
  ASSERT_TRUE(c.Begin({kW - 6, 10, kW, 20}));
  const glm::vec2 path[1] = {{kW - 1.0f, 15.0f}};  // a point source on the last column
  c.AddPoint(2.0, 1.0, path, 1);
  const auto b = Apply(c, 0.0f);
  double corner = 0, edge = 0;
  for (int y = 0; y < kH; ++y) {
    for (int g = kW; g < kW + kGuard; ++g) ASSERT_EQ(b[y][g], 0.0f) << "guard " << g;
    for (int x = 0; x < kW; ++x) (x < kW / 2 ? corner : edge) += b[y][x];
  }
  // The corner keeps the kernel's quadrant (j, i ≥ 0) of the blurred pixel.
  double q = 0;
  for (int j = 0; j <= psf.radius_px; ++j) q += psf.weights[j];
  EXPECT_NEAR(corner, q * q, 1e-5);
  EXPECT_NEAR(b[0][0], psf.weights[0] * psf.weights[0], 1e-7);
  // The point keeps the Gaussian's mass left of u = kW − 0.5: ½(1 + erf(0.5/√2)) in x.
  EXPECT_NEAR(edge, 2.0 * 0.5 * (1 + std::erf(0.5 * M_SQRT1_2)), 1e-4);
}

TEST(Compositor, PointSourceIsAPixelIntegratedGaussianAtItsPosition) {
  Compositor c;
  ASSERT_TRUE(c.Begin({10, 5, 30, 25}));
  const glm::vec2 path[1] = {{20.25f, 14.0f}};
  const double sigma = 0.8, energy = 3.0;
  c.AddPoint(energy, sigma, path, 1);
  const auto b = Apply(c, 0.0f);
  double sum = 0, mx = 0, my = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      sum += b[y][x];
      mx += x * b[y][x];
      my += y * b[y][x];
    }
  EXPECT_NEAR(sum, energy, 1e-4);
  EXPECT_NEAR(mx / sum, 20.25, 1e-3);
  EXPECT_NEAR(my / sum, 14.0, 1e-4);
  const double k = M_SQRT1_2 / sigma;
  const double px = 0.5 * (std::erf((20 - 20.25 + 0.5) * k) - std::erf((20 - 20.25 - 0.5) * k));
  const double py = 0.5 * (std::erf(0.5 * k) - std::erf(-0.5 * k));
  EXPECT_NEAR(b[14][20], energy * px * py, 1e-5);
  EXPECT_GT(b[14][20], b[14][21]);
}

TEST(Compositor, MotionSamplesAverageTheShiftedTile) {
  // Two homographies: image (x, y) → tile (x + 3, y) and (x + 5, y). A covered pixel at
  // column 20 shows half-covered at columns 17 and 15.
  Compositor c;
  ASSERT_TRUE(c.Begin({0, 0, kW, kH}));
  TestTile t({18, 10, 23, 13});
  t.Set(20, 11, 0.0f, 1.0f);
  const glm::dmat3 H[2] = {
      glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(3, 0, 1)),
      glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(5, 0, 1))};
  c.SetMesh(t.Get(), Psf(0), H, 2);
  const auto img = Apply(c, 1.0f);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      EXPECT_FLOAT_EQ(img[y][x], y == 11 && (x == 17 || x == 15) ? 0.5f : 1.0f) << x << "," << y;
}

TEST(Compositor, MapsApplyInTheOrderAdded) {
  // Far then near: L ← a₂·(a₁·L + b₁) + b₂, which is not the other order.
  Compositor c;
  const PixelRect rect{5, 5, 6, 6};
  ASSERT_TRUE(c.Begin(rect));
  TestTile far(rect), near(rect);
  far.Set(5, 5, 0.125f, 0.5f);
  c.SetMesh(far.Get(), Psf(0), nullptr, 0);
  ASSERT_TRUE(c.Begin(rect));
  near.Set(5, 5, 0.25f, 0.75f);
  c.SetMesh(near.Get(), Psf(0), nullptr, 0);
  EXPECT_EQ(c.size(), 2);
  const auto img = Apply(c, 1.0f);
  EXPECT_FLOAT_EQ(img[5][5], 0.25f * (0.5f * 1.0f + 0.125f) + 0.25f);  // 0.40625
  c.Clear();
  EXPECT_EQ(c.size(), 0);
  EXPECT_FLOAT_EQ(Apply(c, 1.0f)[5][5], 1.0f);
}

}  // namespace
}  // namespace daasim::render::internal
