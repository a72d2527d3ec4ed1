#include "gaitlift/core/heap.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace gaitlift {
namespace {

// Whether glibc's malloc serves this process (not a sanitizer's allocator).
bool GlibcMalloc() {
#if GAITLIFT_SANITIZED_ALLOCATOR || !defined(__GLIBC__)
  return false;
#else
  return true;
#endif
}

// The kernel's THP mode ("always", "madvise" or "never"), or "" when it has none.
std::string ThpMode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(in, line);
  const size_t a = line.find('['), b = line.find(']');
  return a == std::string::npos || b == std::string::npos ? "" : line.substr(a + 1, b - a - 1);
}

// AnonHugePages of the mapping that holds p, in kB (-1 when not found).
long HugeKbAt(const void* p) {
  std::ifstream in("/proc/self/smaps");
  const auto addr = reinterpret_cast<std::uintptr_t>(p);
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= addr && addr < hi;
      continue;
    }
    if (inside && line.rfind("AnonHugePages:", 0) == 0) return std::strtol(line.c_str() + 14, nullptr, 10);
  }
  return -1;
}

// Memory allocated after the advice, in this thread's arena, is backed by
// huge pages once touched: the property the solver's speed depends on.
void ExpectHugePagesAfterAdvice() {
  ASSERT_TRUE(AdviseHugePagesForThreadHeap(48u << 20));
  const size_t bytes = 16u << 20;
  auto* p = static_cast<char*>(std::malloc(bytes));
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, bytes);
  // Its middle: the block may begin below the first 2 MiB boundary of the
  // advised span, which the kernel keeps as a mapping of its own.
  EXPECT_GE(HugeKbAt(p + bytes / 2), 2048) << "a 16 MiB block in the advised heap is not in huge pages";
  std::free(p);
}

TEST(Heap, AdvisedHeapIsBackedByHugePages) {
  const std::string mode = ThpMode();
  if (mode != "always" && mode != "madvise") GTEST_SKIP() << "the kernel offers no transparent huge pages";
  if (!GlibcMalloc()) GTEST_SKIP() << "not glibc's malloc (a sanitizer build)";
  ConfigureHeapForSolver();
  ExpectHugePagesAfterAdvice();
}

TEST(Heap, WorkerThreadArenaToo) {
  const std::string mode = ThpMode();
  if (mode != "always" && mode != "madvise") GTEST_SKIP() << "the kernel offers no transparent huge pages";
  if (!GlibcMalloc()) GTEST_SKIP() << "not glibc's malloc (a sanitizer build)";
  ConfigureHeapForSolver();
  std::thread worker(ExpectHugePagesAfterAdvice);
  worker.join();
}

// A buffer of a large input (the 1M-frame convert's input text, tracks,
// BVH: 300-650 MB each) is beyond the solver's 256 MiB heap limit: without
// ConfigureHeapForInput it is mmap'd on its own, in 4 KiB pages (where the
// kernel's THP mode is "madvise", as on the CI machine).
TEST(Heap, LargeInputBuffersComeFromTheAdvisedHeap) {
  const std::string mode = ThpMode();
  if (mode != "always" && mode != "madvise") GTEST_SKIP() << "the kernel offers no transparent huge pages";
  if (!GlibcMalloc()) GTEST_SKIP() << "not glibc's malloc (a sanitizer build)";
  ConfigureHeapForSolver();
  ConfigureHeapForInput(100u << 20);  // 800 MiB advised.
  const size_t bytes = 400u << 20;
  auto* p = static_cast<char*>(std::malloc(bytes));
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, bytes);
  EXPECT_GE(HugeKbAt(p + bytes / 2), 300 << 10) << "a 400 MiB block after ConfigureHeapForInput is not in huge pages";
  std::free(p);
}

TEST(Heap, TooSmallARequestIsRefused) { EXPECT_FALSE(AdviseHugePagesForThreadHeap(1u << 20)); }

}  // namespace
}  // namespace gaitlift
