#include "daasim/core/staggered_allocator.h"

#include <sys/mman.h>

#include <atomic>
#include <cstdint>
#include <new>

namespace daasim {
namespace {

constexpr size_t kPage = 4096, kLine = 64;
constexpr size_t kHugePage = size_t{2} << 20;
// Offsets step by this many lines, taken modulo the span a block may move in: modulo 64
// lines (a page) it is 39 ≈ 64 / φ, as it always was; modulo 2048 lines (128 KB, the
// period of the L2's sets) 1255 ≈ 2048 / φ. Odd, so 64 or 2048 blocks use every offset.
constexpr size_t kStepLines = 1255;
static_assert(kStepLines % (kPage / kLine) == 39);
std::atomic<uint32_t> next_block{0};

size_t OffsetOf(uint32_t block, size_t span) { return block * kStepLines % (span / kLine) * kLine; }

bool Huge(size_t bytes) { return bytes >= kHugePageMinBytes; }

}  // namespace

void* AllocateStaggered(size_t bytes) {
  if (bytes > SIZE_MAX - 2 * kHugePage) throw std::bad_alloc();
  const uint32_t block = next_block.fetch_add(1, std::memory_order_relaxed);
  if (!Huge(bytes)) {
    const size_t offset = OffsetOf(block, kPage);
    char* page = static_cast<char*>(::operator new (bytes + offset, std::align_val_t{kPage}));
    return page + offset;
  }
  const size_t offset = OffsetOf(block, kHugeStaggerSpan);
  const size_t total = (bytes + offset + kHugePage - 1) / kHugePage * kHugePage;
  char* base = static_cast<char*>(::operator new (total, std::align_val_t{kHugePage}));
  // A hint: where transparent huge pages are off ("never") the block keeps 4 KB pages.
  ::madvise(base, total, MADV_HUGEPAGE);
  return base + offset;
}

void FreeStaggered(void* block, size_t bytes) noexcept {
  if (block == nullptr) return;
  const size_t align = Huge(bytes) ? kHugePage : kPage;
  const auto base = reinterpret_cast<uintptr_t>(block) & ~uintptr_t{align - 1};
  ::operator delete (reinterpret_cast<void*>(base), std::align_val_t{align});
}

size_t NextStaggerOffset() { return OffsetOf(next_block.load(std::memory_order_relaxed), kPage); }

}  // namespace daasim
