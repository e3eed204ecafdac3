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
// range of neighbour cells is shifted and widened from 3 to 4 columns there. Each stencil entry is
// a run of cells adjacent in x together with the periodic image it is seen through (a PairShift), so a candidate pair
// needs no nearest-image search (the rounding in Box::nearest_shift was the build's top cost,
// perf), and a listed pair takes its entry's image: the nearest one, since the pair is closer
// than the cutoff, less than half a box side. In a small box (fewer than 3 cells a side) one cell
// appears in several entries, each with its own image, and at most one of them is within reach:
// no pair is listed twice.
//
// Pruned list (a dual pair list, as GROMACS's dynamic pruning: an outer list of radius
// rlistOuter pruned every nstlistPrune steps to rlistInner, Pall et al. 2020, J. Chem. Phys.
// 153, 134110; manual.gromacs.org, nbnxm PairlistParams): the contact loop visits only
// `active`, the listed pairs whose gap was below prune_skin = skin / 20 at the last prune (the
// summary's neighbour_prunes counts them); a prune is a pass over the list, repeated when the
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
#include "bagnold/parallel.hpp"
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

  /// Threads for builds and prunes (the list is the same for any count; one thread runs inline,
  /// parallel.hpp).
  void set_threads(int threads) { threads_ = std::max(1, threads); }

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

    // Rows in slot order (rows() says how), sized by the most candidates any cell has.
    std::size_t most_candidates = 0;
    for (int cell = 0; cell < n_cells_total_; ++cell) {
      std::size_t cand = 0;
      for (int e = 0; e < stencil_count_[cell]; ++e) {
        const int e_at = kMaxStencil * cell + e;
        cand += cell_start_[stencil_last_[e_at] + 1] - cell_start_[stencil_cells_[e_at]];
      }
      most_candidates = std::max(most_candidates, cand);
    }
    row_start.assign(n + 1, 0);
    partner.clear();
    shift.clear();
    if (threads_ <= 1) {
      rows(p, box, 0, n, most_candidates, scratch_[0], partner, shift);
    } else {
      // Blocks of rows on each thread into its own arrays, joined in thread order: the same list
      // as one thread builds (the build was ~13 % of a 2-thread run at N = 10 000, serial, perf).
      scratch_.resize(static_cast<std::size_t>(threads_));
      on_threads(threads_, [&](int t) {
        Scratch& sc = scratch_[t];
        sc.partner.clear();
        sc.shift.clear();
        rows(p, box, block_begin(n, threads_, t), block_begin(n, threads_, t + 1), most_candidates, sc, sc.partner, sc.shift);
      });
      for (int t = 0; t < threads_; ++t) {
        partner.insert(partner.end(), scratch_[t].partner.begin(), scratch_[t].partner.end());
        shift.insert(shift.end(), scratch_[t].shift.begin(), scratch_[t].shift.end());
      }
    }
    for (std::size_t i = 0; i < n; ++i) row_start[i + 1] += row_start[i];  // rows() left the lengths
    owner.resize(partner.size());
    for (std::size_t i = 0; i < n; ++i)
      std::fill(owner.begin() + row_start[i], owner.begin() + row_start[i + 1], static_cast<std::uint32_t>(i));
    index_by_partner(n);
    time_since_build_ = 0.0;
    speed_bound_ = 0.0;
    ++n_builds_;
    prune(p, box);
  }

  /// Recompute `active` from the current positions and stored images (see the top comment).
  void prune(const Particles<D>& p, const Box<D>& box) {
    const std::size_t n_pairs = partner.size();
    previous_active.swap(active);
    active.resize(n_pairs);
    if (threads_ <= 1) {
      active.resize(prune_block(p, box, 0, n_pairs, active.data()));
    } else {
      // each thread its block of pairs into its own stretch of `active`, closed up in order after
      std::vector<std::size_t>& kept = prune_kept_;
      kept.assign(static_cast<std::size_t>(threads_), 0);
      on_threads(threads_, [&](int t) {
        const std::size_t lo = block_begin(n_pairs, threads_, t);
        kept[t] = prune_block(p, box, lo, block_begin(n_pairs, threads_, t + 1), active.data() + lo);
      });
      std::size_t m = kept[0];
      for (int t = 1; t < threads_; ++t) {
        const std::size_t lo = block_begin(n_pairs, threads_, t);
        if (m != lo) std::copy(active.begin() + lo, active.begin() + lo + kept[t], active.begin() + m);
        m += kept[t];
      }
      active.resize(m);
    }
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
  // One build thread's working arrays: a row's candidates, and its block of rows.
  struct Scratch {
    std::vector<std::uint32_t> row_partner;
    std::vector<PairShift<D>> row_shift;
    std::vector<std::uint32_t> partner;
    std::vector<PairShift<D>> shift;
  };

  /// Pairs [k_lo, k_hi) within the prune skin of contact, into out (ascending); returns how many.
  std::size_t prune_block(const Particles<D>& p, const Box<D>& box, std::size_t k_lo, std::size_t k_hi,
                          std::uint32_t* out) const {
    const Box<D> b = box;  // a private copy: the stores below cannot force reloads of its doubles
    const double s = prune_skin_;
    const Vec<D>* const x = p.x.data();
    const double* const radius = p.radius.data();
    std::size_t m = 0;
    for (std::size_t k = k_lo; k < k_hi; ++k) {
      const std::uint32_t i = owner[k], j = partner[k];
      const double reach = radius[i] + radius[j] + s;
      out[m] = static_cast<std::uint32_t>(k);  // kept only if the test passes: no branch
      m += b.image_shifted(x[i], x[j], shift[k]).r2 < reach * reach ? 1 : 0;
    }
    return m;
  }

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
    // What the candidate loop reads of each particle, in cell order: a cell's candidates (and
    // the x-neighbouring cells') are then contiguous in memory, not scattered over the slots
    // (the candidates' x loads were the build's top cost at N = 10 000, where x spills L1).
    cell_x_.resize(n);
    cell_radius_.resize(n);
    cell_fixed_.resize(n);
    for (std::size_t c = 0; c < n; ++c) {
      const std::uint32_t j = cell_particles_[c];
      cell_x_[c] = p.x[j];
      cell_radius_[c] = p.radius[j];
      cell_fixed_[c] = p.fixed[j];
    }
  }

  /// Rows [lo, hi) of the list, appended to out_partner and out_shift; each row's length goes to
  /// row_start[i + 1]. Each row is gathered in the scratch buffer without branches (every
  /// candidate is written, and kept by advancing the end only if it is a pair: the tests j > i
  /// and "within reach" were half of all mispredicted branches of a run, callgrind --branch-sim),
  /// sorted there, then appended.
  void rows(const Particles<D>& p, const Box<D>& box, std::size_t lo, std::size_t hi, std::size_t most_candidates,
            Scratch& sc, std::vector<std::uint32_t>& out_partner, std::vector<PairShift<D>>& out_shift) {
    if (sc.row_partner.size() < most_candidates) {
      sc.row_partner.resize(most_candidates);
      sc.row_shift.resize(most_candidates);
    }
    const Box<D> b = box;  // private copy (see prune)
    const Vec<D>* const x = p.x.data();
    const double* const radius = p.radius.data();
    const std::uint8_t* const fixed = p.fixed.data();
    std::uint32_t* const row_j = sc.row_partner.data();
    PairShift<D>* const row_s = sc.row_shift.data();
    // local copies of the members' data pointers: the one-byte shift stores may alias anything,
    // so members would be reloaded after each of them
    const std::uint32_t* const cell_start = cell_start_.data();
    const std::uint32_t* const cell_particles = cell_particles_.data();
    const Vec<D>* const cell_x = cell_x_.data();
    const double* const cell_radius = cell_radius_.data();
    const std::uint8_t* const cell_fixed = cell_fixed_.data();
    const int* const stencil_cells = stencil_cells_.data();
    const int* const stencil_last = stencil_last_.data();
    const PairShift<D>* const stencil_shifts = stencil_shifts_.data();
    const std::uint8_t* const stencil_count = stencil_count_.data();
    const int* const cell_of = cell_of_.data();
    for (std::size_t i = lo; i < hi; ++i) {
      const int cell = cell_of[i];
      const Vec<D> xi = x[i];
      const double ri = radius[i] + skin_;
      const std::uint8_t fixed_i = fixed[i];
      std::size_t m = 0;
      for (int e = 0; e < stencil_count[cell]; ++e) {
        const int e_at = kMaxStencil * cell + e;
        const PairShift<D> image = stencil_shifts[e_at];
        const std::uint32_t c_end = cell_start[stencil_last[e_at] + 1];
        for (std::uint32_t c = cell_start[stencil_cells[e_at]]; c < c_end; ++c) {
          const std::uint32_t j = cell_particles[c];
          const double reach = ri + cell_radius[c];
          const bool keep = (j > i) & !(fixed_i & cell_fixed[c]) & (b.image_shifted(xi, cell_x[c], image).r2 < reach * reach);
          row_j[m] = j;
          row_s[m] = image;
          m += keep ? 1 : 0;
        }
      }
      sort_row(row_j, row_s, m);
      out_partner.insert(out_partner.end(), row_j, row_j + m);
      out_shift.insert(out_shift.end(), row_s, row_s + m);
      row_start[i + 1] = static_cast<std::uint32_t>(m);
    }
  }

  /// Sort a row of m partners (and their shifts with them) by partner: insertion sort, rows
  /// hold a few pairs.
  static void sort_row(std::uint32_t* j_of, PairShift<D>* shift_of, std::size_t m) {
    for (std::size_t a = 1; a < m; ++a) {
      const std::uint32_t j = j_of[a];
      const PairShift<D> sh = shift_of[a];
      std::size_t k = a;
      for (; k > 0 && j_of[k - 1] > j; --k) {
        j_of[k] = j_of[k - 1];
        shift_of[k] = shift_of[k - 1];
      }
      j_of[k] = j;
      shift_of[k] = sh;
    }
  }

  /// The candidate cells of every cell with their images, kMaxStencil slots per cell
  /// (stencil_cells_, stencil_shifts_, stencil_count_). Only the rows next to a y face depend on
  /// the Lees-Edwards offset: they are recomputed at every build, the others only when the grid
  /// changes (the whole stencil was 1.4 % of a run's instructions and 9 % of its mispredicted
  /// branches when it was recomputed every build).
  void build_stencils(const Box<D>& box) {
    std::array<bool, D> periodic{};
    for (int d = 0; d < D; ++d) periodic[d] = box.periodic(d);
    const bool same_grid = stencil_grid_ == n_cells_ && stencil_periodic_ == periodic &&
                           stencil_cells_.size() == static_cast<std::size_t>(kMaxStencil) * n_cells_total_;
    if (!same_grid) {
      stencil_cells_.assign(static_cast<std::size_t>(kMaxStencil) * n_cells_total_, 0);
      stencil_last_.assign(stencil_cells_.size(), 0);
      stencil_shifts_.assign(stencil_cells_.size(), PairShift<D>{});
      stencil_count_.assign(n_cells_total_, 0);
      stencil_grid_ = n_cells_;
      stencil_periodic_ = periodic;
    }
    std::array<int, D> c{};
    if (!same_grid) {
      for (int cell = 0; cell < n_cells_total_; ++cell) {
        unflatten(cell, c);
        stencil(cell, c, box);
      }
      return;
    }
    // only the two rows at the y faces (flat index: x fastest, then y, then z)
    const int layers = D == 3 ? n_cells_[D - 1] : 1;
    for (int cy : {0, n_cells_[1] - 1}) {
      for (int cz = 0; cz < layers; ++cz) {
        for (int cx = 0; cx < n_cells_[0]; ++cx) {
          c[0] = cx;
          c[1] = cy;
          if constexpr (D == 3) c[2] = cz;
          stencil(flatten(c), c, box);
        }
      }
      if (n_cells_[1] == 1) break;  // one row: it is both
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

  /// The cells that may hold a partner of a particle in cell c (flat index `cell`), each with
  /// the image it is seen through, into that cell's stencil slots: j's image is x_j + n_x L_x + n_y (offset, L_y) + n_z L_z (box.hpp,
  /// PairShift), n_y = +1 for the row above the top face, n_x and n_z the whole periods the
  /// unwrapped cell index lies beyond the grid.
  void stencil(int cell, const std::array<int, D>& c, const Box<D>& box) {
    int count = 0;
    // cells adjacent in x (consecutive flat indices) seen through the same image merge into one
    // entry, a contiguous run of candidates: 9 runs instead of 27 cells in the interior, and a
    // third of the inner loops' exits, each a likely mispredicted branch
    const auto add = [&](const std::array<int, D>& nb, const PairShift<D>& image) {
      const int flat = flatten(nb);
      const int prev = kMaxStencil * cell + count - 1;
      if (count > 0 && stencil_last_[prev] + 1 == flat && stencil_shifts_[prev] == image) {
        stencil_last_[prev] = flat;
        return;
      }
      stencil_cells_[prev + 1] = flat;
      stencil_last_[prev + 1] = flat;
      stencil_shifts_[prev + 1] = image;
      ++count;
    };
    const auto wrap = [](int unwrapped, int n_cells, int& wrapped) {
      wrapped = ((unwrapped % n_cells) + n_cells) % n_cells;
      return static_cast<std::int8_t>((unwrapped - wrapped) / n_cells);
    };
    std::array<int, D> nb{};
    PairShift<D> image;
    for (int dy = -1; dy <= 1; ++dy) {
      int cy = c[1] + dy;
      double shift_cells = 0.0;  // x displacement of the image row, in cell widths
      image.n[1] = 0;
      if (cy < 0 || cy >= n_cells_[1]) {
        if (!box.periodic(1)) continue;
        const int up = cy >= n_cells_[1] ? 1 : -1;
        cy -= up * n_cells_[1];
        image.n[1] = static_cast<std::int8_t>(up);
        shift_cells = up * box.offset() / cell_width_[0];
      }
      int x_lo = c[0] - 1, x_hi = c[0] + 1;
      if (shift_cells != 0.0) {
        x_lo = static_cast<int>(std::floor(c[0] - 2 - shift_cells)) + 1;
        x_hi = static_cast<int>(std::ceil(c[0] + 2 - shift_cells)) - 1;
      }
      nb[1] = cy;
      const auto row_along_x = [&]() {  // the cells x_lo..x_hi of layer nb[2] (3-d) of row cy
        for (int cx = x_lo; cx <= x_hi; ++cx) {
          image.n[0] = 0;
          int wx = cx;
          if (wx < 0 || wx >= n_cells_[0]) {
            if (!box.periodic(0)) continue;
            image.n[0] = wrap(cx, n_cells_[0], wx);
          }
          nb[0] = wx;
          add(nb, image);
        }
      };
      if constexpr (D == 3) {
        for (int dz = -1; dz <= 1; ++dz) {
          int cz = c[2] + dz;
          image.n[2] = 0;
          if (cz < 0 || cz >= n_cells_[2]) {
            if (!box.periodic(2)) continue;
            image.n[2] = wrap(cz, n_cells_[2], cz);
          }
          nb[2] = cz;
          row_along_x();
        }
      } else {
        row_along_x();
      }
    }
    stencil_count_[cell] = static_cast<std::uint8_t>(count);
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
  std::vector<std::uint32_t> cell_start_, cell_particles_;
  std::vector<Vec<D>> cell_x_;                ///< x of cell_particles_[c] (bin says why)
  std::vector<double> cell_radius_;           ///< radius of cell_particles_[c]
  std::vector<std::uint8_t> cell_fixed_;      ///< fixed flag of cell_particles_[c]
  std::vector<int> cell_of_;                 ///< cell of each particle slot
  // at most 3 rows (y) x 4 columns (x, across a Lees-Edwards face) x 3 layers (z) per stencil
  static constexpr int kMaxStencil = D == 3 ? 36 : 12;
  std::vector<int> stencil_cells_;            ///< kMaxStencil slots per cell: first cell of a run
  std::vector<int> stencil_last_;             ///< last cell of each run (consecutive in x)
  std::vector<PairShift<D>> stencil_shifts_;  ///< the image each stencil entry is seen through
  std::vector<std::uint8_t> stencil_count_;   ///< used slots per cell
  std::array<int, D> stencil_grid_{};         ///< the grid the stencils were made for
  std::array<bool, D> stencil_periodic_{};
  std::vector<Scratch> scratch_ = std::vector<Scratch>(1);  ///< per build thread
  int threads_ = 1;
  std::vector<std::size_t> prune_kept_;  ///< per thread: pairs its prune block kept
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
