#pragma once
// One simulation: particles, box, neighbour list and contact loop, advanced by velocity Verlet.
//
// Order of one time step (forces f(t) are known on entry; ARCHITECTURE.md says the same):
//   1. half kick    v_half = v + dt/2 (f/m + g),  w_half = w + dt/2 tau/I  (free particles only)
//   2. drift        x += v_half dt, wrapped through the box only if it left (Lees-Edwards
//                   re-insertion)
//   3. neighbours   the step's largest flow-relative speed, for the skin rule
//   4. predict      f(t), tau(t) kept for v* = v_half + dt/2 a(t), the velocity the contact
//                   loop sees (computed there, per touching pair); f, tau cleared
//                   (1-4: kick_drift_predict: a pass over the flat x, v, f arrays, one over
//                   the particles, a buffer swap)
//   5. box advance  the Lees-Edwards offset moves by gamma_dot L_y dt; rebuild the list if the
//                   skin rule says so (history is carried over), else refresh the pairs' stored
//                   images if the offset wrapped and prune the list if its rule says so
//                   (neighbour_list.hpp); forces f(t+dt), tau(t+dt) from
//                   the contact loop (with a tally when measuring)
//   6. half kick    v(t+dt) = v_half + dt/2 a(t+dt): deferred. p.v keeps v_half, and the next
//                   step's pass (1) computes v(t+dt) and v_half(t+3dt/2) from one load of f, with
//                   the same arithmetic as the separate pass (so bit-identical); anything that
//                   reads the state between steps (particles(), checkpoint()) first completes
//                   the kick (synchronise: 7 % of a dense frictional run as a pass of its own)
// Fixed particles keep their prescribed velocity and still drift.
// Accuracy of a dissipative contact: the dashpot force jumps at both ends of a contact, so for
// strongly damped laws a contact end falling awkwardly between two steps costs a first-order
// error; measured worst cases over contact phases are in tests/cpp/test_simulation.cpp (e >= 0.6
// is within 0.5 % at t_c/50; e = 0.3 needs t_c/200).
// Rotation is integrated only when the tangential law produces torque.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <cstdint>
#include <fmt/core.h>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bagnold/box.hpp"
#include "bagnold/contact_forces.hpp"
#include "bagnold/contact_tally.hpp"
#include "bagnold/neighbour_list.hpp"
#include "bagnold/force_inline.hpp"
#include "bagnold/parallel.hpp"
#include "bagnold/particles.hpp"
#include "bagnold/step_timing.hpp"
#include "bagnold/wall_forces.hpp"

namespace bagnold {

/// Thrown when the state becomes unphysical; the message names the step and the particle.
struct SimulationFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Everything needed to continue a run bit-identically: the particles (including the forces of
/// the last step, which the next half kick uses), the clock, the Lees-Edwards offset, and the
/// contact history of every touching pair and wall contact. Histories are flattened to doubles
/// (each law's History is a trivially copyable struct of doubles); both are sparse (touching
/// contacts only) and keyed by slot.
template <int D>
struct Checkpoint {
  Particles<D> particles;
  double time = 0.0;
  std::int64_t step = 0;
  double offset_unwrapped = 0.0;
  std::vector<std::uint32_t> pair_i, pair_j;  ///< slots of each stored pair history
  std::vector<double> pair_history;           ///< history_doubles values per pair
  std::vector<std::uint32_t> wall_index, wall_slot;  ///< wall and slot of each stored wall contact
  std::vector<double> wall_history;                  ///< history_doubles values per wall contact
  std::size_t history_doubles = 0;
};

struct RestoreTag {};

template <int D, class Normal, class Tangential>
class Simulation {
 public:
  using Forces = ContactForces<D, Normal, Tangential>;
  static constexpr bool kRotation = Tangential::kHasTorque;

  using Walls = std::vector<Wall<D, Normal, Tangential>>;

  /// Walls of their own materials (each wall's laws).
  Simulation(Particles<D> particles, Box<D> box, Normal normal, Tangential tangential, double dt,
             double skin, Vec<D> gravity, Walls walls)
      : p_(std::move(particles)), box_(box), nl_(skin), forces_(normal, tangential), walls_(std::move(walls)),
        dt_(dt), gravity_(gravity) {
    if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("time step must be positive");
    walls_.check_fits(box_, p_.max_radius());
    for (std::size_t i = 0; i < p_.size(); ++i) box_.wrap(p_.x[i], p_.v[i]);
    // p.v holds full-step velocities here (kick_pending_ false): the first pass kicks only once
    rebuild();
    compute_forces<false, false>(nullptr, StoredVelocity<D>{});
  }

  /// Walls of the particles' material (the particles' laws on every wall).
  Simulation(Particles<D> particles, Box<D> box, Normal normal, Tangential tangential, double dt,
             double skin, Vec<D> gravity = Vec<D>::Zero(), std::vector<WallShape<D>> walls = {})
      : Simulation(std::move(particles), box, normal, tangential, dt, skin, gravity,
                   same_material(walls, normal, tangential)) {}

  /// Continue from a checkpoint taken by a simulation with the same laws, box and walls.
  Simulation(RestoreTag, const Checkpoint<D>& cp, Box<D> box, Normal normal, Tangential tangential,
             double dt, double skin, Vec<D> gravity, Walls walls)
      : p_(cp.particles), box_(box), nl_(skin), forces_(normal, tangential), walls_(std::move(walls)), dt_(dt),
        gravity_(gravity), step_(cp.step), time_(cp.time) {
    using H = typename Forces::PairHistory;
    box_.set_offset_unwrapped(cp.offset_unwrapped);
    walls_.check_fits(box_, p_.max_radius());
    rebuild();
    if constexpr (Forces::kHistory) {
      if (cp.history_doubles != H::kDoubles) {
        throw std::invalid_argument("checkpoint was written with different contact laws");
      }
      auto& hist = forces_.history();
      for (std::size_t k = 0; k < cp.pair_i.size(); ++k) {
        const std::uint32_t i = cp.pair_i[k], j = cp.pair_j[k];
        const auto first = nl_.partner.begin() + nl_.row_start[i];
        const auto last = nl_.partner.begin() + nl_.row_start[i + 1];
        const auto it = std::lower_bound(first, last, j);
        if (it == last || *it != j) {
          throw std::runtime_error("checkpoint holds a contact that is not in the neighbour list");
        }
        hist[it - nl_.partner.begin()].load(&cp.pair_history[k * cp.history_doubles]);
      }
      walls_.load_history(cp.wall_index, cp.wall_slot, cp.wall_history, p_.size());
    }
  }

  Simulation(RestoreTag tag, const Checkpoint<D>& cp, Box<D> box, Normal normal, Tangential tangential,
             double dt, double skin, Vec<D> gravity = Vec<D>::Zero(), std::vector<WallShape<D>> walls = {})
      : Simulation(tag, cp, box, normal, tangential, dt, skin, gravity, same_material(walls, normal, tangential)) {}

  /// The state as it is now (between steps); see Checkpoint.
  Checkpoint<D> checkpoint() const {
    using H = typename Forces::PairHistory;
    synchronise();
    Checkpoint<D> cp;
    cp.particles = p_;
    cp.time = time_;
    cp.step = step_;
    cp.offset_unwrapped = box_.offset_unwrapped();
    if constexpr (Forces::kHistory) {
      cp.history_doubles = H::kDoubles;
      const auto& hist = forces_.history();
      for (std::size_t i = 0; i + 1 < nl_.row_start.size(); ++i) {
        for (auto k = nl_.row_start[i]; k < nl_.row_start[i + 1]; ++k) {
          if (hist[k].is_default()) continue;  // not touching: nothing to keep
          cp.pair_i.push_back(static_cast<std::uint32_t>(i));
          cp.pair_j.push_back(nl_.partner[k]);
          cp.pair_history.resize(cp.pair_history.size() + H::kDoubles);
          hist[k].save(cp.pair_history.data() + cp.pair_history.size() - H::kDoubles);
        }
      }
      walls_.save_history(cp.wall_index, cp.wall_slot, cp.wall_history);
    }
    return cp;
  }

  /// Advance one step; when `tally` is given the contact loop records stresses for this step.
  void step(ContactTally<D>* tally = nullptr) {
    const double t_start = timing_ ? StepTiming::now() : 0.0;
    if (kick_pending_) {
      kick_drift_predict<true>();
    } else {
      kick_drift_predict<false>();
    }
    const double t_drifted = timing_ ? StepTiming::now() : 0.0;
    const double offset_before = box_.offset();
    box_.advance(dt_);
    bool built = false;
    if (nl_.needs_rebuild(box_)) {
      rebuild();  // ends with a prune
      built = true;
    } else {
      if (std::abs(box_.offset() - offset_before) > 0.5 * box_.length()[0]) {
        nl_.refresh_all_shifts(p_, box_);  // the offset wrapped by L_x: every image across y moved
      }
      if (nl_.needs_prune(box_)) {
        nl_.prune(p_, box_);
        forces_.on_prune(nl_);
      }
    }
    const double t_listed = timing_ ? StepTiming::now() : 0.0;
    const PredictedVelocity vel = predicted_velocity();
    if (tally) {
      compute_forces<true, true>(tally, vel);
    } else {
      compute_forces<false, true>(nullptr, vel);
    }
    kick_pending_ = true;  // step 6, completed by the next step's pass or by synchronise()
    ++step_;
    time_ += dt_;
    if (timing_) {
      timing_->integrate += t_drifted - t_start;
      (built ? timing_->neighbour_build : timing_->neighbour_prune) += t_listed - t_drifted;
      timing_->forces += StepTiming::now() - t_listed;
    }
  }

  /// Stop with a clear message if any position or velocity is not finite.
  void check_finite() const {
    synchronise();
    for (std::size_t i = 0; i < p_.size(); ++i) {
      if (!p_.x[i].allFinite() || !p_.v[i].allFinite() || !p_.w[i].allFinite()) {
        throw SimulationFailure(fmt::format(
            "non-finite state at step {} for particle id {} (slot {}): the time step is probably "
            "too large for the stiffness, or the overlap diverged",
            step_, p_.id[i], i));
      }
    }
  }

  /// The state at the current time (completes the deferred half kick first, see step 6).
  const Particles<D>& particles() const {
    synchronise();
    return p_;
  }
  Particles<D>& particles() {
    synchronise();
    kick_tables_stale_ = true;  // masses or fixed flags may change
    return p_;
  }
  const Box<D>& box() const { return box_; }
  Box<D>& box() { return box_; }
  const NeighbourList<D>& neighbours() const { return nl_; }
  Forces& forces() { return forces_; }
  const Forces& forces() const { return forces_; }
  const WallForces<D, Normal, Tangential>& wall_forces() const { return walls_; }
  double dt() const { return dt_; }
  double time() const { return time_; }
  std::int64_t steps() const { return step_; }
  const Vec<D>& gravity() const { return gravity_; }

  /// The neighbour list's prune skin over its skin (NeighbourList::set_prune_fraction); the list
  /// is rebuilt at once. Trajectories do not depend on it (tests/cpp/test_pruning.cpp).
  void set_prune_fraction(double fraction) {
    nl_.set_prune_fraction(fraction);
    rebuild();
  }

  /// Threads for the particle passes, list builds and the contact loop (parallel.hpp; results are
  /// bit-reproducible for a given count).
  void set_threads(int threads) {
    threads_ = std::max(1, threads);
    nl_.set_threads(threads_);
  }
  int threads() const { return threads_; }

  /// Add the wall time of each phase of every following step to `timing` (nullptr: stop).
  void set_timing(StepTiming* timing) { timing_ = timing; }

 private:
  // Steps 1-4 of the header in drift_slots (five passes before: 25 % of a
  // 1000-sphere run's instructions; drift_slots says how it is split):
  //   v_half = v + dt/2 a(t) (completing the last step's kick first if CompleteKick),
  //   x += v_half dt (wrapped only if it left the box), max |v_half - u(y)| for the skin rule;
  //   p.v holds v_half until the correction.
  // The contact loop sees the predicted end-of-step velocity v* = v_half + dt/2 a(t) rather than
  // the half-step velocity (PredictedVelocity computes it from f(t), kept in f_old_, only for the
  // touching pairs that need it); the deferred correction then gives exactly the velocity-Verlet
  // v(t+dt) = v_half + dt/2 a(t+dt). For position-only forces the trajectory is that of plain
  // velocity Verlet; for dashpots the dt error of the dissipated impulse drops (measured in
  // tests/cpp/test_simulation.cpp). Runs before the box advances: a particle crossing a
  // Lees-Edwards face is re-inserted with the offset of the time it crossed.
  // After the pass f(t), tau(t) move to f_old_, tau_old_ (a swap) and the accumulators are
  // cleared with memset, for the contact loop (which is then told not to clear them again).
  template <bool CompleteKick>
  void kick_drift_predict() {
    const std::size_t n = p_.size();
    DriftPass pass;
    pass.h = 0.5 * dt_;
    pass.dt = dt_;
    for (int k = 0; k < D; ++k) {
      // an open dimension never wraps: infinite faces make the inside test branch-free
      pass.lo[k] = box_.periodic(k) ? box_.lo()[k] : -std::numeric_limits<double>::infinity();
      pass.hi[k] = box_.periodic(k) ? box_.hi()[k] : std::numeric_limits<double>::infinity();
    }
    pass.gamma_dot = box_.shear_rate();
    pass.y_centre = box_.lo()[1] + 0.5 * box_.length()[1];
    pass.x = p_.x.data()->data();
    pass.v = p_.v.data()->data();
    pass.f = p_.f.data()->data();
    refresh_kick_tables();
    pass.inv_m_of = inv_m_of_.data();
    pass.g_of = g_of_.empty() ? nullptr : g_of_.data();
    pass.fixed = p_.fixed.data();
    if constexpr (kRotation) {
      pass.w = p_.w.data()->data();
      pass.tau = p_.tau.data()->data();
      pass.inv_inertia = p_.inv_inertia.data();
    }
    wrap_slots_.resize(n);
    f_old_.resize(n);
    if constexpr (kRotation) tau_old_.resize(n);
    std::size_t n_wrap = 0;
    double max_c2 = 0.0;
    if (threads_ <= 1) {
      max_c2 = drift_slots<CompleteKick>(pass, 0, n, wrap_slots_.data(), n_wrap);
    } else {
      // each thread notes its wrapped slots in its own block of wrap_slots_, starting at its lo
      std::vector<std::size_t>& wrap_count = wrap_count_;
      std::vector<std::size_t>& wrap_lo = wrap_lo_;
      std::vector<double>& max_c2_of = max_c2_of_;
      wrap_count.assign(static_cast<std::size_t>(threads_), 0);
      wrap_lo.assign(static_cast<std::size_t>(threads_), 0);
      max_c2_of.assign(static_cast<std::size_t>(threads_), 0.0);
      on_threads(threads_, [&](int t) {
        const std::size_t lo = block_begin(n, threads_, t);
        wrap_lo[t] = lo;
        const std::size_t hi = block_begin(n, threads_, t + 1);
        max_c2_of[t] = drift_slots<CompleteKick>(pass, lo, hi, wrap_slots_.data() + lo, wrap_count[t]);
        // the last step's f(t - dt), about to become the accumulators: cleared by block here, not
        // by one serial memset after the region (2 % of a 2-thread run at N = 10 000, perf)
        std::memset(static_cast<void*>(f_old_[lo].data()), 0, (hi - lo) * sizeof(Vec<D>));
        if constexpr (kRotation) std::memset(static_cast<void*>(tau_old_[lo].data()), 0, (hi - lo) * sizeof(AngVec<D>));
      });
      for (int t = 0; t < threads_; ++t) {  // gather the per-thread lists (rarely non-empty)
        max_c2 = std::max(max_c2, max_c2_of[t]);
        for (std::size_t k = 0; k < wrap_count[t]; ++k) wrap_slots_[n_wrap++] = wrap_slots_[wrap_lo[t] + k];
      }
    }
    nl_.add_step(max_c2, dt_);
    // Re-insertion through the faces (Lees-Edwards: x shifted, v_x changed by -/+ gamma_dot L_y),
    // after the pass: a call inside it would make every value live across the call spill to the
    // stack on every iteration (all SSE registers are caller-saved). The skin rule's speed was
    // taken with the unwrapped position and velocity; v - u(y) is the same on both sides of a
    // face. A re-inserted particle's pairs get their stored images refreshed.
    for (std::size_t k = 0; k < n_wrap; ++k) {
      box_.wrap(p_.x[wrap_slots_[k]], p_.v[wrap_slots_[k]]);
      nl_.refresh_shifts_of(wrap_slots_[k], p_, box_);
    }
    // f(t) is still needed for v*; the accumulators start from zero (memset: vector stores; with
    // threads already done in the region).
    std::swap(p_.f, f_old_);
    if (threads_ <= 1) std::memset(static_cast<void*>(p_.f.data()->data()), 0, n * sizeof(Vec<D>));
    if constexpr (kRotation) {
      std::swap(p_.tau, tau_old_);
      if (threads_ <= 1) std::memset(static_cast<void*>(p_.tau.data()->data()), 0, n * sizeof(AngVec<D>));
    }
  }

  // The drift pass's per-component tables: 1/m and g of each double of x, both 0 for a fixed
  // particle (g only with gravity).
  void refresh_kick_tables() {
    const std::size_t n = p_.size();
    if (!kick_tables_stale_ && inv_m_of_.size() == D * n) return;
    bool gravity = false;  // any component other than +0 (x + 0 turns a -0 into +0; x + (-0) does not)
    for (int k = 0; k < D; ++k) gravity = gravity || gravity_[k] != 0.0 || std::signbit(gravity_[k]);
    inv_m_of_.resize(D * n);
    g_of_.assign(gravity ? D * n : 0, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < D; ++k) {
        inv_m_of_[D * i + k] = p_.fixed[i] ? 0.0 : p_.inv_mass[i];
        if (gravity) g_of_[D * i + k] = p_.fixed[i] ? 0.0 : gravity_[k];
      }
    }
    kick_tables_stale_ = false;
  }

  // Everything the drift pass reads besides the particle arrays, passed by value: the pass
  // stores doubles through pointers, so any double the compiler cannot prove private (a member,
  // a captured reference) is reloaded after every store (perf: the pass's top cost).
  struct DriftPass {
    double h, dt, gamma_dot, y_centre;
    double lo[D], hi[D];  ///< the box faces, -inf and +inf in open dimensions
    double* x;
    double* v;
    const double* f;
    double* w = nullptr;
    const double* tau = nullptr;
    const double* inv_m_of;          ///< per component: 1/m, 0 if fixed (refresh_kick_tables)
    const double* g_of = nullptr;    ///< per component: g, 0 if fixed; nullptr without gravity
    const double* inv_inertia = nullptr;
    const std::uint8_t* fixed;
  };

  // The pass over slots [lo, hi); notes slots that left the box in to_wrap[0..n_wrap); returns
  // the largest |v_half - u(y)|^2. CompleteKick: p.v holds the last step's v_half, completed to
  // v(t) = v_half + dt/2 a(t) first (the arithmetic of correct_velocities, in the same order).
  // Three loops, each short and independent across particles: the kick and drift over the flat
  // x, v, f arrays (kick_drift_flat), the spin kick (rotation only), the skin rule's speed. (One
  // loop per particle was latency-bound: its chain f -> v -> x -> u(y) -> |c|^2 -> max was ~50
  // cycles long; a loop per particle and component did not vectorise.)
  template <bool CompleteKick>
  static double drift_slots(const DriftPass pass, std::size_t lo, std::size_t hi, std::uint32_t* to_wrap,
                            std::size_t& n_wrap) {
    const bool inside = pass.g_of ? kick_drift_flat<CompleteKick, true>(pass, lo, hi)
                                  : kick_drift_flat<CompleteKick, false>(pass, lo, hi);
    if constexpr (kRotation) {
      constexpr int A = kAngDim<D>;
      const double h = pass.h;
      for (std::size_t i = lo; i < hi; ++i) {
        double* __restrict w = pass.w + A * i;
        const double* __restrict tau = pass.tau + A * i;
        const double c = pass.fixed[i] ? 0.0 : h * pass.inv_inertia[i];  // fixed: w prescribed, unchanged
        for (int k = 0; k < A; ++k) {
          if constexpr (CompleteKick) w[k] += c * tau[k];
          w[k] += c * tau[k];
        }
      }
    }
    // Slots that left the box: looked for only when the block's extent says one did (a few
    // steps in a hundred at N = 10 000).
    std::size_t wrapped = 0;
    if (!inside) [[unlikely]] {
      for (std::size_t i = lo; i < hi; ++i) {
        const double* x = pass.x + D * i;
        bool in = true;
        for (int k = 0; k < D; ++k) in &= (x[k] >= pass.lo[k]) & (x[k] < pass.hi[k]);
        if (!in) to_wrap[wrapped++] = static_cast<std::uint32_t>(i);
      }
    }
    n_wrap = wrapped;
    // |v_half - u(y)|^2 for the list's skin rule; four running maxima break the dependency chain
    // (the maximum is exact, so it does not depend on their number)
    constexpr int kChains = 4;
    double max_c2[kChains] = {0.0, 0.0, 0.0, 0.0};
    const auto c2_of = [&pass](std::size_t i) {
      const double* x = pass.x + D * i;
      const double* v = pass.v + D * i;
      const double u_x = pass.gamma_dot * (x[1] - pass.y_centre);
      double c2 = 0.0;
      for (int k = 0; k < D; ++k) {
        const double c = k == 0 ? v[k] - u_x : v[k];
        c2 += c * c;
      }
      return c2;
    };
    std::size_t i = lo;
    for (; i + kChains <= hi; i += kChains) {
      for (int q = 0; q < kChains; ++q) max_c2[q] = std::max(max_c2[q], c2_of(i + q));
    }
    for (; i < hi; ++i) max_c2[0] = std::max(max_c2[0], c2_of(i));
    return std::max(std::max(max_c2[0], max_c2[1]), std::max(max_c2[2], max_c2[3]));
  }

  // Kick and drift of slots [lo, hi) over the flat arrays, two doubles per vector operation
  // (GCC/Clang vector extensions: SSE2 on the x86-64 baseline), blocks of whole particles and
  // whole vectors; returns whether every new position is inside the box faces (from the block's
  // smallest and largest coordinates). The per-component tables (refresh_kick_tables) give each double
  // its particle's 1/m and g, both 0 for a fixed particle, so the arithmetic is that of the
  // per-particle form exactly: a = f/m + g for a free particle, a = +0 for a fixed one.
  template <bool CompleteKick, bool Gravity>
  static bool kick_drift_flat(const DriftPass& pass, std::size_t lo, std::size_t hi) {
    typedef double V2 __attribute__((vector_size(16)));
    constexpr int kBlock = D % 2 == 0 ? D : 2 * D;  // doubles per block
    constexpr int kVectors = kBlock / 2;
    double* __restrict x = pass.x;
    double* __restrict v = pass.v;
    const double* __restrict f = pass.f;
    const double* __restrict inv_m = pass.inv_m_of;
    const double* __restrict g = pass.g_of;
    const double h = pass.h, dt = pass.dt;
    const double inf = std::numeric_limits<double>::infinity();
    const V2 h2 = {h, h}, dt2 = {dt, dt};
    V2 lowest[kVectors], highest[kVectors];
    for (int q = 0; q < kVectors; ++q) {
      lowest[q] = V2{inf, inf};
      highest[q] = V2{-inf, -inf};
    }
    const auto load = [](const double* at) {
      V2 out;
      __builtin_memcpy(&out, at, sizeof out);  // the arrays are only 8-byte aligned
      return out;
    };
    std::size_t j = D * lo;
    const std::size_t end = D * hi;
    for (; j + kBlock <= end; j += kBlock) {
      for (int q = 0; q < kVectors; ++q) {
        const std::size_t e = j + 2 * q;
        const V2 a = Gravity ? load(f + e) * load(inv_m + e) + load(g + e) : load(f + e) * load(inv_m + e) + 0.0;
        const V2 v_now = CompleteKick ? load(v + e) + h2 * a : load(v + e);
        const V2 vh = v_now + h2 * a;
        const V2 xn = load(x + e) + vh * dt2;
        __builtin_memcpy(v + e, &vh, sizeof vh);
        __builtin_memcpy(x + e, &xn, sizeof xn);
        lowest[q] = xn < lowest[q] ? xn : lowest[q];
        highest[q] = xn > highest[q] ? xn : highest[q];
      }
    }
    double low[D], high[D];  // by component; element e of a block is component e % D
    for (int k = 0; k < D; ++k) {
      low[k] = inf;
      high[k] = -inf;
    }
    for (int e = 0; e < kBlock; ++e) {
      low[e % D] = std::min(low[e % D], lowest[e / 2][e % 2]);
      high[e % D] = std::max(high[e % D], highest[e / 2][e % 2]);
    }
    for (; j < end; ++j) {  // the last particles (fewer than a block)
      const double a = f[j] * inv_m[j] + (Gravity ? g[j] : 0.0);
      const double v_now = CompleteKick ? v[j] + h * a : v[j];
      const double vh = v_now + h * a;
      v[j] = vh;
      x[j] += vh * dt;
      low[j % D] = std::min(low[j % D], x[j]);
      high[j % D] = std::max(high[j % D], x[j]);
    }
    bool inside = true;
    for (int k = 0; k < D; ++k) inside &= (low[k] >= pass.lo[k]) & (high[k] < pass.hi[k]);
    return inside;
  }

  // The velocities the contact laws see during a step: v* = v_half + dt/2 a(t) and
  // w* = w_half + dt/2 tau(t)/I, from the half-step values in the particles and the previous
  // step's forces (kick_drift_predict says why). Fixed particles: their prescribed velocity.
  // Held by value in the contact loop (its doubles stay in registers).
  struct PredictedVelocity {
    const double* f_old;
    const double* tau_old;
    double h;
    double g[D];
    BAGNOLD_FORCE_INLINE Vec<D> v(const Particles<D>& p, std::size_t i) const {
      if (p.fixed[i]) return p.v[i];
      const double inv_m = p.inv_mass[i];
      const double* vh = p.v[i].data();
      Vec<D> out;
      for (int k = 0; k < D; ++k) out[k] = vh[k] + h * (f_old[D * i + k] * inv_m + g[k]);
      return out;
    }
    BAGNOLD_FORCE_INLINE AngVec<D> w(const Particles<D>& p, std::size_t i) const {
      constexpr int A = kAngDim<D>;
      if (p.fixed[i]) return p.w[i];
      const double c = h * p.inv_inertia[i];
      const double* wh = p.w[i].data();
      AngVec<D> out;
      for (int k = 0; k < A; ++k) out[k] = wh[k] + c * tau_old[A * i + k];
      return out;
    }
  };

  PredictedVelocity predicted_velocity() const {
    PredictedVelocity pv;
    pv.f_old = f_old_.data()->data();
    pv.tau_old = kRotation ? tau_old_.data()->data() : nullptr;
    pv.h = 0.5 * dt_;
    for (int k = 0; k < D; ++k) pv.g[k] = gravity_[k];
    return pv;
  }

  // The deferred step 6, when the state is read between steps.
  void synchronise() const {
    if (!kick_pending_) return;
    correct_velocities();
    kick_pending_ = false;
  }

  // Step 6: v(t+dt) = v_half + dt/2 a(t+dt), in place (p.v holds v_half); by block on the
  // simulation's threads (it precedes every check and sample: serial, it was ~1 % of a 2-thread
  // run at N = 10 000, perf).
  void correct_velocities() const {
    const std::size_t n = p_.size();
    if (threads_ <= 1) {
      correct_slots(0, n);
      return;
    }
    on_threads(threads_, [&](int t) { correct_slots(block_begin(n, threads_, t), block_begin(n, threads_, t + 1)); });
  }

  // dt/2 and g are copied to locals so the stores below cannot force their reload (see DriftPass)
  void correct_slots(std::size_t lo, std::size_t hi) const {
    const double h = 0.5 * dt_;
    double g[D];
    for (int k = 0; k < D; ++k) g[k] = gravity_[k];
    const std::uint8_t* const fixed = p_.fixed.data();
    const double* const inv_mass = p_.inv_mass.data();
    const double* const f = p_.f.data()->data();
    double* const v = p_.v.data()->data();
    for (std::size_t i = lo; i < hi; ++i) {
      if (fixed[i]) continue;
      const double inv_m = inv_mass[i];
      for (int k = 0; k < D; ++k) v[D * i + k] += h * (f[D * i + k] * inv_m + g[k]);
    }
    if constexpr (kRotation) {
      constexpr int A = kAngDim<D>;
      const double* const inv_inertia = p_.inv_inertia.data();
      const double* const tau = p_.tau.data()->data();
      double* const w = p_.w.data()->data();
      for (std::size_t i = lo; i < hi; ++i) {
        if (fixed[i]) continue;
        const double c = h * inv_inertia[i];
        for (int k = 0; k < A; ++k) w[A * i + k] += c * tau[A * i + k];
      }
    }
  }

  void rebuild() {
    nl_.build(p_, box_);
    forces_.on_rebuild(nl_);
  }

  // Pair forces, then (only in scenes with walls) the wall pass on each thread's own slots.
  template <bool Measure, bool Zeroed, class Velocity>
  void compute_forces(ContactTally<D>* tally, const Velocity& vel) {
    if (walls_.empty()) {
      forces_.template compute<Measure, Zeroed>(p_, box_, nl_, dt_, tally, threads_, vel);
      return;
    }
    walls_.begin_step(threads_);
    const auto wall_pass = [&](std::size_t lo, std::size_t hi, int t, ContactTally<D>* tl) {
      walls_.template add_forces<Measure>(p_, box_, dt_, lo, hi, t, tl, vel);
    };
    forces_.template compute<Measure, Zeroed>(p_, box_, nl_, dt_, tally, threads_, vel, wall_pass);
    walls_.end_step(threads_);
  }

  static Walls same_material(const std::vector<WallShape<D>>& shapes, const Normal& normal,
                             const Tangential& tangential) {
    Walls walls;
    for (const auto& s : shapes) walls.push_back({s, normal, tangential});
    return walls;
  }

  // mutable: reading the state between steps completes the deferred half kick (synchronise), a
  // change of representation, not of the state
  mutable Particles<D> p_;
  mutable bool kick_pending_ = false;  ///< p_.v, p_.w hold the last step's half-step values
  Box<D> box_;
  NeighbourList<D> nl_;
  Forces forces_;
  WallForces<D, Normal, Tangential> walls_;
  double dt_;
  Vec<D> gravity_;
  std::vector<Vec<D>> f_old_;      ///< f(t) during the step to t + dt (for v*)
  std::vector<AngVec<D>> tau_old_;
  std::vector<double> inv_m_of_, g_of_;  ///< the drift pass's tables (refresh_kick_tables)
  bool kick_tables_stale_ = true;
  std::vector<std::uint32_t> wrap_slots_;  ///< slots that left the box this step
  std::vector<std::size_t> wrap_count_, wrap_lo_;  ///< per thread: its wrapped slots, its first slot
  std::vector<double> max_c2_of_;                   ///< per thread: its largest squared relative speed
  std::int64_t step_ = 0;
  double time_ = 0.0;
  int threads_ = 1;
  StepTiming* timing_ = nullptr;
};

}  // namespace bagnold
