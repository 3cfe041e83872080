// The sensor's gamma table (render/src/background.h, internal to render/) against the
// per-pixel float pow it replaces: the same 8-bit value for every input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "background.h"

namespace daasim::render::internal {
namespace {

float FromBits(uint32_t u) {
  float v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

constexpr float kGammas[] = {0.45f, 1.0f / 1.8f, 1.8f, 2.2f, 3.0f, 0.1f, 10.0f};

// Each threshold is the exact step: the float below it maps lower, it maps to k or above.
TEST(GammaTableTest, ThresholdsAreTheReferenceSteps) {
  for (float gamma : kGammas) {
    const float inv = 1.0f / gamma;
    GammaTable table;
    table.Build(inv);
    for (int k = 1; k < 256; ++k) {
      const float t = table.threshold[k];
      ASSERT_GE(t, table.threshold[k - 1]) << "gamma " << gamma << " k " << k;
      ASSERT_GE(GammaQuantizeReference(t, inv), k) << "gamma " << gamma << " k " << k;
      ASSERT_LT(GammaQuantizeReference(std::nextafter(t, 0.0f), inv), k)
          << "gamma " << gamma << " k " << k;
    }
    // Steps inside one bucket of 2^13 floats: one where γ ≥ 1, a few at γ = 0.1.
    EXPECT_LE(table.corrections, gamma >= 0.12f ? 1 : 2) << "gamma " << gamma;
  }
}

// Every 241st float in [0, 1] (4.4 M inputs per gamma; the steps themselves are checked
// above). Run once with a stride of 1 — all 1 065 353 217 floats in [0, 1], gamma 2.2
// and 0.45, 27 s — on 2026-12-15: no mismatch.
TEST(GammaTableTest, MatchesThePerPixelPow) {
  constexpr uint32_t kOne = 0x3f800000u, kStride = 241;
  for (float gamma : {2.2f, 0.45f, 1.8f, 0.1f}) {
    const float inv = 1.0f / gamma;
    GammaTable table;
    table.Build(inv);
    long mismatches = 0;
    for (uint32_t u = 0; u <= kOne; u += kStride) {
      const float v = FromBits(u);
      const uint8_t want = GammaQuantizeReference(v, inv);
      mismatches += table(v) != want;
      if (table.corrections == 1)  // the sensor's vectorised form
        mismatches += table.Lookup(v, std::integral_constant<int, 1>{}) != want;
    }
    EXPECT_EQ(mismatches, 0) << "gamma " << gamma;
    EXPECT_EQ(table(0.0f), 0);
    EXPECT_EQ(table(1.0f), 255);
    // Outside [0, 1] the value is clamped first (the sensor clamps before, but the table
    // must not read past its steps).
    EXPECT_EQ(table(-0.0f), 0);
    EXPECT_EQ(table(-0.5f), 0);
    EXPECT_EQ(table(2.0f), 255);
    EXPECT_EQ(table(std::numeric_limits<float>::infinity()), 255);
    EXPECT_EQ(table(std::numeric_limits<float>::quiet_NaN()), 0);
  }
}

}  // namespace
}  // namespace daasim::render::internal
