#include "daasim/core/staggered_allocator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "daasim/core/image.h"

namespace daasim {
namespace {

size_t PageOffset(const void* p) { return reinterpret_cast<uintptr_t>(p) % 4096; }

std::string ReadSmallFile(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// AnonHugePages (kB) of the mapping in /proc/self/smaps that holds `p`.
size_t AnonHugeKb(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  const auto at = reinterpret_cast<uintptr_t>(p);
  bool inside = false;
  for (std::string line; std::getline(smaps, line);) {
    unsigned long begin = 0, end = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx ", &begin, &end) == 2 && line.find(':') > 8) {
      inside = at >= begin && at < end;
    } else if (inside && line.rfind("AnonHugePages:", 0) == 0) {
      return std::stoul(line.substr(14));
    }
  }
  return 0;
}

// Distance between two offsets within a page, around the page (4032 and 0 are 64 apart).
size_t CircularDistance(size_t a, size_t b) {
  const size_t d = a > b ? a - b : b - a;
  return std::min(d, 4096 - d);
}

// The five images the Viterbi filter walks in lockstep (four cells and D_max), allocated
// one after the other as it does: each at its own offset, far enough apart that the same
// column of two never shares an L1 set or a 4 KB alias.
TEST(StaggeredAllocatorTest, ConsecutiveImagesStartAtSpreadOffsets) {
  std::array<ImageT<uint16_t>, 5> images;
  for (auto& im : images) im.Resize(1024, 768);
  for (size_t i = 0; i < images.size(); ++i) {
    EXPECT_EQ(reinterpret_cast<uintptr_t>(images[i].data()) % 64, 0u) << i;
    for (size_t j = 0; j < i; ++j) {
      EXPECT_GE(CircularDistance(PageOffset(images[i].data()), PageOffset(images[j].data())), 640u)
          << "images " << j << " and " << i;
    }
  }
}

TEST(StaggeredAllocatorTest, SixtyFourBlocksUseEverySixtyFourByteOffset) {
  std::vector<void*> blocks;
  std::vector<bool> seen(64, false);
  for (int i = 0; i < 64; ++i) {
    const size_t expected = NextStaggerOffset();
    blocks.push_back(AllocateStaggered(kStaggerMinBytes));
    const size_t offset = PageOffset(blocks.back());
    EXPECT_EQ(offset, expected);
    ASSERT_EQ(offset % 64, 0u);
    EXPECT_FALSE(seen[offset / 64]) << "offset " << offset << " twice";
    seen[offset / 64] = true;
  }
  for (void* b : blocks) FreeStaggered(b, kStaggerMinBytes);
}

// Blocks of kHugePageMinBytes and more also spread over 128 KB, the L2's set period: huge
// pages are physically contiguous, so only the offset separates two images' sets.
TEST(StaggeredAllocatorTest, LargeBlocksSpreadOverTheL2SetPeriod) {
  std::array<ImageT<float>, 5> images;
  for (auto& im : images) im.Resize(1024, 768);
  for (size_t i = 0; i < images.size(); ++i) {
    const auto at = reinterpret_cast<uintptr_t>(images[i].data());
    EXPECT_EQ(at % 64, 0u) << i;
    EXPECT_LT(at % (size_t{2} << 20), kHugeStaggerSpan) << i;  // just past a 2 MB boundary
    for (size_t j = 0; j < i; ++j) {
      const size_t a = at % kHugeStaggerSpan,
                   b = reinterpret_cast<uintptr_t>(images[j].data()) % kHugeStaggerSpan;
      const size_t d = a > b ? a - b : b - a;
      EXPECT_GE(std::min(d, kHugeStaggerSpan - d), size_t{16} << 10) << j << " and " << i;
    }
  }
}

// The huge-page hint takes where the kernel allows it (transparent_hugepage not "never"):
// once touched, the block's mapping holds huge pages (/proc/self/smaps AnonHugePages).
TEST(StaggeredAllocatorTest, LargeBlocksAreBackedByHugePages) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ASan's allocator maps its own blocks";
#endif
  const std::string mode = ReadSmallFile("/sys/kernel/mm/transparent_hugepage/enabled");
  if (mode.empty() || mode.find("[never]") != std::string::npos) {
    GTEST_SKIP() << "transparent huge pages are off here: " << mode;
  }
  ImageT<float> image(1024, 768, 1.0f);  // 3 MB: at least one whole 2 MB page
  EXPECT_GE(AnonHugeKb(image.data()), 2048u);
}

// Whole blocks are usable (ASan checks the bounds) and freed with the matching delete.
TEST(StaggeredAllocatorTest, BlocksAreWritableEndToEndAndFreed) {
  for (const size_t bytes : {kStaggerMinBytes, kStaggerMinBytes + 1, size_t{3} << 20}) {
    for (int i = 0; i < 3; ++i) {
      auto* p = static_cast<unsigned char*>(AllocateStaggered(bytes));
      p[0] = 1;
      p[bytes - 1] = 2;
      EXPECT_EQ(p[0] + p[bytes - 1], 3);
      FreeStaggered(p, bytes);
    }
  }
  FreeStaggered(nullptr, 0);
}

// Images behave as before on both sides of the size threshold: copies, moves, resizes.
TEST(StaggeredAllocatorTest, ImagesCopyMoveAndResizeAcrossTheThreshold) {
  ImageT<float> small(8, 8, 1.5f), large(512, 512, 2.5f);
  ImageT<float> copy = large;
  EXPECT_EQ(copy, large);
  ImageT<float> moved = std::move(copy);
  EXPECT_EQ(moved, large);
  moved.Resize(8, 8, 1.5f);  // shrinks in place
  EXPECT_EQ(moved, small);
  small.Resize(512, 512, 2.5f);  // grows past the threshold
  EXPECT_EQ(small, large);
  std::swap(small, moved);
  EXPECT_EQ(moved.width(), 512);
}

// MinBytes 0 staggers small blocks too (the HMM bank's 20 KB ring buffers): each vector
// 64-byte aligned at its own offset, whatever the heap held before, through copies and
// regrowth (rebind keeps the threshold).
TEST(StaggeredAllocatorTest, AThresholdOfZeroStaggersSmallBlocks) {
  using Row = std::vector<float, StaggeredAllocator<float, 0>>;
  std::vector<void*> noise;  // leaves the ordinary heap at an arbitrary offset
  for (int i = 1; i < 9; ++i) noise.push_back(::operator new(static_cast<size_t>(i) * 24));
  std::array<Row, 5> rows;
  for (auto& r : rows) r.assign(5 * 1024, 0.0f);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(reinterpret_cast<uintptr_t>(rows[i].data()) % 64, 0u) << i;
    for (size_t j = 0; j < i; ++j) {
      EXPECT_NE(PageOffset(rows[i].data()), PageOffset(rows[j].data())) << j << " and " << i;
    }
  }
  Row copy = rows[0];
  copy.resize(3, 1.0f);     // shrinks in place
  copy.resize(9000, 2.0f);  // regrows: a new staggered block
  EXPECT_EQ(reinterpret_cast<uintptr_t>(copy.data()) % 64, 0u);
  EXPECT_EQ(copy[2], 0.0f);
  EXPECT_EQ(copy[8999], 2.0f);
  static_assert(std::is_same_v<std::allocator_traits<Row::allocator_type>::rebind_alloc<int>,
                               StaggeredAllocator<int, 0>>);
  for (void* p : noise) ::operator delete(p);
}

}  // namespace
}  // namespace daasim
