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
#include <vector>

namespace bagnold {

/// First slot of thread t's block when n slots are split over `threads` threads.
inline std::size_t block_begin(std::size_t n, int threads, int t) {
  return n * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
}

/// A reduction over slots [0, n): `body(lo, hi)` returns the partial result of a block, one block
/// per thread, and the partials are combined left to right with `combine(a, b)` (a from the
/// lower block). One thread: `body(0, n)`, inline, so its result is exactly the serial loop's;
/// more threads give the same result to rounding, the same for every run at that count.
template <class T, class Body, class Combine>
T reduce_blocks(std::size_t n, int threads, Body body, Combine combine) {
  if (threads <= 1) return body(std::size_t{0}, n);
  std::vector<T> part(static_cast<std::size_t>(threads));
  int team = 1;
#pragma omp parallel num_threads(threads)
  {
    const int size = omp_get_num_threads(), t = omp_get_thread_num();  // size: may be below `threads`
    if (t == 0) team = size;
    part[t] = body(block_begin(n, size, t), block_begin(n, size, t + 1));
  }
  T out = part[0];
  for (int t = 1; t < team; ++t) out = combine(out, part[t]);
  return out;
}

}  // namespace bagnold
