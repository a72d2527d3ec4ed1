// Heap tuning for the solver's large, short-lived buffers.
//
// On this project's CI machine (a VM) each first touch of a 4 KiB page costs
// about 10 us, and a 10k-frame convert touches ~16,000 of them (its working
// set: the normal equations, the factor's panels, the residual blocks).
// Backed by 2 MiB transparent huge pages, a region faults once per 2 MiB.
#pragma once

#include <cstddef>

// 1 when a sanitizer's allocator replaces glibc's malloc (GCC says so with
// __SANITIZE_*__, clang with __has_feature): the heap tuning is then off.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define GAITLIFT_SANITIZED_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define GAITLIFT_SANITIZED_ALLOCATOR 1
#endif
#endif
#ifndef GAITLIFT_SANITIZED_ALLOCATOR
#define GAITLIFT_SANITIZED_ALLOCATOR 0
#endif

namespace gaitlift {

// Grows the calling thread's malloc arena by `bytes` and advises the kernel
// to back that span with transparent huge pages (madvise(MADV_HUGEPAGE)),
// so that later allocations from it fault 2 MiB at a time. Nothing is
// touched: resident memory grows only as the memory is used. It holds as
// long as the heap keeps the freed span (gaitlift's main() sets glibc's
// trim threshold above it); with another C library, or where the kernel
// does not offer huge pages on advice, it does nothing. Returns whether the
// advice was taken.
bool AdviseHugePagesForThreadHeap(std::size_t bytes);

// The process's malloc set for the solver, once at start-up before any
// thread: buffers up to 256 MiB come from the heap and stay there when
// freed (glibc would otherwise mmap them fresh for every segment and stage,
// each first touch a page fault, and unmap them on free), and the main
// heap's first 240 MiB are advised into huge pages. gaitlift's main() and
// the solver benchmark call it; a program using the library may.
void ConfigureHeapForSolver();

// For inputs whose working set outgrows that: with a tracks file of
// `input_bytes`, buffers up to 1.5 GiB come from the heap and are kept
// there, and 8x the file (the working set measured: 9.5x at 100k frames,
// 7.9x at 1M; at most 8 GiB) is advised into huge pages. A 1M-frame
// convert's input text, tracks and BVH are each 300-650 MB: mmap'd apart,
// they faulted 4 KiB at a time (~700,000 faults) and each new buffer was
// faulted afresh. Does nothing for files under 30 MB (whose 8x is within
// the solver's 240 MiB); call it before the solver's threads start.
void ConfigureHeapForInput(std::size_t input_bytes);

}  // namespace gaitlift
