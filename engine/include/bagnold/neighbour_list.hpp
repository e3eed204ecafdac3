#pragma once
// Verlet neighbour list with a skin, built from a cell list; Lees-Edwards aware.
//
// A half list: each unordered pair appears once, as (i, j) with i < j by memory slot, stored as
// compressed rows (row_start[i] .. row_start[i+1] index `partner`). A pair is listed when its
// nearest-image gap is below `skin`: |dr| < r_i + r_j + skin.
//
// Rebuild rule (checked every step by `needs_rebuild`; Simulation's drift pass reports each
// step's largest flow-relative speed to `add_step`): a particle's displacement relative to the
// streaming flow since the last build, D_i = integral (v_i - u(y_i)) dt, is bounded by
// B = sum over steps of max_i |v_i - u(y_i)| dt. Any pair separation then changes by at most
// |D_i| + |D_j| + gamma_dot * h * t <= 2 B + gamma_dot h t, where h bounds the pair's y
// separation (cutoff + skin) and t is the time since the build (the relative streaming motion of
// two particles at most h apart in y, including pairs seen through a Lees-Edwards image). The list
// is rebuilt when  2 B + gamma_dot h t > safety * skin  (safety = 0.9 covers the O(dt^2) error of
// sampling u at the end of each step). Without shear this is the half-skin rule on the speed bound.
// B replaced a per-particle D_i (3 loads and 3 stores per particle-step): between two builds
// (~100 steps) a fast particle moves nearly ballistically, so the bound rebuilt as often as the
// exact max |D_i| in the side-by-side scenes (127 vs 126 and 127 vs 123 builds in strain 2;
// forces and results do not depend on when the list is rebuilt).
//
// Cells across a Lees-Edwards face: the image row is displaced by the current offset, so the x
// range of neighbour cells is shifted and widened from 3 to 4 columns there. Candidate cells are
// deduplicated, so small boxes (fewer than 3 cells a side) never produce a pair twice.
//
// Pruned list (a dual pair list, as GROMACS's dynamic pruning: an outer list of radius rlistOuter
// pruned every nstlistPrune steps to rlistInner, Pall et al. 2020, J. Chem. Phys. 153, 134110;
// manual.gromacs.org, nbnxm PairlistParams): the contact loop visits only `active`, the listed pairs whose gap was below
// prune_skin = skin / 20 at the last prune; a prune is a pass over the list, repeated when the
// same bound with prune_skin in place of skin says an inactive pair could have closed its gap
// (2 B' + gamma_dot h t' > 0.9 prune_skin, B' and t' counted since the prune). Every build ends
// with a prune. In dense flow most listed pairs are not touching and most of the contact loop
// was spent rejecting them (nu 0.5: ~2900 listed pairs, ~300 touching, per 1000 spheres).
// `active` keeps list order, so the touching pairs are visited in the same order with or without
// pruning: forces, and so trajectories, do not change at all.
//
// Data attached to pairs (contact history) is carried across rebuilds with `carry_over`.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fmt/core.h>
#include <stdexcept>
#include <vector>

#include "bagnold/box.hpp"
#include "bagnold/force_inline.hpp"
#include "bagnold/particles.hpp"

namespace bagnold {

template <int D>
class NeighbourList {
 public:
  /// prune_skin / skin. A smaller prune skin keeps fewer non-touching pairs active but prunes
  /// more often (every ~8 steps at 0.05 in the side-by-side scenes); callgrind of nu 0.5 mu 0.5
  /// and nu 0.3 mu 0 runs over fractions 0.03-1 has its minimum at 0.03-0.05
  /// (reports/performance/PROFILE.md). 1 = no pruning beyond the list itself.
  static constexpr double kPruneFraction = 0.05;

  explicit NeighbourList(double skin = 0.0, double prune_fraction = kPruneFraction) : skin_(skin) {
    if (!(skin >= 0.0)) throw std::invalid_argument("neighbour skin must be >= 0");
    set_prune_fraction(prune_fraction);
  }

  /// Takes effect at the next build (or prune).
  void set_prune_fraction(double prune_fraction) {
    if (!(prune_fraction > 0.0 && prune_fraction <= 1.0))
      throw std::invalid_argument(fmt::format("prune_fraction = {}: must be in (0, 1]", prune_fraction));
    prune_skin_ = prune_fraction * skin_;
  }

  double skin() const { return skin_; }
  double prune_skin() const { return prune_skin_; }
  std::size_t n_pairs() const { return partner.size(); }
  std::size_t n_active() const { return active.size(); }
  std::size_t n_builds() const { return n_builds_; }
  std::size_t n_prunes() const { return n_prunes_; }

  std::vector<std::uint32_t> row_start;  ///< size N+1
  std::vector<std::uint32_t> partner;    ///< j of each pair, rows sorted by j
  std::vector<std::uint32_t> owner;      ///< i of each pair (the row it is in), for flat loops
  std::vector<PairShift<D>> shift;       ///< the periodic image of j each pair uses (see below)
  std::vector<std::uint32_t> active;     ///< pairs (indices into the above) that may touch before
                                         ///< the next prune, ascending
  std::vector<std::uint32_t> previous_active;  ///< `active` before the last prune (after a build:
                                               ///< indices of the previous list)

  /// Build from scratch (keeps the previous list so `carry_over` can map pair data).
  void build(const Particles<D>& p, const Box<D>& box) {
    const std::size_t n = p.size();
    prev_row_start_.swap(row_start);
    prev_partner_.swap(partner);
    cutoff_ = 2.0 * p.max_radius() + skin_;
    for (int d = 0; d < D; ++d) {
      if (box.periodic(d) && !(cutoff_ < 0.5 * box.length()[d])) {
        throw std::invalid_argument(fmt::format(
            "box side {} = {} is less than twice the neighbour cutoff {} (2 r_max + skin): "
            "use more particles or a smaller skin",
            "xyz"[d], box.length()[d], cutoff_));
      }
    }
    bin(p, box);
    build_stencils(box);

    // Rows in slot order, straight into the compressed arrays (no per-row vectors to allocate).
    row_start.assign(n + 1, 0);
    partner.clear();
    partner.reserve(prev_partner_.size() + prev_partner_.size() / 8 + 16);
    for (std::size_t i = 0; i < n; ++i) {
      const int cell = cell_of_[i];
      const Vec<D> xi = p.x[i];
      const double ri = p.radius[i] + skin_;
      const bool fixed_i = p.fixed[i];
      for (std::uint32_t s = stencil_start_[cell]; s < stencil_start_[cell + 1]; ++s) {
        const int cc = stencil_cells_[s];
        for (std::uint32_t b = cell_start_[cc]; b < cell_start_[cc + 1]; ++b) {
          const std::uint32_t j = cell_particles_[b];
          if (j <= i || (fixed_i && p.fixed[j])) continue;
          const double reach = ri + p.radius[j];
          if (box.image_inside(xi, p.x[j]).r2 < reach * reach) partner.push_back(j);
        }
      }
      std::sort(partner.begin() + row_start[i], partner.end());
      row_start[i + 1] = static_cast<std::uint32_t>(partner.size());
    }
    owner.resize(partner.size());
    for (std::size_t i = 0; i < n; ++i)
      std::fill(owner.begin() + row_start[i], owner.begin() + row_start[i + 1], static_cast<std::uint32_t>(i));
    index_by_partner(n);
    refresh_all_shifts(p, box);
    time_since_build_ = 0.0;
    speed_bound_ = 0.0;
    ++n_builds_;
    prune(p, box);
  }

  /// Recompute `active` from the current positions and stored images (see the top comment).
  void prune(const Particles<D>& p, const Box<D>& box) {
    const Box<D> b = box;  // a private copy: the stores below cannot force reloads of its doubles
    const double s = prune_skin_;
    const Vec<D>* const x = p.x.data();
    const double* const radius = p.radius.data();
    const std::size_t n_pairs = partner.size();
    previous_active.swap(active);
    active.resize(n_pairs);
    std::uint32_t* const out = active.data();
    std::size_t m = 0;
    for (std::size_t k = 0; k < n_pairs; ++k) {
      const std::uint32_t i = owner[k], j = partner[k];
      const double reach = radius[i] + radius[j] + s;
      out[m] = static_cast<std::uint32_t>(k);  // kept only if the test passes: no branch
      m += b.image_shifted(x[i], x[j], shift[k]).r2 < reach * reach ? 1 : 0;
    }
    active.resize(m);
    time_since_prune_ = 0.0;
    prune_bound_ = 0.0;
    ++n_prunes_;
  }

  /// Close one step: the largest squared flow-relative speed |v_i - u(y_i)|^2 of the step's
  /// particles, and the step length (see the rebuild rule above).
  void add_step(double max_relative_speed_squared, double dt) {
    const double step = std::sqrt(max_relative_speed_squared) * dt;
    speed_bound_ += step;
    prune_bound_ += step;
    time_since_build_ += dt;
    time_since_prune_ += dt;
  }

  /// Stored images. Each listed pair keeps the image shift it had at the build, so the contact
  /// loop does no image arithmetic beyond applying it (half of the loop's instructions
  /// before: callgrind, nu 0.5, reports/performance/PROFILE.md). A pair's nearest image changes only when one of its particles is re-inserted
  /// through a face, or when the Lees-Edwards offset wraps by L_x; Simulation calls these then.
  /// (Between those events a listed pair, closer than half a box side, keeps its nearest image.)
  void refresh_shifts_of(std::size_t i, const Particles<D>& p, const Box<D>& box) {
    for (std::uint32_t k = row_start[i]; k < row_start[i + 1]; ++k) shift[k] = box.nearest_shift(p.x[i], p.x[partner[k]]);
    for (std::uint32_t b = by_partner_start_[i]; b < by_partner_start_[i + 1]; ++b) {
      const std::uint32_t k = by_partner_[b];
      shift[k] = box.nearest_shift(p.x[owner[k]], p.x[i]);
    }
  }
  void refresh_all_shifts(const Particles<D>& p, const Box<D>& box) {
    shift.resize(partner.size());
    for (std::size_t k = 0; k < partner.size(); ++k) shift[k] = box.nearest_shift(p.x[owner[k]], p.x[partner[k]]);
  }

  bool needs_rebuild(const Box<D>& box) const {
    if (row_start.empty()) return true;
    return gap_may_have_closed(box, speed_bound_, time_since_build_, skin_);
  }

  /// Call when needs_rebuild is false: some inactive pair may touch by now.
  bool needs_prune(const Box<D>& box) const {
    return gap_may_have_closed(box, prune_bound_, time_since_prune_, prune_skin_);
  }

  /// Map per-pair data from the previous list to the current one; new pairs get T{}.
  template <class T>
  void carry_over(std::vector<T>& data) const {
    std::vector<T> out(partner.size());
    if (!prev_row_start_.empty()) {
      const std::size_t n = row_start.size() - 1;
      for (std::size_t i = 0; i < n && i + 1 < prev_row_start_.size(); ++i) {
        auto first = prev_partner_.begin() + prev_row_start_[i];
        auto last = prev_partner_.begin() + prev_row_start_[i + 1];
        for (std::uint32_t k = row_start[i]; k < row_start[i + 1]; ++k) {
          auto it = std::lower_bound(first, last, partner[k]);
          if (it != last && *it == partner[k]) out[k] = data[it - prev_partner_.begin()];
        }
      }
    }
    data.swap(out);
  }

 private:
  /// The rebuild rule of the top comment for a gap `gap`: 2 B + gamma_dot h t > 0.9 gap.
  bool gap_may_have_closed(const Box<D>& box, double bound, double t, double gap) const {
    const double shear_term = std::abs(box.shear_rate()) * cutoff_ * t;
    return 2.0 * bound + shear_term > 0.9 * gap;
  }

  void bin(const Particles<D>& p, const Box<D>& box) {
    // Cells at least one cutoff wide; in a large, sparse (open) box that could mean far more
    // cells than particles, so the width is scaled up until there are at most ~2 cells per
    // particle (empty cells cost a visit each on every rebuild).
    const double max_cells = std::max(27.0, 2.0 * static_cast<double>(p.size()));
    double width = cutoff_;
    for (;;) {
      double total = 1.0;
      for (int d = 0; d < D; ++d) total *= std::max(1.0, std::floor(box.length()[d] / width));
      if (total <= max_cells) break;
      width *= 1.25;
    }
    n_cells_total_ = 1;
    for (int d = 0; d < D; ++d) {
      n_cells_[d] = std::max(1, static_cast<int>(std::floor(box.length()[d] / width)));
      cell_width_[d] = box.length()[d] / n_cells_[d];
      n_cells_total_ *= n_cells_[d];
    }
    // A stencil covers 3 cells a side (4 in x across a Lees-Edwards face); only a grid with fewer
    // cells than that in some dimension can list a cell twice.
    needs_dedupe_ = n_cells_[0] < 4 || n_cells_[1] < 3 || (D == 3 && n_cells_[D - 1] < 3);
    const std::size_t n = p.size();
    cell_of_.resize(n);
    cell_start_.assign(n_cells_total_ + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      int flat = 0;
      for (int d = D - 1; d >= 0; --d) {
        int ci = static_cast<int>(std::floor((p.x[i][d] - box.lo()[d]) / cell_width_[d]));
        ci = std::clamp(ci, 0, n_cells_[d] - 1);  // open dims: particles beyond the box edge
        flat = flat * n_cells_[d] + ci;
      }
      cell_of_[i] = flat;
      ++cell_start_[flat + 1];
    }
    for (int c = 0; c < n_cells_total_; ++c) cell_start_[c + 1] += cell_start_[c];
    cell_particles_.assign(n, 0);
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_particles_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }

  /// The candidate cells of every cell, as compressed rows (stencil_start_, stencil_cells_).
  /// Only rows next to a Lees-Edwards face differ from the plain 27-cell stencil, and they change
  /// with the offset, so all are recomputed per build (a few entries per cell).
  void build_stencils(const Box<D>& box) {
    stencil_start_.assign(n_cells_total_ + 1, 0);
    stencil_cells_.clear();
    std::vector<int> candidates;
    std::array<int, D> c{};
    for (int cell = 0; cell < n_cells_total_; ++cell) {
      unflatten(cell, c);
      stencil(c, box, candidates);
      stencil_cells_.insert(stencil_cells_.end(), candidates.begin(), candidates.end());
      stencil_start_[cell + 1] = static_cast<std::uint32_t>(stencil_cells_.size());
    }
  }

  void unflatten(int flat, std::array<int, D>& c) const {
    for (int d = 0; d < D; ++d) {
      c[d] = flat % n_cells_[d];
      flat /= n_cells_[d];
    }
  }

  int flatten(const std::array<int, D>& c) const {
    int flat = 0;
    for (int d = D - 1; d >= 0; --d) flat = flat * n_cells_[d] + c[d];
    return flat;
  }

  /// Cells that may hold a partner of a particle in cell c (deduplicated).
  void stencil(const std::array<int, D>& c, const Box<D>& box, std::vector<int>& out) const {
    out.clear();
    std::array<int, D> nb{};
    for (int dy = -1; dy <= 1; ++dy) {
      int cy = c[1] + dy;
      double shift_cells = 0.0;  // x displacement of the image row, in cell widths
      if (cy < 0 || cy >= n_cells_[1]) {
        if (!box.periodic(1)) continue;
        const int up = cy >= n_cells_[1] ? 1 : -1;
        cy -= up * n_cells_[1];
        shift_cells = up * box.offset() / cell_width_[0];
      }
      int x_lo = c[0] - 1, x_hi = c[0] + 1;
      if (shift_cells != 0.0) {
        x_lo = static_cast<int>(std::floor(c[0] - 2 - shift_cells)) + 1;
        x_hi = static_cast<int>(std::ceil(c[0] + 2 - shift_cells)) - 1;
      }
      for (int cx = x_lo; cx <= x_hi; ++cx) {
        int wx = cx;
        if (wx < 0 || wx >= n_cells_[0]) {
          if (!box.periodic(0)) continue;
          wx = ((wx % n_cells_[0]) + n_cells_[0]) % n_cells_[0];
        }
        nb[0] = wx;
        nb[1] = cy;
        if constexpr (D == 3) {
          for (int dz = -1; dz <= 1; ++dz) {
            int cz = c[2] + dz;
            if (cz < 0 || cz >= n_cells_[2]) {
              if (!box.periodic(2)) continue;
              cz = (cz + n_cells_[2]) % n_cells_[2];
            }
            nb[2] = cz;
            out.push_back(flatten(nb));
          }
        } else {
          out.push_back(flatten(nb));
        }
      }
    }
    if (needs_dedupe_) {
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
    }
  }

  // The pairs in which each particle is the partner j, as compressed rows (a counting sort).
  void index_by_partner(std::size_t n) {
    by_partner_start_.assign(n + 1, 0);
    for (std::uint32_t j : partner) ++by_partner_start_[j + 1];
    for (std::size_t j = 0; j < n; ++j) by_partner_start_[j + 1] += by_partner_start_[j];
    by_partner_.resize(partner.size());
    std::vector<std::uint32_t> fill(by_partner_start_.begin(), by_partner_start_.end() - 1);
    for (std::size_t k = 0; k < partner.size(); ++k) by_partner_[fill[partner[k]]++] = static_cast<std::uint32_t>(k);
  }

  double skin_;
  double prune_skin_ = 0.0;
  double cutoff_ = 0.0;
  std::array<int, D> n_cells_{};
  Vec<D> cell_width_ = Vec<D>::Ones();
  int n_cells_total_ = 0;
  bool needs_dedupe_ = true;
  std::vector<std::uint32_t> cell_start_, cell_particles_;
  std::vector<int> cell_of_;                 ///< cell of each particle slot
  std::vector<std::uint32_t> stencil_start_;  ///< per cell, into stencil_cells_
  std::vector<int> stencil_cells_;
  std::vector<std::uint32_t> prev_row_start_, prev_partner_;
  std::vector<std::uint32_t> by_partner_start_, by_partner_;  ///< pairs of each particle as partner j
  double speed_bound_ = 0.0;  ///< B of the rebuild rule
  double time_since_build_ = 0.0;
  double prune_bound_ = 0.0;  ///< B' of the prune rule
  double time_since_prune_ = 0.0;
  std::size_t n_builds_ = 0;
  std::size_t n_prunes_ = 0;
};

}  // namespace bagnold
