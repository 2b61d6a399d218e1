#pragma once
/// @file heap.hpp
/// The programs' heap policy (not the libraries': a process-wide setting is its main()'s).
///
/// On this VM a page touched for the first time costs ~12 us (a minor fault; `bench` figures
/// in server/README.md), so a K=1000 plan (88 kB) landing in fresh memory costs ~0.3 ms per
/// copy. glibc returns freed memory to the kernel eagerly: a thread arena's top above 128 kB
/// is trimmed (MADV_DONTNEED) and blocks from 128 kB up are mmapped per allocation, so a
/// process that frees and reallocates its plans faults them in again and again.

#include <cstddef>

namespace tlqr::runtime {

/// Keeps freed memory in the process: one arena for every thread, no trimming, no mmap below
/// 16 MB; then touches `reserve_bytes` of heap once and frees it, so that the heap can grow
/// that far (a cache filling up, say) on pages already resident. The price: the process keeps
/// its peak heap. Call at the top of main(), before any thread is started. Returns the bytes
/// reserved.
std::size_t KeepFreedMemory(std::size_t reserve_bytes = 0);

}  // namespace tlqr::runtime
