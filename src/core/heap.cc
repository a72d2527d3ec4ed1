#include "gaitlift/core/heap.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#endif

namespace gaitlift {
namespace {

constexpr std::size_t kMiB = std::size_t{1} << 20;
constexpr std::size_t kSolverHeapBytes = 240 * kMiB;

// Advises the whole 2 MiB pages inside [block, block + bytes).
bool AdviseHugePages(void* block, std::size_t bytes) {
#if defined(__linux__) && defined(__GLIBC__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = 2 * kMiB;
  const auto begin = reinterpret_cast<std::uintptr_t>(block);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  return last > first && madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE) == 0;
#else
  (void)block;
  (void)bytes;
  return false;
#endif
}

}  // namespace

bool AdviseHugePagesForThreadHeap(std::size_t bytes) {
#if defined(__linux__) && defined(__GLIBC__) && defined(MADV_HUGEPAGE)
  if (bytes < 4 * kMiB) return false;
  // A block from the top of the arena, freed at once: glibc merges it back
  // into the top chunk, where the next allocations come from.
  void* block = std::malloc(bytes);
  if (block == nullptr) return false;
  const bool advised = AdviseHugePages(block, bytes);
  std::free(block);
  return advised;
#else
  (void)bytes;
  return false;
#endif
}

void ConfigureHeapForSolver() {
#if defined(__linux__) && defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
  // A 10k-frame convert then takes ~2,000 page faults instead of ~16,000
  // (the segment workers advise their own arenas, robust_segments.cc).
  AdviseHugePagesForThreadHeap(kSolverHeapBytes);
}

void ConfigureHeapForInput(std::size_t input_bytes) {
  constexpr std::size_t kMaxBytes = 8192 * kMiB;
  const std::size_t want = std::min(input_bytes, kMaxBytes / 8) * 8;
  if (want <= kSolverHeapBytes) return;
  // Not under AddressSanitizer: its allocator is not glibc's, and it would
  // poison and quarantine the gigabytes allocated here.
#if defined(__linux__) && defined(__GLIBC__) && defined(MADV_HUGEPAGE) && !GAITLIFT_SANITIZED_ALLOCATOR
  // Blocks below 1.5 GiB from the heap; -1: never trimmed, so the freed
  // span stays (mallopt takes an int, hence chunks of 1 GiB).
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(1536 * kMiB));
  mallopt(M_TRIM_THRESHOLD, -1);
  // Consecutive blocks from the top chunk lie end to end; freed, they merge
  // back into it.
  constexpr std::size_t kChunk = 1024 * kMiB;
  std::vector<void*> blocks;
  for (std::size_t left = want; left >= 4 * kMiB;) {
    const std::size_t n = std::min(left, kChunk);
    void* block = std::malloc(n);
    if (block == nullptr) break;
    AdviseHugePages(block, n);
    blocks.push_back(block);
    left -= n;
  }
  for (auto it = blocks.rbegin(); it != blocks.rend(); ++it) std::free(*it);
#endif
}

}  // namespace gaitlift
