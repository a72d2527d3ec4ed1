#include <malloc.h>

#include <iostream>

#include "gaitlift/cli/commands.h"
#include "gaitlift/core/heap.h"

int main(int argc, char** argv) {
  // The solver allocates and frees buffers of a few MiB per segment and
  // stage. glibc serves those from fresh mmap'd pages (each first touch a
  // page fault, 6-12 % of a solve's time on this project's CI machine) and
  // unmaps them on free; kept in the heap they are reused instead.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  // And the heap's first 240 MiB in huge pages: a 10k-frame convert then
  // takes ~2,000 page faults instead of ~16,000, and ~10 % less time (the
  // segment workers do the same for their arenas, robust_segments.cc).
  gaitlift::AdviseHugePagesForThreadHeap(240u << 20);
  return gaitlift::cli::RunCli(argc, argv, std::cout, std::cerr);
}
