#include "gaitlift/core/heap.h"

#include <cstdint>
#include <cstdlib>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#endif

namespace gaitlift {

bool AdviseHugePagesForThreadHeap(std::size_t bytes) {
#if defined(__linux__) && defined(__GLIBC__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (bytes < 2 * kHuge) return false;
  // A block from the top of the arena, freed at once: glibc merges it back
  // into the top chunk, where the next allocations come from.
  void* block = std::malloc(bytes);
  if (block == nullptr) return false;
  const auto begin = reinterpret_cast<std::uintptr_t>(block);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  const bool advised = last > first && madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE) == 0;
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
  AdviseHugePagesForThreadHeap(240u << 20);
}

}  // namespace gaitlift
