#pragma once
// The wall pass: every particle-wall contact force, apart from the particle pair loop. Templated
// on the scene's (Normal, Tangential) laws like the pair loop, so a scene still compiles to one
// instantiation; each wall holds its own law objects of those types (its own material: stiffness,
// restitution, friction; laws_from_scene.cpp builds them), and its own shape (walls/*.hpp),
// visited once per wall and step, so the per-particle loop is compiled per shape and never
// branches on it.
//
// The wall is a partner of infinite mass and radius: the laws see m_eff = m_i, r_eff = r_i. The
// particle's lever arm is r_i along -n (the particle's surface point, not mid-overlap as for
// pairs: the value the engine has always used, kept so that wall scenes are bit-identical; it
// makes a couple delta n x ft per frictional wall contact, delta/r of the friction torque).
// Fixed particles feel no wall.
//
// History: sparse, one list per wall of (slot, history) for the contacts touching at the last
// step, ascending by slot. A step scans slots upwards and merges with the list, so a contact that
// keeps touching keeps its history, a new one starts from the value-initialised history, and one
// that opened is dropped (the lifetime rule of contact_history.hpp). Memory and checkpoint size
// follow the contacts, not walls x particles.
//
// Threads: the pass runs inside the pair loop's job (ContactForces::compute, `slot_pass`), on each
// thread's own slots after the pair forces are reduced: a wall contact writes only its particle's
// force, so no buffers are needed, and each particle's sum is (pairs, then walls in order), the
// same on any thread count. Each thread builds its part of the new lists; end_step joins them in
// thread order (slot ranges ascend with the thread), so the lists stay sorted.
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <variant>
#include <vector>

#include "bagnold/box.hpp"
#include "bagnold/contact/kinematics.hpp"
#include "bagnold/contact_history.hpp"
#include "bagnold/contact_tally.hpp"
#include "bagnold/force_inline.hpp"
#include "bagnold/particles.hpp"
#include "bagnold/walls/wall_shape.hpp"

namespace bagnold {

/// One wall: its shape and the laws of its contacts (same types as the particles', own values).
template <int D, class Normal, class Tangential>
struct Wall {
  WallShape<D> shape;
  Normal normal;
  Tangential tangential;
};

template <int D, class Normal, class Tangential>
class WallForces {
 public:
  using History = ContactHistory<Normal, Tangential>;
  static constexpr bool kHistory = History::kAny;
  static constexpr bool kTorque = Tangential::kHasTorque;

  struct Entry {
    std::uint32_t slot;
    History history;
  };

  WallForces() = default;
  explicit WallForces(std::vector<Wall<D, Normal, Tangential>> walls)
      : walls_(std::move(walls)), history_(walls_.size()) {}

  bool empty() const { return walls_.empty(); }
  std::size_t size() const { return walls_.size(); }
  const std::vector<Wall<D, Normal, Tangential>>& walls() const { return walls_; }

  /// Wall w's contacts touching at the last step, ascending by slot (empty without history).
  const std::vector<Entry>& history(std::size_t w) const { return history_[w]; }
  /// Flat checkpoint form: entry k is wall index[k], slot slot[k], History::kDoubles values from
  /// doubles[k * kDoubles] (walls in order, slots ascending within a wall).
  void save_history(std::vector<std::uint32_t>& index, std::vector<std::uint32_t>& slot,
                    std::vector<double>& doubles) const {
    for (std::size_t w = 0; w < history_.size(); ++w) {
      for (const Entry& e : history_[w]) {
        index.push_back(static_cast<std::uint32_t>(w));
        slot.push_back(e.slot);
        doubles.resize(doubles.size() + History::kDoubles);
        e.history.save(doubles.data() + doubles.size() - History::kDoubles);
      }
    }
  }
  /// The inverse, for a simulation of n particles; refuses a form that does not fit these walls.
  void load_history(const std::vector<std::uint32_t>& index, const std::vector<std::uint32_t>& slot,
                    const std::vector<double>& doubles, std::size_t n) {
    if (index.size() != slot.size() || doubles.size() != slot.size() * History::kDoubles) {
      throw std::invalid_argument("checkpoint wall history is inconsistent");
    }
    for (auto& list : history_) list.clear();
    for (std::size_t k = 0; k < slot.size(); ++k) {
      if (index[k] >= history_.size()) {
        throw std::invalid_argument("checkpoint wall history names a wall the simulation does not have");
      }
      std::vector<Entry>& list = history_[index[k]];
      if (slot[k] >= n || (!list.empty() && slot[k] <= list.back().slot)) {
        throw std::invalid_argument("checkpoint wall history: slots must ascend and name particles");
      }
      Entry e{slot[k], {}};
      e.history.load(doubles.data() + k * History::kDoubles);
      list.push_back(e);
    }
  }

  /// Shapes that can reach across a periodic face must fit the box (walls/cylinder_wall.hpp).
  void check_fits(const Box<D>& box, double r_max) const {
    for (const auto& w : walls_) {
      std::visit([&](const auto& s) {
        if constexpr (requires { s.check_fits(box, r_max); }) s.check_fits(box, r_max);
      }, w.shape);
    }
  }

  /// Before the force job of a step run on `threads` threads.
  void begin_step(int threads) {
    if constexpr (kHistory) {
      if (scratch_.size() < static_cast<std::size_t>(threads)) scratch_.resize(threads);
      for (int t = 0; t < threads; ++t) {
        scratch_[t].resize(walls_.size());
        for (auto& list : scratch_[t]) list.clear();
      }
    }
  }

  /// Thread t's part: the wall forces on slots [lo, hi), added to p.f (and p.tau); with Measure,
  /// the tally gets the contacts, their stress and each wall's load.
  template <bool Measure, class Velocity>
  void add_forces(Particles<D>& p, const Box<D>& box, double dt, std::size_t lo, std::size_t hi, int t,
                  ContactTally<D>* tally, const Velocity& vel) {
    if constexpr (Measure) {
      if (tally->wall_loads.size() < walls_.size()) tally->wall_loads.resize(walls_.size());
    }
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      std::vector<Entry>* out = kHistory ? &scratch_[t][w] : nullptr;
      std::visit([&](const auto& shape) {
        slots<Measure>(shape, walls_[w], p, box, dt, lo, hi, history_[w], out, tally,
                       Measure ? &tally->wall_loads[w] : nullptr, vel);
      }, walls_[w].shape);
    }
  }

  /// After the force job: the new lists become the history.
  void end_step(int threads) {
    if constexpr (kHistory) {
      for (std::size_t w = 0; w < walls_.size(); ++w) {
        if (threads <= 1) {
          history_[w].swap(scratch_[0][w]);
          continue;
        }
        history_[w].clear();
        for (int t = 0; t < threads; ++t) history_[w].insert(history_[w].end(), scratch_[t][w].begin(), scratch_[t][w].end());
      }
    }
  }

 private:
  template <bool Measure, class Shape, class Velocity>
  static void slots(const Shape shape, const Wall<D, Normal, Tangential>& wall, Particles<D>& p, const Box<D>& box,
                    double dt, std::size_t lo, std::size_t hi, const std::vector<Entry>& old,
                    std::vector<Entry>* out, ContactTally<D>* tally, WallLoad<D>* load, const Velocity& vel) {
    // local copies (registers), as in the pair loop: the loop stores doubles through pointers
    const Box<D> b = box;
    const Normal normal = wall.normal;
    const Tangential tangential = wall.tangential;
    auto next = old.begin();
    if constexpr (kHistory) {
      next = std::lower_bound(old.begin(), old.end(), lo,
                              [](const Entry& e, std::size_t s) { return e.slot < s; });
    }
    const auto end = old.end();
    for (std::size_t i = lo; i < hi; ++i) {
      if (p.fixed[i]) continue;
      WallContact<D> c;
      if (!touch(shape, p.x[i], p.radius[i], b, c)) continue;
      History h{};
      if constexpr (kHistory) {
        while (next != end && next->slot < i) ++next;  // contacts that opened: dropped
        if (next != end && next->slot == i) h = next->history;
      }
      contact<Measure>(normal, tangential, p, i, c, dt, h, vel.v(p, i), kTorque ? vel.w(p, i) : AngVec<D>::Zero(),
                       tally, load);
      if constexpr (kHistory) out->push_back({static_cast<std::uint32_t>(i), h});
    }
  }

  // One touching contact (the arithmetic of the pair loop's wall contacts before the wall pass
  // existed, in the same order, so wall scenes are bit-identical to it).
  template <bool Measure>
  BAGNOLD_FORCE_INLINE static void contact(const Normal& normal, const Tangential& tangential, Particles<D>& p,
                                           std::size_t i, const WallContact<D>& c, double dt, History& h,
                                           const Vec<D>& v, const AngVec<D>& w, ContactTally<D>* tally,
                                           WallLoad<D>* load) {
    ContactKinematics<D> k;
    k.n = c.n;
    k.overlap = c.overlap;
    const Vec<D> vrel = v - c.velocity;
    k.overlap_rate = -vrel.dot(k.n);
    k.m_eff = p.mass[i];
    k.r_eff = p.radius[i];
    k.dt = dt;
    const double fn = normal.force(k, h.normal);
    Vec<D> force = fn * k.n;
    if constexpr (kTorque) {
      const Vec<D> arm = -p.radius[i] * k.n;
      const Vec<D> vc = vrel + cross<D>(w, arm);
      k.vt = vc - vc.dot(k.n) * k.n;
      const Vec<D> ft = tangential.force(k, fn, h.tangential);
      force += ft;
      p.tau[i] += cross<D>(arm, ft);
    }
    p.f[i] += force;
    if constexpr (Measure) {
      ++tally->wall_contacts;
      tally->record_overlap(c.overlap, c.overlap / (2 * p.radius[i]), i, i);
      tally->contact_stress_sum += (p.x[i] - c.point) * force.transpose();
      if (tally->keep_contacts) tally->contacts_kept.push_back({p.x[i][1], c.point[1], p.x[i] - c.point, force});
      load->force -= force;
      load->torque -= cross<D>(c.lever, force);
      ++load->contacts;
    }
  }

  std::vector<Wall<D, Normal, Tangential>> walls_;
  std::vector<std::vector<Entry>> history_;               ///< per wall, ascending slots
  std::vector<std::vector<std::vector<Entry>>> scratch_;  ///< per thread, per wall: this step's lists
};

}  // namespace bagnold
