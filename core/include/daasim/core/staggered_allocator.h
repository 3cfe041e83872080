#pragma once
// The allocator of large image buffers: each starts at its own offset within a 4 KB page.
//
// glibc places every large block 16 bytes past a page boundary (it maps them with mmap), so
// images allocated side by side — the Viterbi filter's four cells and D_max, the HMM bank's
// four states — would share their offset within a page. A kernel that walks them in
// lockstep then finds the same column of each in the same L1 cache set (the set is chosen
// by the address bits below 4 KB) and its loads alias the stores to the others. Measured
// (docs/performance.md): the Viterbi step took 0.85–1.2 ms or 0.5 ms at 1024×768 from run
// to run, depending on where the heap happened to put its images. Consecutive blocks here
// step through the page by 39 cache lines (4096 / φ rounded to an odd count of lines), which
// spreads any run of them evenly over it; every block stays 64-byte aligned.

#include <cstddef>
#include <memory>

namespace daasim {

// Blocks below this size come from the ordinary allocator: the alignment costs up to two
// pages per block, and small images are not where the time goes.
inline constexpr size_t kStaggerMinBytes = size_t{64} << 10;

// Blocks of this size and more (a 1024×768 float or uint16 image) are also backed by
// transparent huge pages: the block is 2 MB aligned, rounded up to 2 MB pages and marked
// MADV_HUGEPAGE. The first touch of a 4 KB page cost 10–13 µs on the project's VM (a
// hypervisor fault), so the filters' first frame paid 50–65 ms for 20 MB of state at
// 1024×768 and ≈ 0.5 s at AOT's 2448×2048; a huge page costs about 0.35 µs per 4 KB.
// Such blocks move through 128 KB rather than 4 KB, so that images side by side also
// spread over the L2's sets, which physically contiguous 2 MB pages no longer shuffle.
inline constexpr size_t kHugePageMinBytes = size_t{1} << 20;
inline constexpr size_t kHugeStaggerSpan = size_t{128} << 10;

// `bytes` at the next staggered offset: a multiple of 64 below 4096 (below 128 KB for a
// block of kHugePageMinBytes or more, the same offset modulo 4096). Throws std::bad_alloc
// like operator new.
void* AllocateStaggered(size_t bytes);
// Frees a block from AllocateStaggered; `bytes` as it was allocated with.
void FreeStaggered(void* block, size_t bytes) noexcept;
// The offset within its page of the block the next call of AllocateStaggered returns (tests).
size_t NextStaggerOffset();

// MinBytes: blocks of at least this size are staggered. 0 staggers every block: for the
// scratch rows a kernel walks in lockstep with images, which need a 64-byte start for their
// vector loads more than they need the pages (the HMM bank's ring buffers, docs/performance.md).
template <class T, size_t MinBytes = kStaggerMinBytes>
struct StaggeredAllocator {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = StaggeredAllocator<U, MinBytes>;
  };
  StaggeredAllocator() = default;
  template <class U>
  StaggeredAllocator(const StaggeredAllocator<U, MinBytes>&) noexcept {}

  T* allocate(size_t n) {
    return Staggered(n) ? static_cast<T*>(AllocateStaggered(n * sizeof(T)))
                        : std::allocator<T>().allocate(n);
  }
  // The standard hands back the n that allocate was given, so both take the same branch.
  void deallocate(T* p, size_t n) noexcept {
    if (Staggered(n)) {
      FreeStaggered(p, n * sizeof(T));
    } else {
      std::allocator<T>().deallocate(p, n);
    }
  }
  friend bool operator==(const StaggeredAllocator&, const StaggeredAllocator&) { return true; }
  friend bool operator!=(const StaggeredAllocator&, const StaggeredAllocator&) { return false; }

 private:
  // std::vector keeps n * sizeof(T) below PTRDIFF_MAX, so the product cannot wrap.
  static bool Staggered(size_t n) { return n * sizeof(T) >= MinBytes; }
};

}  // namespace daasim
