#pragma once
// The event-driven engine: smooth inelastic rigid spheres in a periodic box, optionally sheared
// by Lees-Edwards boundaries (Box's conventions: x flow, y gradient, z vorticity; the image cell
// above moves at +gammadot L_y and is displaced by +offset).
//
// Between events every sphere moves on a straight line; positions are stored lazily (x_i at the
// time of i's last update), so an event touches only its participants. Events:
//   collision      two spheres touch while approaching (hard_sphere_collision.hpp), restitution
//                  e, or 1 under the TC guard (tc_model.hpp);
//   cell crossing  a sphere leaves its cell; at a box face it is re-inserted exactly as Box::wrap
//                  does (at a y face: x shifted by -/+offset, v_x by -/+gammadot L_y, so the
//                  fluctuation velocity is continuous and no other sphere's prediction changes);
//   brick shift    the Lees-Edwards offset passes a multiple of the cell width in x: the image
//                  row across the y faces slides by one cell, and the top row meets a new
//                  column of image cells (a global event, kept apart from the calendar).
// The calendar (event_calendar.hpp) holds one entry per sphere, invalidated by event counters.
//
// Cells have a width of at least the largest contact distance r_i + r_j, so a pair that can
// touch before either leaves its cell sits in neighbouring cells. A cell's stencil is its 3x3x3
// block, except across a Lees-Edwards face: there the image row is displaced by the offset, and
// 4 cells in x (for offsets between k w and (k+1) w) cover every sphere within a cell width of
// the row. Each stencil cell carries its image as a Box PairShift, so a prediction is
// Box::image_shifted without any rounding. With at least 4 cells per side no cell appears twice
// in a stencil (a cell can come back with another image after a brick shift: it is then a new
// neighbour), and a touching pair (|dr| = r_i + r_j < L/2) is seen through its nearest image.
// After a crossing a sphere predicts only against the layer of cells that was not in its old
// stencil; after a collision, and after a Lees-Edwards re-insertion (a new image frame), against
// all.
//
// Stress (momentum flux, positive in compression, Walton's p_ij, as in run/shear_observables.hpp)
// averaged over a measurement window [t0, t1] of length tau:
//   kinetic      (1/(V tau)) int sum_i m_i C_i C_i dt,  C_i = v_i - u(y_i), u = gammadot (y - y_c);
//                C changes between collisions as the sphere crosses streamlines (dC_x/dt =
//                -gammadot v_y), so the integral is taken exactly over each free flight;
//   collisional  (1/(V tau)) sum_collisions r_ij J_ij,  r_ij = x_i - x_j through the image used
//                (|r_ij| = r_i + r_j), J_ij the impulse on i; p_ab = r_a J_b.
// The impulsive flux is the rigid limit of the soft engine's time-averaged r_ij F_ij.
// Units: whatever the particles and box are given in; sample() scales as ShearScales says.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "bagnold/box.hpp"
#include "bagnold/event/event_calendar.hpp"
#include "bagnold/event/hard_sphere_collision.hpp"
#include "bagnold/event/tc_model.hpp"
#include "bagnold/particles.hpp"
#include "bagnold/run/shear_observables.hpp"

namespace bagnold::event {

struct EventDrivenOptions {
  double restitution = 1.0;  ///< constant normal restitution e, 0 < e <= 1
  TcModel tc{};              ///< collapse guard; t_c = 0 is off
};

/// Sums over one measurement window; stresses are dimensional (divide by the stress scale).
struct StressWindow {
  double t_begin = 0.0;
  double duration = 0.0;
  double volume = 1.0;
  double mass = 0.0;               ///< total mass of the spheres
  Mat3 kinetic_integral = Mat3::Zero();   ///< int sum m C C dt
  Mat3 collisional_sum = Mat3::Zero();    ///< sum r_ij J_ij
  std::uint64_t collisions = 0;
  double dissipated = 0.0;         ///< kinetic energy lost in the window's collisions
  double fluct_energy_begin = 0.0; ///< sum m C^2 / 2 at the window's start
  double fluct_energy_end = 0.0;   ///< and at its end

  Mat3 kinetic() const { return kinetic_integral / (volume * duration); }
  Mat3 collisional() const { return collisional_sum / (volume * duration); }
  Mat3 total() const { return kinetic() + collisional(); }
  /// Time-averaged temperature tensor per unit mass, sum m C C / sum m.
  Mat3 temperature() const { return kinetic_integral / (mass * duration); }
};

enum class AdvanceStatus { kReached, kStalled };

/// How advance_to ended; on a stall the engine stays at the last event's time.
struct AdvanceResult {
  AdvanceStatus status = AdvanceStatus::kReached;
  double time = 0.0;
  std::uint64_t collisions = 0;  ///< in this call
};

struct EventCounts {
  std::uint64_t collisions = 0;
  std::uint64_t elastic_by_tc = 0;   ///< collisions the TC guard made elastic
  std::uint64_t crossings = 0;
  std::uint64_t stale = 0;           ///< invalidated entries that came due
  std::uint64_t brick_shifts = 0;
  std::uint64_t grazing = 0;         ///< due collisions found separating (rounding): no impulse
  std::uint64_t off_contact = 0;     ///< due collisions whose |dr| missed r_i + r_j by > 1e-9: a missed collision (a bug)
};

class EventDrivenShear {
 public:
  /// Takes the spheres (inside the box, not overlapping: an approaching overlapping pair collides
  /// at once) and the box; the box's shear rate (>= 0) and current offset are the ones used.
  /// Engine time starts at 0. Smooth spheres only: angular velocities are left as they are.
  EventDrivenShear(Particles<3> particles, const Box<3>& box, const EventDrivenOptions& options)
      : p_(std::move(particles)), box_(box), opt_(options) {
    if (!(opt_.restitution > 0.0 && opt_.restitution <= 1.0)) {
      throw std::invalid_argument("event-driven engine: restitution must be in (0, 1], got " +
                                  std::to_string(opt_.restitution));
    }
    if (!(opt_.tc.t_c >= 0.0)) throw std::invalid_argument("event-driven engine: TC t_c must be >= 0");
    if (box_.shear_rate() < 0.0) {
      throw std::invalid_argument("event-driven engine: shear rate must be >= 0 (flip the y axis)");
    }
    const std::size_t n = p_.size();
    if (n < 2) throw std::invalid_argument("event-driven engine: needs at least 2 spheres");
    const double sigma_max = 2.0 * p_.max_radius();
    for (int d = 0; d < 3; ++d) {
      if (!box_.periodic(d)) throw std::invalid_argument("event-driven engine: every side must be periodic (no walls yet)");
      nc_[d] = static_cast<int>(std::floor(box_.length()[d] / sigma_max));
      if (nc_[d] < 4) {
        throw std::invalid_argument("event-driven engine: each box side must hold at least 4 sphere diameters (side " +
                                    std::to_string(d) + " is " + std::to_string(box_.length()[d]) + ")");
      }
      w_[d] = box_.length()[d] / nc_[d];
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (p_.fixed[i]) throw std::invalid_argument("event-driven engine: fixed particles are not supported");
      for (int d = 0; d < 3; ++d) {
        if (!(p_.x[i][d] >= box_.lo()[d] && p_.x[i][d] < box_.hi()[d])) {
          throw std::invalid_argument("event-driven engine: particle " + std::to_string(i) + " is outside the box");
        }
      }
    }
    offset0_ = box_.offset_unwrapped();
    speed_ = box_.image_speed();
    if (box_.sheared()) {
      shift_k_ = static_cast<long long>(std::floor(offset0_ / w_[0]));
      next_shift_ = ((shift_k_ + 1) * w_[0] - offset0_) / speed_;
    }
    hot_.resize(n);
    for (std::size_t i = 0; i < n; ++i) hot_[i] = Hot{p_.x[i], 0.0, p_.v[i], p_.radius[i]};
    last_collision_.assign(n, -kNever);
    seg_start_.assign(n, 0.0);
    cell_of_.assign(n, 0);
    cc_.assign(n, {0, 0, 0});
    next_.assign(n, -1);
    prev_.assign(n, -1);
    head_.assign(static_cast<std::size_t>(nc_[0]) * nc_[1] * nc_[2], -1);
    for (std::size_t i = 0; i < n; ++i) {
      assign_cell_from_position(i);
      insert(i);
    }
    calendar_.reset(n);
    for (std::size_t i = 0; i < n; ++i) predict_all(i);
    for (std::size_t i = 0; i < n; ++i) total_mass_ += p_.mass[i];
  }

  double time() const { return now_; }
  const Box<3>& box() const { return box_; }
  const EventCounts& counts() const { return counts_; }
  const EventDrivenOptions& options() const { return opt_; }
  std::size_t size() const { return p_.size(); }
  /// Time of i's last collision (-infinity before the first).
  double last_collision_time(std::size_t i) const { return last_collision_[i]; }
  /// Change e from now on (e.g. an elastic start, then cooling); predictions do not depend on e.
  void set_restitution(double e) {
    if (!(e > 0.0 && e <= 1.0)) throw std::invalid_argument("event-driven engine: restitution must be in (0, 1]");
    opt_.restitution = e;
  }
  /// Cells per side (for tests and reports).
  std::array<int, 3> cells() const { return nc_; }

  /// All spheres at the current time (advances the lazy positions; events are unchanged).
  const Particles<3>& particles() {
    synchronise();
    return p_;
  }

  /// Process every event up to time t_end and stop there. With a collision cap, a run that
  /// needs more than max_collisions collisions to get there stops at the last event and
  /// reports kStalled (inelastic collapse: the event rate diverges at a finite time).
  AdvanceResult advance_to(double t_end,
                           std::uint64_t max_collisions = std::numeric_limits<std::uint64_t>::max()) {
    AdvanceResult out;
    const std::uint64_t start = counts_.collisions;
    while (true) {
      const double tc = calendar_.top_time();
      const double tn = std::min(tc, next_shift_);
      if (tn > t_end) break;
      if (counts_.collisions - start >= max_collisions) {
        out.status = AdvanceStatus::kStalled;
        break;
      }
      if (validate_) validate_next_event(tn);
      now_ = tn;
      if (next_shift_ <= tc) {
        brick_shift();
        continue;
      }
      const std::size_t i = calendar_.top();
      const ParticleEvents& ev = calendar_.events(i);
      if (ev.crossing_time <= ev.collision_time) {
        cross(i);
      } else if (calendar_.collision_valid(i)) {
        collide(i, static_cast<std::size_t>(ev.partner));
      } else {
        ++counts_.stale;
        predict_all(i);
      }
    }
    if (out.status == AdvanceStatus::kReached && t_end > now_) now_ = t_end;
    out.time = now_;
    out.collisions = counts_.collisions - start;
    return out;
  }

  /// Test the calendar against all pairs before every event (O(N^2) each: tests only). A pair
  /// that would touch before the next event is a missed collision: std::logic_error names it.
  void set_validation(bool on) { validate_ = on; }

  /// Start a measurement window at the current time.
  void begin_window() {
    window_ = StressWindow{};
    window_.t_begin = now_;
    window_.volume = box_.volume();
    window_.mass = total_mass_;
    std::fill(seg_start_.begin(), seg_start_.end(), now_);
    window_.fluct_energy_begin = fluctuation_energy();
    measuring_ = true;
  }

  /// Close the window at the current time and return its sums.
  StressWindow end_window() {
    for (std::size_t i = 0; i < p_.size(); ++i) flush_kinetic(i);
    window_.duration = now_ - window_.t_begin;
    window_.fluct_energy_end = fluctuation_energy();
    measuring_ = false;
    return window_;
  }

  /// The window as one ShearSample row (the soft engine's columns; rigid spheres have no
  /// lasting contacts, so the contact count and overlaps are 0, and smooth ones no spin).
  ShearSample sample(const StressWindow& w, const ShearScales& s) {
    synchronise();
    const Mat3 pt = w.total() / s.stress;
    const Mat3 pk = w.kinetic() / s.stress;
    const Mat3 T = w.temperature() / s.temperature;
    Vec3 momentum = Vec3::Zero();
    for (std::size_t i = 0; i < p_.size(); ++i) {
      momentum += p_.mass[i] * (p_.v[i] - box_.streaming_velocity(p_.x[i]));
    }
    ShearSample::SampleParts parts;  // rigid spheres: no rotation, no contacts, no overlaps
    parts.strain = s.strain_rate * now_;
    parts.total = pt;
    parts.kinetic = pk;
    parts.temperature = T;
    parts.ke_translational = 0.5 * w.kinetic_integral.trace() / w.duration;
    parts.momentum = momentum;
    parts.lees_edwards_offset = box_.offset();
    parts.time = now_;
    return ShearSample::from_parts(parts);
  }

  /// Fluctuation energy sum m C^2 / 2, C = v - u(y), at the current time. Over a window it obeys
  ///   E(t1) - E(t0) = -gammadot V tau p_xy - dissipated
  /// exactly (free flight: dC_x/dt = -gammadot C_y; a collision through an image adds
  /// -gammadot r_y J_x besides its loss): the shear work done on the cell, a check on the stress.
  double fluctuation_energy() const {
    double e = 0.0;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      const Vec3 x = position_at(i, now_);
      Vec3 C = hot_[i].v;
      C[0] -= box_.streaming_speed(x[1]);
      e += 0.5 * p_.mass[i] * C.squaredNorm();
    }
    return e;
  }

  /// Kinetic energy sum m v^2 / 2 in the lab frame (for conservation checks).
  double kinetic_energy() const {
    double e = 0.0;
    for (std::size_t i = 0; i < p_.size(); ++i) e += 0.5 * p_.mass[i] * hot_[i].v.squaredNorm();
    return e;
  }

 private:
  /// The reference the cells must agree with: every pair through Box's nearest image, by brute
  /// force (image_pair rounds, the stencils do not).
  void validate_next_event(double t_next) {
    sync_box(now_);
    for (std::size_t a = 0; a < hot_.size(); ++a) {
      const Vec3 xa = position_at(a, now_);
      for (std::size_t b = a + 1; b < hot_.size(); ++b) {
        const ImagePair<3> ip = image_pair(box_, xa, hot_[a].v, position_at(b, now_), hot_[b].v);
        const double s = collision_time(ip.dr, ip.dv, hot_[a].r + hot_[b].r);
        if (now_ + s < t_next - 1e-12 * (1.0 + std::abs(t_next))) {
          throw std::logic_error("event-driven engine: missed collision of " + std::to_string(a) + " and " +
                                 std::to_string(b) + " due at " + std::to_string(now_ + s) + ", next event at " +
                                 std::to_string(t_next));
        }
      }
    }
  }

  // ---- time and positions -------------------------------------------------------------------
  /// Put the box's offset at time t (several calls per event share one fmod).
  void sync_box(double t) {
    if (!box_.sheared() || t == synced_time_) return;
    box_.set_offset_unwrapped(offset0_ + speed_ * t);
    synced_time_ = t;
  }
  Vec3 position_at(std::size_t i, double t) const { return hot_[i].x + hot_[i].v * (t - hot_[i].t); }
  void advance_particle(std::size_t i) {
    hot_[i].x = position_at(i, now_);
    hot_[i].t = now_;
  }
  void synchronise() {
    sync_box(now_);
    for (std::size_t i = 0; i < p_.size(); ++i) {
      advance_particle(i);
      p_.x[i] = hot_[i].x;
      p_.v[i] = hot_[i].v;
    }
  }

  // ---- cells --------------------------------------------------------------------------------
  int cell_id(int cx, int cy, int cz) const { return cx + nc_[0] * (cy + nc_[1] * cz); }
  static int wrap_index(int c, int n) { return c < 0 ? c + n : (c >= n ? c - n : c); }
  void assign_cell_from_position(std::size_t i) {
    for (int d = 0; d < 3; ++d) {
      int c = static_cast<int>(std::floor((hot_[i].x[d] - box_.lo()[d]) / w_[d]));
      cc_[i][d] = std::clamp(c, 0, nc_[d] - 1);
    }
    cell_of_[i] = cell_id(cc_[i][0], cc_[i][1], cc_[i][2]);
  }
  void insert(std::size_t i) {
    const int c = cell_of_[i];
    prev_[i] = -1;
    next_[i] = head_[c];
    if (head_[c] >= 0) prev_[head_[c]] = static_cast<std::int32_t>(i);
    head_[c] = static_cast<std::int32_t>(i);
  }
  void remove(std::size_t i) {
    if (prev_[i] >= 0) next_[prev_[i]] = next_[i]; else head_[cell_of_[i]] = next_[i];
    if (next_[i] >= 0) prev_[next_[i]] = prev_[i];
  }
  /// The face between cell c and c + 1 along d (the box faces exactly, as Box::wrap tests them).
  double face(int d, int c) const {
    if (c <= 0) return box_.lo()[d];
    if (c >= nc_[d]) return box_.hi()[d];
    return box_.lo()[d] + c * w_[d];
  }

  /// One cell of a stencil and the periodic image (whole periods, Box's PairShift) through which
  /// its spheres are seen from the stencil's centre cell.
  struct StencilCell {
    int cell;
    PairShift<3> shift;
  };
  static int floor_div(int a, int n) { return a >= 0 ? a / n : -((-a + n - 1) / n); }
  /// The brick shift k (offset ~ k w_x) of the image row, in the wrap of the box's offset: the
  /// offset is fmod(unwrapped, L_x), which at a multiple of L_x can round to L_x - eps while the
  /// event count says k = 0 (or to eps while it says n - 1). A stencil cell's image n_x is
  /// counted from k, so k is taken as the representative closest to offset / w_x (-1..n), or
  /// every image through a Lees-Edwards face would be a whole L_x off around the wrap.
  int lees_edwards_k() const {
    if (!box_.sheared()) return 0;
    int k = static_cast<int>(((shift_k_ % nc_[0]) + nc_[0]) % nc_[0]);
    const double gap = k * w_[0] - box_.offset();
    if (gap > 0.5 * box_.length()[0]) k -= nc_[0];
    if (gap < -0.5 * box_.length()[0]) k += nc_[0];
    return k;
  }

  /// The stencil of cell c: the cells whose spheres can touch one in c before either leaves its
  /// cell, with the image of each. Returns the count written to out (at most 9 + 9 + 12).
  /// Indices are enumerated unwrapped (xr, zr) in the frame of c's neighbourhood; the cell is
  /// xr mod n and the image n_x = floor(xr / n), which puts the image next to c.
  /// With edge_axis >= 0 only the layer at the stencil's edge in direction edge_dir along that
  /// axis: after a sphere moved by one cell that way (inside one image frame), exactly the cells
  /// that were not in its old stencil (a row's x range depends only on whether the row is an
  /// image row, and a move keeps the row types of the rows the two stencils share).
  int stencil(const std::array<int, 3>& c, StencilCell* out, int edge_axis = -1, int edge_dir = 0) const {
    int m = 0;
    const int k = lees_edwards_k();
    for (int dy = -1; dy <= 1; ++dy) {
      if (edge_axis == 1 && dy != edge_dir) continue;
      int y = c[1] + dy;
      int img = 0;
      if (y >= nc_[1]) { y -= nc_[1]; img = 1; }
      if (y < 0) { y += nc_[1]; img = -1; }
      int x_lo = c[0] - 1, x_hi = c[0] + 1;
      if (img != 0 && box_.sheared()) {
        // image above displaced by +offset = (k + f) w: cells cx-2-k .. cx+1-k; below by -offset
        if (img > 0) { x_lo = c[0] - 2 - k; x_hi = c[0] + 1 - k; }
        else { x_lo = c[0] - 1 + k; x_hi = c[0] + 2 + k; }
      }
      if (edge_axis == 0) {
        if (edge_dir > 0) x_lo = x_hi; else x_hi = x_lo;
      }
      const int z_lo = edge_axis == 2 ? c[2] + edge_dir : c[2] - 1;
      const int z_hi = edge_axis == 2 ? c[2] + edge_dir : c[2] + 1;
      for (int zr = z_lo; zr <= z_hi; ++zr) {
        const int nz = floor_div(zr, nc_[2]);
        const int z = zr - nz * nc_[2];
        for (int xr = x_lo; xr <= x_hi; ++xr) {
          const int nx = floor_div(xr, nc_[0]);
          StencilCell& sc = out[m++];
          sc.cell = cell_id(xr - nx * nc_[0], y, z);
          sc.shift.n[0] = static_cast<std::int8_t>(nx);
          sc.shift.n[1] = static_cast<std::int8_t>(img);
          sc.shift.n[2] = static_cast<std::int8_t>(nz);
        }
      }
    }
    return m;
  }

  // ---- prediction ---------------------------------------------------------------------------
  /// Offer i every collision with the spheres of one cell, from the current time.
  void predict_cell(std::size_t i, const Vec3& xi, const StencilCell& sc) {
    const double ri = hot_[i].r;
    for (std::int32_t j = head_[sc.cell]; j >= 0; j = next_[j]) {
      if (static_cast<std::size_t>(j) == i) continue;
      const Vec3 xj = position_at(static_cast<std::size_t>(j), now_);
      const PairImage<3> img = box_.image_shifted(xi, xj, sc.shift);
      Vec3 dv = hot_[i].v - hot_[j].v;
      dv[0] -= img.dvx;
      const double s = collision_time(img.dr, dv, ri + hot_[j].r);
      if (s < kNever) calendar_.offer_collision(i, now_ + s, static_cast<std::size_t>(j));
    }
  }
  void predict_crossing(std::size_t i, const Vec3& xi) {
    double best = kNever;
    int axis = 0, dir = 0;
    for (int d = 0; d < 3; ++d) {
      const double vd = hot_[i].v[d];
      double s = kNever;
      int sd = 0;
      if (vd > 0.0) { s = (face(d, cc_[i][d] + 1) - xi[d]) / vd; sd = 1; }
      else if (vd < 0.0) { s = (face(d, cc_[i][d]) - xi[d]) / vd; sd = -1; }
      else continue;
      if (s < 0.0) s = 0.0;  // the stored position lags its logical cell by rounding
      if (s < best) { best = s; axis = d; dir = sd; }
    }
    calendar_.set_crossing(i, now_ + best, axis, dir);
  }
  /// Forget i's collision entry and predict against its whole stencil, and its next crossing.
  void predict_all(std::size_t i) {
    sync_box(now_);
    const Vec3 xi = position_at(i, now_);
    calendar_.clear_collision(i);
    StencilCell cells[30];
    const int m = stencil(cc_[i], cells);
    for (int k = 0; k < m; ++k) predict_cell(i, xi, cells[k]);
    predict_crossing(i, xi);
    calendar_.update(i);
  }

  // ---- events -------------------------------------------------------------------------------
  void collide(std::size_t i, std::size_t j) {
    sync_box(now_);
    advance_particle(i);
    advance_particle(j);
    const ImagePair<3> ip = image_pair(box_, hot_[i].x, hot_[i].v, hot_[j].x, hot_[j].v);
    const double sigma = hot_[i].r + hot_[j].r;
    // a due collision must find the pair at contact; anything else is a collision the cells missed
    if (std::abs(ip.dr.norm() - sigma) > 1e-9 * sigma) ++counts_.off_contact;
    double e = opt_.restitution;
    if (opt_.tc.t_c > 0.0) {
      e = opt_.tc.restitution(e, now_, last_collision_[i], last_collision_[j]);
      if (e != opt_.restitution) ++counts_.elastic_by_tc;
    }
    const Vec3 J = smooth_impulse(ip.dr, ip.dv, p_.mass[i], p_.mass[j], e);
    if (J.squaredNorm() > 0.0) {
      if (measuring_) {
        flush_kinetic(i);
        flush_kinetic(j);
        window_.collisional_sum += ip.dr * J.transpose();
        ++window_.collisions;
        const double gn = ip.dv.dot(ip.dr) / ip.dr.norm();
        const double m_eff = p_.mass[i] * p_.mass[j] / (p_.mass[i] + p_.mass[j]);
        window_.dissipated += 0.5 * (1.0 - e * e) * m_eff * gn * gn;
      }
      hot_[i].v += J * p_.inv_mass[i];
      hot_[j].v -= J * p_.inv_mass[j];
      calendar_.bump(i);
      calendar_.bump(j);
      last_collision_[i] = now_;
      last_collision_[j] = now_;
      ++counts_.collisions;
    } else {
      ++counts_.grazing;
    }
    predict_all(i);
    predict_all(j);
  }

  void cross(std::size_t i) {
    ++counts_.crossings;
    advance_particle(i);
    const ParticleEvents& ev = calendar_.events(i);
    const int d = ev.crossing_axis, dir = ev.crossing_dir;
    const int c_new = cc_[i][d] + dir;
    remove(i);
    if (c_new >= 0 && c_new < nc_[d]) {
      cc_[i][d] = c_new;
      cell_of_[i] = cell_id(cc_[i][0], cc_[i][1], cc_[i][2]);
      insert(i);
      predict_new_cells(i, d, dir);
    } else if (d == 1) {
      // A Lees-Edwards face: put the sphere exactly on it (just below lo when leaving through
      // the bottom), so that Box::wrap re-inserts it once, with the offset of this instant.
      sync_box(now_);
      hot_[i].x[1] = dir > 0 ? box_.hi()[1] : std::nextafter(box_.lo()[1], -kNever);
      box_.wrap(hot_[i].x, hot_[i].v);
      assign_cell_from_position(i);
      insert(i);
      predict_all(i);
    } else {
      // x or z face: a plain periodic shift, the sphere starts at the opposite face.
      hot_[i].x[d] = dir > 0 ? box_.lo()[d] : std::nextafter(box_.hi()[d], -kNever);
      cc_[i][d] = dir > 0 ? 0 : nc_[d] - 1;
      cell_of_[i] = cell_id(cc_[i][0], cc_[i][1], cc_[i][2]);
      insert(i);
      predict_new_cells(i, d, dir);
    }
  }

  /// After a crossing inside the same image frame: the old collision entry stays (the course is
  /// unchanged), the layer of cells new to the stencil is searched, and the next crossing
  /// replaces this one.
  void predict_new_cells(std::size_t i, int axis, int dir) {
    sync_box(now_);
    const Vec3 xi = position_at(i, now_);
    StencilCell cells[12];
    const int m = stencil(cc_[i], cells, axis, dir);
    for (int k = 0; k < m; ++k) predict_cell(i, xi, cells[k]);
    predict_crossing(i, xi);
    calendar_.update(i);
  }

  /// The offset passed (k+1) w_x: the image row above the top row has slid by a cell, and every
  /// top-row sphere meets the image cells of one new column (cx - 2 - k in the row above). The
  /// bottom row's new neighbours are the same pairs seen from below, so the top row covers them.
  void brick_shift() {
    ++counts_.brick_shifts;
    ++shift_k_;
    next_shift_ = ((shift_k_ + 1) * w_[0] - offset0_) / speed_;
    sync_box(now_);
    const int k = lees_edwards_k();
    const int top = nc_[1] - 1;
    for (int cz = 0; cz < nc_[2]; ++cz) {
      for (int cx = 0; cx < nc_[0]; ++cx) {
        const int c = cell_id(cx, top, cz);
        if (head_[c] < 0) continue;
        const int xr = cx - 2 - k;
        const int nx = floor_div(xr, nc_[0]);
        StencilCell cells[3];
        for (int dz = -1; dz <= 1; ++dz) {
          const int zr = cz + dz, nz = floor_div(zr, nc_[2]);
          cells[dz + 1].cell = cell_id(xr - nx * nc_[0], 0, zr - nz * nc_[2]);
          cells[dz + 1].shift.n[0] = static_cast<std::int8_t>(nx);
          cells[dz + 1].shift.n[1] = 1;
          cells[dz + 1].shift.n[2] = static_cast<std::int8_t>(nz);
        }
        for (std::int32_t i = head_[c]; i >= 0; i = next_[i]) {
          const std::size_t ii = static_cast<std::size_t>(i);
          const Vec3 xi = position_at(ii, now_);
          for (const StencilCell& cell : cells) predict_cell(ii, xi, cell);
          calendar_.update(ii);
        }
      }
    }
  }

  // ---- measurement --------------------------------------------------------------------------
  /// Add i's free flight since its segment start to the kinetic integral. Along the flight
  /// C(t) = C_end - a (t_end - t) with a = (-gammadot v_y, 0, 0), so with D = t_end - t_start
  ///   int C C dt = C_end C_end D - (C_end a + a C_end) D^2/2 + a a D^3/3   (exact).
  /// A Lees-Edwards re-insertion keeps C continuous and v_y unchanged, so it needs no flush.
  void flush_kinetic(std::size_t i) {
    const double D = now_ - seg_start_[i];
    seg_start_[i] = now_;
    if (!(D > 0.0)) return;
    const Vec3 x = position_at(i, now_);
    Vec3 C = hot_[i].v;
    C[0] -= box_.streaming_speed(x[1]);
    const double a = -box_.shear_rate() * hot_[i].v[1];
    Mat3 m = C * C.transpose() * D;
    const double h = 0.5 * a * D * D;
    m(0, 0) += -2.0 * C[0] * h + a * a * D * D * D / 3.0;
    m(0, 1) -= C[1] * h; m(1, 0) -= C[1] * h;
    m(0, 2) -= C[2] * h; m(2, 0) -= C[2] * h;
    window_.kinetic_integral += p_.mass[i] * m;
  }

  Particles<3> p_;
  Box<3> box_;
  EventDrivenOptions opt_;
  EventCalendar calendar_;
  EventCounts counts_;
  double now_ = 0.0;
  double offset0_ = 0.0;       ///< the offset at engine time 0
  double speed_ = 0.0;         ///< gammadot L_y
  long long shift_k_ = 0;      ///< floor(offset_unwrapped / w_x), advanced by brick shifts
  double next_shift_ = kNever;
  double synced_time_ = std::numeric_limits<double>::quiet_NaN();
  std::array<int, 3> nc_{};
  Vec3 w_ = Vec3::Ones();
  /// What a prediction reads of a partner, in one cache line: the lazy position x at time t, the
  /// velocity and the radius (p_ holds the rest, and gets x and v back in synchronise()).
  struct alignas(64) Hot {
    Vec3 x;
    double t;
    Vec3 v;
    double r;
  };
  std::vector<Hot> hot_;
  std::vector<double> last_collision_;
  std::vector<double> seg_start_;
  std::vector<int> cell_of_;
  std::vector<std::array<int, 3>> cc_;
  std::vector<std::int32_t> next_, prev_, head_;
  double total_mass_ = 0.0;
  bool measuring_ = false;
  bool validate_ = false;
  StressWindow window_;
};

}  // namespace bagnold::event
