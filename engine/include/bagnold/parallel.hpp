#pragma once
// Loops over particle slots on a given number of threads (thread_team.hpp).
//
// With one thread the loop runs inline, outside any team (under OpenMP, an `if (false)` or
// `num_threads(1)` parallel region still called into libgomp, which on this machine made ~8 futex
// system calls per step and cost 10 % of a 1000-sphere run: perf, reports/performance/PROFILE.md).
// With more threads each gets one contiguous block of slots (the same split on every call), so
// results are bit-reproducible for a given thread count.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "bagnold/thread_team.hpp"

namespace bagnold {

/// First slot of thread t's block when n slots are split over `threads` threads.
inline std::size_t block_begin(std::size_t n, int threads, int t) {
  return n * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
}

/// Run job(t) for t = 0 .. threads - 1, each on its own thread of the team of that size (t = 0
/// on the caller); one thread: job(0), inline.
template <class Job>
void on_threads(int threads, Job job) {
  if (threads <= 1) {
    job(0);
    return;
  }
  thread_team(threads).run(job);
}

/// A reduction over slots [0, n): `body(lo, hi)` returns the partial result of a block, one block
/// per thread, and the partials are combined left to right with `combine(a, b)` (a from the
/// lower block). One thread: `body(0, n)`, inline, so its result is exactly the serial loop's;
/// more threads give the same result to rounding, the same for every run at that count.
template <class T, class Body, class Combine>
T reduce_blocks(std::size_t n, int threads, Body body, Combine combine) {
  if (threads <= 1) return body(std::size_t{0}, n);
  std::vector<T> part(static_cast<std::size_t>(threads));
  on_threads(threads, [&](int t) { part[t] = body(block_begin(n, threads, t), block_begin(n, threads, t + 1)); });
  T out = part[0];
  for (int t = 1; t < threads; ++t) out = combine(out, part[t]);
  return out;
}

}  // namespace bagnold
