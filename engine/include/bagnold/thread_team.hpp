#pragma once
// A fixed team of threads that runs one job on all of its members at a time, with a barrier.
//
// Why not OpenMP's parallel regions: measured on this project's 2-vCPU machine (PROFILE.md,
// session 6), libgomp took 2.5-3.4 us per fork-join and 1.2-1.6 us per barrier, with a futex
// system call on every one even while spinning, and LLVM's libomp 1.5-2.2 and 0.84-1.0 us; a 1000-sphere
// step takes ~6.5 us on one thread and opens two regions. This team's costs follow the cache line
// round trip between the two vCPUs, which the host changes over minutes: with a ~0.45-0.5 us
// round trip a fork-join costs 0.6-0.8 us and a barrier 0.3-0.5 us, with ~0.19 us 0.1-0.2 and
// 0.06-0.08 us (libgomp's stay the same: they are system calls). bench_engine's BM_Team* time them.
//
// Waiting: a member that waits (for a job, for the others at the barrier, the caller for the
// job's end) spins for up to kSpinMicroseconds, then sleeps in std::atomic::wait (a futex); a
// notify costs a system call only when someone sleeps (libstdc++ counts waiters). The bound
// keeps a loaded machine usable: libgomp's default spin (then sleep) made 2-thread steps up to
// 1000x slower there, while sleeping at once (OMP_WAIT_POLICY=PASSIVE) costs ~20 us per wake.
//
// Use: one job at a time, from one calling thread; a job must not start another (no nesting),
// and every member of a job must reach each barrier or none may (a barrier waits for all).
// An exception in a job is rethrown by run() after every member has finished; a member that
// throws past a barrier leaves the others waiting, so jobs with barriers must not throw.
#include <atomic>
#include <chrono>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace bagnold {

class ThreadTeam {
 public:
  /// How long a waiting member spins before it sleeps (see the top comment): several
  /// 1000-sphere steps, so that a member stays awake between the jobs of consecutive steps and
  /// sleeps only across the run loop's output; a choice, not tuned by measurement.
  static constexpr double kSpinMicroseconds = 50.0;

  /// A team of `size` members: the caller of run() and size - 1 threads started here.
  explicit ThreadTeam(int size) : size_(size < 1 ? 1 : size), slots_(static_cast<std::size_t>(size_)) {
    for (int t = 1; t < size_; ++t) threads_.emplace_back([this, t] { serve(t); });
  }
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;
  ~ThreadTeam() {
    stopping_ = true;
    post();
    for (auto& th : threads_) th.join();
  }

  int size() const { return size_; }

  /// Run job(t) on every member t = 0 .. size - 1 (t = 0 on the calling thread); returns when
  /// all have finished. Everything written before the call is visible to the job, and
  /// everything the job writes is visible after it.
  template <class Job>
  void run(const Job& job) {
    if (busy_.exchange(true, std::memory_order_relaxed))
      throw std::logic_error("ThreadTeam::run called while a job is running (jobs cannot nest)");
    invoke_ = [](const void* j, int t) { (*static_cast<const Job*>(j))(t); };
    job_ = &job;
    const unsigned epoch = post();
    run_member(0);
    for (int t = 1; t < size_; ++t) await_value(slots_[t].done, epoch);
    busy_.store(false, std::memory_order_relaxed);
    for (auto& s : slots_) {
      if (s.error) std::rethrow_exception(std::exchange(s.error, nullptr));
    }
  }

  /// Inside a job: wait until every member has arrived here; what each wrote before arriving is
  /// visible to all after.
  void barrier() {
    const unsigned generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == static_cast<unsigned>(size_)) {
      arrived_.store(0, std::memory_order_relaxed);  // before the release below: no one is past it yet
      generation_.store(generation + 1, std::memory_order_release);
      generation_.notify_all();
    } else {
      await_change(generation_, generation);
    }
  }

 private:
  struct alignas(64) Slot {  // one cache line per member: members never write each other's line
    std::atomic<unsigned> done{0};  ///< the epoch of the last job this member finished
    std::exception_ptr error;
  };

  unsigned post() {
    const unsigned epoch = epoch_.load(std::memory_order_relaxed) + 1;
    epoch_.store(epoch, std::memory_order_release);
    epoch_.notify_all();
    return epoch;
  }

  void run_member(int t) {
    try {
      invoke_(job_, t);
    } catch (...) {
      slots_[t].error = std::current_exception();
    }
  }

  void serve(int t) {
    unsigned seen = 0;
    for (;;) {
      await_change(epoch_, seen);
      seen = epoch_.load(std::memory_order_acquire);
      if (stopping_) return;
      run_member(t);
      slots_[t].done.store(seen, std::memory_order_release);
      slots_[t].done.notify_one();
    }
  }

  // Spin (bounded by kSpinMicroseconds, the clock read every 64 polls), then sleep.
  template <class Pred>
  static void await(const std::atomic<unsigned>& a, Pred ready) {
    unsigned v = a.load(std::memory_order_acquire);
    if (ready(v)) return;
    const auto start = std::chrono::steady_clock::now();
    const auto budget = std::chrono::duration<double, std::micro>(kSpinMicroseconds);
    for (unsigned polls = 1;; ++polls) {
      pause();
      v = a.load(std::memory_order_acquire);
      if (ready(v)) return;
      if (polls % 64 == 0 && std::chrono::steady_clock::now() - start > budget) break;
    }
    for (;;) {
      a.wait(v, std::memory_order_acquire);
      v = a.load(std::memory_order_acquire);
      if (ready(v)) return;
    }
  }
  static void await_change(const std::atomic<unsigned>& a, unsigned old) {
    await(a, [old](unsigned v) { return v != old; });
  }
  static void await_value(const std::atomic<unsigned>& a, unsigned want) {
    await(a, [want](unsigned v) { return v == want; });
  }
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }

  const int size_;
  alignas(64) std::atomic<bool> busy_{false};  ///< a job is running (run() refuses to nest)
  alignas(64) std::atomic<unsigned> epoch_{0};  ///< bumped by run(): a new job (or stop) is posted
  void (*invoke_)(const void*, int) = nullptr;  ///< on epoch_'s line: a member reads both at once
  const void* job_ = nullptr;
  std::atomic<bool> stopping_{false};
  alignas(64) std::atomic<unsigned> arrived_{0};
  alignas(64) std::atomic<unsigned> generation_{0};
  std::vector<Slot> slots_;
  std::vector<std::thread> threads_;
};

/// The process's team of `threads` members, started at the first call with that count and kept
/// until exit (threads cost nothing while they sleep). Calls must come from one thread at a time.
inline ThreadTeam& thread_team(int threads) {
  static std::mutex mutex;
  static std::vector<std::unique_ptr<ThreadTeam>> teams;  // index: threads
  const std::lock_guard<std::mutex> lock(mutex);
  const auto k = static_cast<std::size_t>(threads < 1 ? 1 : threads);
  if (teams.size() <= k) teams.resize(k + 1);
  if (!teams[k]) teams[k] = std::make_unique<ThreadTeam>(static_cast<int>(k));
  return *teams[k];
}

}  // namespace bagnold
