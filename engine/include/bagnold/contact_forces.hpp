#pragma once
// The particle pair loop: applies a normal law and a tangential law to every touching pair in the
// neighbour list. (Wall contacts are a pass of their own, wall_forces.hpp, run per thread on its
// own slots through `slot_pass`.) Templated on the laws, so each scene gets one instantiation with
// the unused features compiled out:
//   - Tangential::kHasTorque == false (smooth spheres): no angular velocity is read, no torque is
//     written, no tangential history is stored;
//   - empty History types take no memory and no copying;
//   - Measure == false: no tally is kept (a run pays for stress only on the steps that sample it).
//
// Newton's third law is applied pairwise (half list). Threads (thread_team.hpp) accumulate into private
// force buffers that are summed in a fixed order, so a run is bit-reproducible for a given
// thread count.
//
// Contact history lifetime: a pair's history is value-initialised when the pair enters the list,
// carried across list rebuilds, and reset to T{} on every step the pair is not touching, so a
// contact that opens forgets its past (a re-contact starts fresh).

#include <algorithm>
#include <type_traits>
#include <vector>

#include "bagnold/box.hpp"
#include "bagnold/contact/kinematics.hpp"
#include "bagnold/contact_history.hpp"
#include "bagnold/contact_tally.hpp"
#include "bagnold/neighbour_list.hpp"
#include "bagnold/parallel.hpp"
#include "bagnold/particles.hpp"

namespace bagnold {

/// The default velocities of ContactForces::compute: the ones stored in the particles.
/// (Simulation passes its own, which predicts the end-of-step velocity from stored half-step
/// values; a velocity source has these two members.)
template <int D>
struct StoredVelocity {
  BAGNOLD_FORCE_INLINE Vec<D> v(const Particles<D>& p, std::size_t i) const { return p.v[i]; }
  BAGNOLD_FORCE_INLINE AngVec<D> w(const Particles<D>& p, std::size_t i) const { return p.w[i]; }
};

/// The default `slot_pass` of ContactForces::compute: none (compiled out).
struct NoSlotPass {};

/// Where a thread's pair forces and torques go. DirectSink: into the particles' arrays (one
/// thread). RoutedSink: slots [lo, lo + width) (the thread's own) into the particles' arrays, all
/// others into the thread's buffers, each such slot noted in `touched` (repeats allowed).
template <int D>
struct DirectSink {
  Vec<D>* f;
  AngVec<D>* tau;
  BAGNOLD_FORCE_INLINE void add(std::size_t k, const Vec<D>& force) { f[k] += force; }
  BAGNOLD_FORCE_INLINE void subtract(std::size_t k, const Vec<D>& force) { f[k] -= force; }
  BAGNOLD_FORCE_INLINE void subtract_torque(std::size_t k, const AngVec<D>& torque) { tau[k] -= torque; }
};

template <int D>
struct RoutedSink {
  Vec<D>* f;
  AngVec<D>* tau;
  Vec<D>* f_buf;
  AngVec<D>* tau_buf;
  std::size_t lo, width;
  std::uint32_t* touched;
  std::size_t n_touched = 0;
  BAGNOLD_FORCE_INLINE bool own(std::size_t k) const { return k - lo < width; }  // unsigned: one compare
  BAGNOLD_FORCE_INLINE void add(std::size_t k, const Vec<D>& force) {
    if (own(k)) {
      f[k] += force;
    } else {
      f_buf[k] += force;
      touched[n_touched++] = static_cast<std::uint32_t>(k);
    }
  }
  BAGNOLD_FORCE_INLINE void subtract(std::size_t k, const Vec<D>& force) {
    if (own(k)) {
      f[k] -= force;
    } else {
      f_buf[k] -= force;
      touched[n_touched++] = static_cast<std::uint32_t>(k);
    }
  }
  // not noted: a pair writes the force on every slot whose torque it writes (pair() below)
  BAGNOLD_FORCE_INLINE void subtract_torque(std::size_t k, const AngVec<D>& torque) {
    (own(k) ? tau : tau_buf)[k] -= torque;
  }
};

template <int D, class Normal, class Tangential>
class ContactForces {
 public:
  using NormalHistory = typename Normal::History;
  using TangentialHistory = typename Tangential::History;
  static constexpr bool kTorque = Tangential::kHasTorque;
  static constexpr bool kNormalHistory = !std::is_empty_v<NormalHistory>;
  static constexpr bool kTangentialHistory = !std::is_empty_v<TangentialHistory>;

  using PairHistory = ContactHistory<Normal, Tangential>;
  static constexpr bool kHistory = kNormalHistory || kTangentialHistory;

  ContactForces(Normal normal, Tangential tangential) : normal_(normal), tangential_(tangential) {}

  const Normal& normal_law() const { return normal_; }
  const Tangential& tangential_law() const { return tangential_; }

  // The loop visits only the active pairs (neighbour_list.hpp), so the history of every inactive
  // pair is kept at its reset value: a pair touching at the last step cannot be a prune skin
  // apart now, so this normally finds them reset already; it keeps "not visited => not
  // touching" exact whatever the step size.

  /// Call after every neighbour-list build, so history follows its pair.
  void on_rebuild(const NeighbourList<D>& nl) {
    if constexpr (kHistory) {
      nl.carry_over(history_);
      reset_except(nl.active, history_.size());
    }
  }

  /// Call after every prune: only pairs active before it can hold a history (merge of two
  /// ascending index lists, ~half the list, against all pairs after a build).
  void on_prune(const NeighbourList<D>& nl) {
    if constexpr (kHistory) {
      const std::uint32_t* next = nl.active.data();
      const std::uint32_t* const end = next + nl.active.size();
      for (const std::uint32_t k : nl.previous_active) {
        while (next != end && *next < k) ++next;
        if (next == end || *next != k) history_[k] = PairHistory{};
      }
    }
  }

  std::vector<PairHistory>& history() { return history_; }
  const std::vector<PairHistory>& history() const { return history_; }

  /// Zero the force (and torque) accumulators and add all contact forces (Zeroed: the caller
  /// has zeroed p.f and p.tau already, in a pass of its own over the particles).
  /// `threads` is explicit (not a global default) so results depend only on arguments.
  /// `vel` gives the velocities the laws see (StoredVelocity: p.v and p.w as they are).
  /// `slot_pass(lo, hi, t, tally)`: forces that act on one particle each (walls), run by thread t
  /// on the slots [lo, hi) it owns, after the pair forces on them are complete (one thread: on all
  /// slots, after the pairs).
  template <bool Measure, bool Zeroed = false, class Velocity = StoredVelocity<D>, class SlotPass = NoSlotPass>
  void compute(Particles<D>& p, const Box<D>& box, const NeighbourList<D>& nl, double dt,
               ContactTally<D>* tally = nullptr, int threads = 1, const Velocity& vel = {},
               const SlotPass& slot_pass = {}) {
    constexpr bool kSlotPass = !std::is_same_v<SlotPass, NoSlotPass>;
    const std::size_t n = p.size();
    AngVec<D>* tau = kTorque ? p.tau.data() : nullptr;
    if (threads <= 1) {  // inline, outside the thread team (parallel.hpp says why)
      if (!Zeroed) clear(p.f.data(), tau, 0, n);
      DirectSink<D> sink{p.f.data(), tau};
      pairs_in<Measure>(p, box, nl, dt, 0, nl.n_active(), sink, tally, vel);
      if constexpr (kSlotPass) slot_pass(std::size_t{0}, n, 0, tally);
      return;
    }
    ensure_buffers(n, threads, nl.n_active());
    std::vector<ContactTally<D>> tallies(Measure ? threads : 0);
    for (auto& tl : tallies) tl.keep_contacts = tally && tally->keep_contacts;
    ThreadTeam& team = thread_team(threads);
    const auto job = [&](int t) {
      // Pairs in equal contiguous blocks (not rows: in a half list of randomly ordered slots the
      // first half of the rows holds three quarters of the pairs). Rows are ascending and
      // partners lie above their owner, so the slots of block t's pairs start at its first
      // owner: a thread owns the slots from there to the next block's first owner (thread 0 from
      // slot 0, the last thread to slot n - 1), writes its pairs' forces on
      // them straight into p.f, and the rest into its buffer (with particles.order = "layers" the
      // rest is a thin band: pairs across the split and across the periodic y face). After the
      // barrier each thread adds, on its own slots, the other threads' buffered contributions in
      // thread order: a sum fixed by the thread count. (Before, thread 1 buffered everything and
      // then added half the box's slots alone: 0.15 s of a 1.5 s forces phase, N = 10 000.)
      const std::size_t n_pairs = nl.n_active();
      const std::size_t m_lo = block_begin(n_pairs, threads, t), m_hi = block_begin(n_pairs, threads, t + 1);
      const auto first_owner = [&](int s) -> std::size_t {
        if (s == 0) return 0;
        const std::size_t m = block_begin(n_pairs, threads, s);
        return m < n_pairs ? nl.owner[nl.active[m]] : n;
      };
      const std::size_t lo = first_owner(t), hi = t + 1 < threads ? first_owner(t + 1) : n;
      if (t == 0 && !Zeroed) clear(p.f.data(), kTorque ? p.tau.data() : nullptr, 0, n);
      RoutedSink<D> sink{p.f.data(), kTorque ? p.tau.data() : nullptr, force_buf_[t].data(),
                         kTorque ? torque_buf_[t].data() : nullptr, lo, hi - lo, touched_[t].data()};
      ContactTally<D>* my_tally = Measure ? &tallies[t] : nullptr;
      if (!Zeroed) team.barrier();  // p.f cleared before any thread adds to it
      pairs_in<Measure>(p, box, nl, dt, m_lo, m_hi, sink, my_tally, vel);
      n_touched_[t] = sink.n_touched;
      team.barrier();
      for (int s = 0; s < threads; ++s) {
        if (s == t) continue;
        Vec<D>* const fs = force_buf_[s].data();
        AngVec<D>* const ts = kTorque ? torque_buf_[s].data() : nullptr;
        const std::uint32_t* const touched = touched_[s].data();
        for (std::size_t q = 0; q < n_touched_[s]; ++q) {
          const std::size_t k = touched[q];
          if (k - lo >= hi - lo) continue;  // another thread's slot
          // a slot noted twice adds zero the second time: the buffer is zeroed as it is read
          p.f[k] += fs[k];
          fs[k].setZero();
          if constexpr (kTorque) {
            p.tau[k] += ts[k];
            ts[k].setZero();
          }
        }
      }
      if constexpr (kSlotPass) slot_pass(lo, hi, t, my_tally);
    };
    team.run(job);
    if constexpr (Measure) {
      if (tally) {
        for (const auto& tl : tallies) tally->merge(tl);
      }
    }
  }

  /// Ground truth for tests: every pair i < j by brute force, fresh histories, one thread.
  void compute_all_pairs_reference(Particles<D>& p, const Box<D>& box, double dt) const {
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n; ++i) {
      p.f[i].setZero();
      if constexpr (kTorque) p.tau[i].setZero();
    }
    DirectSink<D> sink{p.f.data(), kTorque ? p.tau.data() : nullptr};
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        if (p.fixed[i] && p.fixed[j]) continue;
        PairHistory h{};
        const PairImage<D> img = box.image(p.x[i] - p.x[j]);
        const double reach = p.radius[i] + p.radius[j];
        if (img.r2 >= reach * reach) continue;
        pair<false>(normal_, tangential_, StoredVelocity<D>{}, p, img, reach, i, j, dt, kHistory ? &h : nullptr,
                    sink, nullptr);
      }
    }
  }

 private:
  // history of every pair [0, n) not in `keep` (ascending) back to its reset value
  void reset_except(const std::vector<std::uint32_t>& keep, std::size_t n) {
    auto next = keep.begin();
    for (std::size_t k = 0; k < n; ++k) {
      if (next != keep.end() && *next == k) {
        ++next;
      } else {
        history_[k] = PairHistory{};
      }
    }
  }

  void clear(Vec<D>* f, AngVec<D>* tau, std::size_t lo, std::size_t hi) const {
    for (std::size_t i = lo; i < hi; ++i) f[i].setZero();
    if constexpr (kTorque) {
      for (std::size_t i = lo; i < hi; ++i) tau[i].setZero();
    }
  }

  template <bool Measure, class Velocity, class Sink>
  void pairs_in(const Particles<D>& p, const Box<D>& box, const NeighbourList<D>& nl, double dt,
                std::size_t m_lo, std::size_t m_hi, Sink& sink_out, ContactTally<D>* tally,
                const Velocity velocity) {
    Sink sink = sink_out;  // a local copy, held in registers (see below); written back at the end
    // Private copies of the box and the laws: the loop stores doubles (forces) through pointers,
    // and any double the compiler cannot prove private (a member, a referenced object) would be
    // reloaded after every store.
    const Box<D> b = box;
    const Normal normal = normal_;
    const Tangential tangential = tangential_;
    const std::uint32_t* const active = nl.active.data();
    const std::uint32_t* const owner = nl.owner.data();
    const std::uint32_t* const partner = nl.partner.data();
    const PairShift<D>* const shift = nl.shift.data();
    const Vec<D>* const x = p.x.data();
    const double* const radius = p.radius.data();
    PairHistory* const history = history_.data();
    // One flat loop over the active pairs [m_lo, m_hi) (neighbour_list.hpp: pruning), not a
    // loop per row: rows hold 0-3 pairs, and the inner loop's unpredictable trip count cost a
    // branch miss per row.
    for (std::size_t m = m_lo; m < m_hi; ++m) {
      const std::uint32_t k = active[m];
      PairHistory* h = kHistory ? history + k : nullptr;
      const std::uint32_t i = owner[k], j = partner[k];
      // the list keeps each pair's image current (general image() in the reference)
      const PairImage<D> img = b.image_shifted(x[i], x[j], shift[k]);
      const double reach = radius[i] + radius[j];
      if (img.r2 >= reach * reach) {  // most listed pairs: not touching, so no history either
        if constexpr (kHistory) *h = PairHistory{};
        continue;
      }
      pair<Measure>(normal, tangential, velocity, p, img, reach, i, j, dt, h, sink, tally);
    }
    sink_out = sink;
  }

  template <bool Measure, class Velocity, class Sink>
  BAGNOLD_FORCE_INLINE static void pair(const Normal& normal_law, const Tangential& tangential_law,
                                        const Velocity& vel, const Particles<D>& p, const PairImage<D>& img,
                                        double reach, std::size_t i, std::size_t j, double dt, PairHistory* h,
                                        Sink& sink, ContactTally<D>* tally) {
    // a touching pair: img.r2 < reach^2 with reach = r_i + r_j (the callers test it)
    const double dist = std::sqrt(img.r2);
    ContactKinematics<D> c;
    c.n = img.dr * (1.0 / dist);  // one division, not three
    c.overlap = reach - dist;
    Vec<D> vrel = vel.v(p, i) - vel.v(p, j);
    vrel[0] -= img.dvx;
    c.overlap_rate = -vrel.dot(c.n);
    c.m_eff = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
    c.r_eff = p.radius[i] * p.radius[j] / reach;
    c.dt = dt;
    NormalHistory dummy_n{};
    TangentialHistory dummy_t{};
    const double fn = normal_law.force(c, kHistory ? h->normal : dummy_n);
    Vec<D> force = fn * c.n;
    if constexpr (kTorque) {
      // Contact point at the middle of the overlap: r_i - delta/2 from i's centre along -n,
      // r_j - delta/2 from j's along +n. The two lever arms then add up to |r_ij|, so both bodies
      // feel the tangential force at the same point and tau_i + tau_j + r_ij x F_ij = 0 (angular
      // momentum is conserved). Arms of r_i and r_j (as before) add up to |r_ij| + delta and
      // created a spurious couple delta n x ft at every frictional contact
      // (tests/cpp/test_contact_properties.cpp). LAMMPS pair granular uses the same r - delta/2.
      // Arms: arm_i = -a_i n, arm_j = +a_j n. Written with one cross product each way:
      //   w_i x arm_i - w_j x arm_j = -(a_i w_i + a_j w_j) x n,
      //   tau_i += arm_i x ft = -a_i (n x ft),  tau_j -= arm_j x ft = -a_j (n x ft).
      const double a_i = p.radius[i] - 0.5 * c.overlap;
      const double a_j = p.radius[j] - 0.5 * c.overlap;
      const AngVec<D> w_sum = a_i * vel.w(p, i) + a_j * vel.w(p, j);
      const Vec<D> vc = vrel - cross<D>(w_sum, c.n);
      c.vt = vc - vc.dot(c.n) * c.n;
      const Vec<D> ft = tangential_law.force(c, fn, kHistory ? h->tangential : dummy_t);
      force += ft;
      const AngVec<D> n_x_ft = cross<D>(c.n, ft);
      sink.subtract_torque(i, a_i * n_x_ft);
      sink.subtract_torque(j, a_j * n_x_ft);
    }
    sink.add(i, force);
    sink.subtract(j, force);
    if constexpr (Measure) {
      tally->contact_stress_sum += img.dr * force.transpose();
      ++tally->contacts;
      tally->overlap_sum += c.overlap;
      tally->record_overlap(c.overlap, c.overlap / reach, i, j);
      if (tally->keep_contacts) {
        tally->keep_pair(p.x[i], img.dr, p.radius[i], c.overlap, p.fixed[i], p.fixed[j], force);
      }
    }
  }

  // the per-thread buffers (zero on allocation and after every compute) and lists of the slots
  // each thread wrote to its buffer (at most two per pair of its block; sized for all pairs, as
  // the runtime may give fewer threads than asked)
  void ensure_buffers(std::size_t n, int n_threads, std::size_t n_pairs) {
    if (static_cast<int>(force_buf_.size()) != n_threads || force_buf_[0].size() != n) {
      force_buf_.assign(n_threads, std::vector<Vec<D>>(n, Vec<D>::Zero()));
      torque_buf_.assign(n_threads, kTorque ? std::vector<AngVec<D>>(n, AngVec<D>::Zero()) : std::vector<AngVec<D>>{});
      touched_.assign(n_threads, {});
      n_touched_.assign(n_threads, 0);
    }
    const std::size_t most = 2 * n_pairs + 2;
    for (auto& t : touched_) {
      if (t.size() < most) t.resize(most);
    }
  }

  Normal normal_;
  Tangential tangential_;
  std::vector<PairHistory> history_;
  std::vector<std::vector<Vec<D>>> force_buf_;  ///< per thread: forces on slots it does not own
  std::vector<std::vector<AngVec<D>>> torque_buf_;
  std::vector<std::vector<std::uint32_t>> touched_;  ///< per thread: the slots of its buffer written
  std::vector<std::size_t> n_touched_;
};

}  // namespace bagnold
