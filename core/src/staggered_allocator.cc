#include "daasim/core/staggered_allocator.h"

#include <atomic>
#include <cstdint>
#include <new>

namespace daasim {
namespace {

constexpr size_t kPage = 4096, kLine = 64;
constexpr size_t kStepLines = 39;  // 64 lines / φ ≈ 39.6; odd, so 64 blocks use all 64 offsets
std::atomic<uint32_t> next_block{0};

size_t OffsetOf(uint32_t block) { return block * kStepLines % (kPage / kLine) * kLine; }

}  // namespace

void* AllocateStaggered(size_t bytes) {
  if (bytes > SIZE_MAX - kPage) throw std::bad_alloc();
  const size_t offset = OffsetOf(next_block.fetch_add(1, std::memory_order_relaxed));
  char* page = static_cast<char*>(::operator new (bytes + offset, std::align_val_t{kPage}));
  return page + offset;
}

void FreeStaggered(void* block) noexcept {
  if (block == nullptr) return;
  const auto page = reinterpret_cast<uintptr_t>(block) & ~uintptr_t{kPage - 1};
  ::operator delete (reinterpret_cast<void*>(page), std::align_val_t{kPage});
}

size_t NextStaggerOffset() { return OffsetOf(next_block.load(std::memory_order_relaxed)); }

}  // namespace daasim
