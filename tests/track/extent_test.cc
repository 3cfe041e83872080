#include "daasim/track/extent.h"

#include <gtest/gtest.h>

#include <cmath>

#include "daasim/core/error.h"

namespace daasim::track {
namespace {

// A disc of diameter d centred at (r0, c0), anti-aliased (16×16 samples per pixel),
// `peak` DN inside, on a zero background as CMO leaves it.
Image8 Disc(double d, double r0, double c0, int peak = 200) {
  Image8 img(64, 64, 0);
  const double a2 = d * d / 4;
  for (int r = 0; r < img.height(); ++r) {
    for (int c = 0; c < img.width(); ++c) {
      int inside = 0;
      for (int i = 0; i < 16; ++i) {
        for (int j = 0; j < 16; ++j) {
          const double y = r - 0.5 + (i + 0.5) / 16 - r0, x = c - 0.5 + (j + 0.5) / 16 - c0;
          inside += x * x + y * y <= a2;
        }
      }
      img.at(r, c) = static_cast<uint8_t>(std::lround(peak * inside / 256.0));
    }
  }
  return img;
}

TEST(MeasureExtentPx, RecoversTheDiameterOfDiscs) {
  ExtentConfig cfg;
  for (double d : {2.5, 3.0, 4.0, 6.0, 9.0, 12.0}) {
    for (double off : {0.0, 0.3, 0.5}) {
      const Image8 img = Disc(d, 30 + off, 31 - off);
      const auto got = MeasureExtentPx(img, 30, 31, cfg);
      ASSERT_TRUE(got) << d << " " << off;
      // Pixel quantisation: within 0.35 px for the smallest discs, 5 % from 7 px up.
      EXPECT_NEAR(*got, d, std::max(0.35, 0.05 * d)) << d << " " << off;
    }
  }
}

TEST(MeasureExtentPx, UnresolvedPointIsNullopt) {
  Image8 img(32, 32, 0);
  img.at(16, 16) = 180;
  img.at(16, 17) = 60;  // a point blurred a little: below half the peak
  EXPECT_FALSE(MeasureExtentPx(img, 16, 16, ExtentConfig{}));
  EXPECT_FALSE(MeasureExtentPx(Image8(32, 32, 0), 16, 16, ExtentConfig{}));  // nothing
}

TEST(MeasureExtentPx, FindsThePeakNearThePositionAndIgnoresOtherBlobs) {
  Image8 img = Disc(5, 30, 30);
  const Image8 other = Disc(7, 30, 40);  // a separate blob in the window
  for (int r = 0; r < 64; ++r)
    for (int c = 37; c < 64; ++c) img.at(r, c) = other.at(r, c);
  const auto got = MeasureExtentPx(img, 31, 29, ExtentConfig{});  // declared a pixel off
  ASSERT_TRUE(got);
  EXPECT_NEAR(*got, 5, 0.3);
}

TEST(MeasureExtentPx, BlobLargerThanTheWindowIsNullopt) {
  const Image8 img = Disc(20, 30, 30);
  EXPECT_FALSE(MeasureExtentPx(img, 30, 30, ExtentConfig{}));  // window 17×17
  ExtentConfig big;
  big.window_radius_px = 14;
  const auto got = MeasureExtentPx(img, 30, 30, big);
  ASSERT_TRUE(got);
  EXPECT_NEAR(*got, 20, 0.5);
}

TEST(MeasureExtentPx, RejectsBadInput) {
  const Image8 img(16, 16, 0);
  EXPECT_THROW(MeasureExtentPx(img, 16, 3, ExtentConfig{}), Error);
  EXPECT_THROW(MeasureExtentPx(img, 3, -1, ExtentConfig{}), Error);
  ExtentConfig c;
  c.threshold_fraction = 0;
  EXPECT_THROW(c.Validate(), Error);
  c = {};
  c.search_radius_px = c.window_radius_px;
  EXPECT_THROW(MeasureExtentPx(img, 3, 3, c), Error);
}

}  // namespace
}  // namespace daasim::track
