#pragma once
// Loops over particle slots on a given number of OpenMP threads.
//
// With one thread the loop runs inline, outside the OpenMP runtime: an `if (false)` or
// `num_threads(1)` parallel region still calls into libgomp, which on this machine made ~8 futex
// system calls per step and cost 10 % of a 1000-sphere run (perf, reports/performance/PROFILE.md).
// With more threads each gets one contiguous block of slots (the same split on every call), so
// results are bit-reproducible for a given thread count.
#include <omp.h>

#include <algorithm>
#include <cstddef>

namespace bagnold {

/// First slot of thread t's block when n slots are split over `threads` threads.
inline std::size_t block_begin(std::size_t n, int threads, int t) {
  return n * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
}

}  // namespace bagnold
