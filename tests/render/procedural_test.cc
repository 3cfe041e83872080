// The seeded cloud texture (render/src/procedural.h, internal to render/).
#include "procedural.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

namespace daasim::render::internal {
namespace {

uint64_t Fnv1a(const std::vector<uint8_t>& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (uint8_t b : bytes) h = (h ^ b) * 1099511628211ull;
  return h;
}

// Both channels are histogram-equalised: every byte value holds 512²/256 = 1024 texels
// but for the few tied float values (a tie shares the lowest rank), which is what makes
// a cloud cover c the threshold 1 − c.
TEST(CloudTextureTest, ChannelsAreEqualised) {
  const std::vector<uint8_t> tex = MakeCloudTexture(2011);
  ASSERT_EQ(tex.size(), static_cast<size_t>(kCloudTexSize) * kCloudTexSize * 2);
  for (int channel : {0, 1}) {
    std::array<int, 256> count{};
    for (size_t i = channel; i < tex.size(); i += 2) ++count[tex[i]];
    for (int v = 0; v < 256; ++v) {
      ASSERT_NEAR(count[v], kCloudTexSize * kCloudTexSize / 256, 8)
          << "channel " << channel << " value " << v;
    }
  }
}

// The cloud field is part of every scene, so a change to it moves every figure in
// docs/validation.md. These hashes pin it (taken from the first, per-texel
// implementation; the tabled one reproduces it bit for bit). Change them only on purpose.
TEST(CloudTextureTest, SeededTextureIsPinned) {
  EXPECT_EQ(Fnv1a(MakeCloudTexture(2011)), 13829126923721443802ull);
  EXPECT_EQ(Fnv1a(MakeCloudTexture(1)), 9594728933313675673ull);
  EXPECT_NE(MakeCloudTexture(1), MakeCloudTexture(2));
}

}  // namespace
}  // namespace daasim::render::internal
