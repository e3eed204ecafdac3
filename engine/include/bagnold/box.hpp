#pragma once
// The simulation box: the only code in Bagnold that knows about periodicity and Lees-Edwards.
//
// The box spans [lo, lo + L) in each dimension. A dimension is periodic or open. With a shear
// rate gamma_dot > 0 the y faces are Lees-Edwards ("sliding brick") boundaries: the image cell
// above (y + L_y) moves at +gamma_dot L_y in x and is displaced in x by the accumulated `offset`;
// the cell below moves at -gamma_dot L_y and is displaced by -offset. With this convention the
// streaming velocity is u = gamma_dot (y - y_centre) x_hat.
//
// Everything that crosses a face goes through two functions:
//   image(dr)  for a pair separation dr = x_i - x_j: the separation to the nearest image of j,
//              and the image's velocity shift (so v_i - v_j - shift is the true relative velocity);
//   wrap(x,v)  for a particle that left the box: re-inserted with x shifted by -/+offset and
//              v_x changed by -/+ gamma_dot L_y when it crosses the top/bottom face.
// Valid for pair distances below half the smallest periodic side; the neighbour list checks this.
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "bagnold/force_inline.hpp"
#include "bagnold/vec.hpp"

namespace bagnold {

/// Nearest integer to x, rounding halves away from zero, for |x| < 2^62. An inline cast, because the
/// portable x86-64 baseline has no rounding instruction and std::nearbyint is then a libm call per
/// pair per step (measured: reports/performance/PROFILE.md). copysign, not `x >= 0 ? 0.5 : -0.5`:
/// GCC compiled the ternary to a branch on the sign of a pair separation, mispredicted half the
/// time (perf annotate of the contact loop). Which way an exact half goes does not matter here:
/// the neighbour list keeps every pair distance below half a box side.
BAGNOLD_FORCE_INLINE double round_half_away(double x) {
  return static_cast<double>(static_cast<long long>(x + std::copysign(0.5, x)));
}

template <int D>
struct PairImage {
  Vec<D> dr;        ///< x_i - (image of x_j)
  double dvx = 0;   ///< x-velocity of j's image relative to j: subtract from (v_i - v_j)_x
  double r2 = 0;    ///< |dr|^2
};

/// Which periodic image of j a listed pair uses, in whole box periods (-2..2; one byte each, so a
/// pair's image is 3 bytes of the list rather than 24: the list's memory traffic, not the three
/// conversions to double in image_shifted, is what the contact loop and the prune pay for):
/// the image is x_j + n_x L_x + n_y (offset, L_y) + n_z L_z.
/// The neighbour list stores one per pair (Box::nearest_shift) and keeps it current; for any pair
/// closer than half a box side it names the nearest image.
template <int D>
struct PairShift {
  std::int8_t n[D] = {};
  friend bool operator==(const PairShift&, const PairShift&) = default;
};

template <int D>
class Box {
 public:
  Box() = default;
  Box(const Vec<D>& lo, const Vec<D>& length, std::array<bool, D> periodic)
      : lo_(lo), L_(length), periodic_(periodic) {
    for (int d = 0; d < D; ++d) {
      if (!(L_[d] > 0.0)) throw std::invalid_argument("box side lengths must be positive");
      inv_L_[d] = 1.0 / L_[d];
      half_L_[d] = 0.5 * L_[d];
      hi_[d] = lo_[d] + L_[d];
    }
  }

  /// Turn the y faces into Lees-Edwards boundaries with shear rate gamma_dot (x and y periodic).
  void set_shear_rate(double gamma_dot) {
    if (gamma_dot != 0.0 && !(periodic_[0] && periodic_[1])) {
      throw std::invalid_argument("Lees-Edwards shear needs periodic x and y");
    }
    gamma_dot_ = gamma_dot;
  }

  const Vec<D>& lo() const { return lo_; }
  const Vec<D>& length() const { return L_; }
  /// lo + length: the (excluded) upper face of the half-open box.
  const Vec<D>& hi() const { return hi_; }
  Vec<D> centre() const { return lo_ + 0.5 * L_; }
  bool periodic(int d) const { return periodic_[d]; }
  double volume() const { return L_.prod(); }
  double shear_rate() const { return gamma_dot_; }
  bool sheared() const { return gamma_dot_ != 0.0; }

  /// Lees-Edwards x displacement of the image above, in [0, L_x).
  double offset() const { return offset_; }
  /// Total x displacement of the image above since t = 0, not reduced modulo L_x.
  double offset_unwrapped() const { return offset_unwrapped_; }
  /// Velocity of the image above relative to the primary cell.
  double image_speed() const { return gamma_dot_ * L_[1]; }

  /// Advance the Lees-Edwards offset by one time step.
  void advance(double dt) {
    if (!sheared()) return;
    offset_unwrapped_ += image_speed() * dt;
    offset_ = std::fmod(offset_unwrapped_, L_[0]);
    if (offset_ < 0) offset_ += L_[0];
  }

  /// Restore the offset (checkpoint restart).
  void set_offset_unwrapped(double s) {
    offset_unwrapped_ = 0.0;
    offset_ = 0.0;
    const double speed = image_speed();
    if (speed != 0.0) {
      offset_unwrapped_ = s;
      offset_ = std::fmod(s, L_[0]);
      if (offset_ < 0) offset_ += L_[0];
    }
  }

  /// Nearest image of j seen from i, for dr = x_i - x_j.
  /// Scalar code on purpose: this runs for every listed pair on every step, and building the
  /// result piecewise in an Eigen vector made the compiler store it and reload it packed
  /// (a store-forwarding stall per pair, the top hot spot of the contact loop in perf).
  BAGNOLD_FORCE_INLINE PairImage<D> image(const Vec<D>& separation) const {
    double c[D];
    for (int d = 0; d < D; ++d) c[d] = separation[d];
    PairImage<D> out;
    if (periodic_[1]) {
      const double ny = round_half_away(c[1] * inv_L_[1]);
      if (ny != 0.0) {
        c[1] -= ny * L_[1];
        if (sheared()) {
          c[0] -= ny * offset_;
          out.dvx = ny * image_speed();
        }
      }
    }
    double r2 = 0.0;
    for (int d = 0; d < D; ++d) {
      if (d != 1 && periodic_[d]) c[d] -= round_half_away(c[d] * inv_L_[d]) * L_[d];
      out.dr[d] = c[d];
      r2 += c[d] * c[d];
    }
    out.r2 = r2;
    return out;
  }

  /// The nearest image of j seen from i, for two particles inside the box. The y image and the
  /// z image follow from two comparisons each, without rounding; x still rounds, because the
  /// Lees-Edwards shift can take dr_x to (-2 L_x, 2 L_x). The comparisons are written as
  /// `cond ? 1.0 : 0.0`, which GCC turns into a compare mask and an AND: about 5 instructions
  /// per pair and dimension against 10 for a bool converted to double (callgrind of the contact
  /// loop); a rounding chain with a branch on the sign of dx was its top stall (perf).
  BAGNOLD_FORCE_INLINE PairShift<D> nearest_shift(const Vec<D>& xi, const Vec<D>& xj) const {
    PairShift<D> s;
    double c0 = xi[0] - xj[0];
    if (periodic_[1]) {
      const double c1 = xi[1] - xj[1];
      const double ny = (c1 > half_L_[1] ? 1.0 : 0.0) - (c1 < -half_L_[1] ? 1.0 : 0.0);
      s.n[1] = static_cast<std::int8_t>(ny);
      c0 -= ny * offset_;
    }
    if (periodic_[0]) s.n[0] = static_cast<std::int8_t>(round_half_away(c0 * inv_L_[0]));
    for (int d = 2; d < D; ++d) {
      if (!periodic_[d]) continue;
      const double c = xi[d] - xj[d];
      s.n[d] = static_cast<std::int8_t>((c > half_L_[d] ? 1.0 : 0.0) - (c < -half_L_[d] ? 1.0 : 0.0));
    }
    return s;
  }

  /// The separation to the image of j named by `s` (see PairShift), and its velocity shift.
  /// For two particles inside the box, image_shifted(xi, xj, nearest_shift(xi, xj)) is their
  /// nearest image (what the list stores per pair), one arithmetic for every caller, so a
  /// stored shift gives bit-identical forces. No test of periodicity: an open dimension has n = 0, and subtracting
  /// 0 * L changes nothing (not even the sign of a zero).
  BAGNOLD_FORCE_INLINE PairImage<D> image_shifted(const Vec<D>& xi, const Vec<D>& xj, const PairShift<D>& s) const {
    double c[D];
    for (int d = 0; d < D; ++d) c[d] = xi[d] - xj[d];
    PairImage<D> out;
    double n[D];  // exact: small integers
    for (int d = 0; d < D; ++d) n[d] = s.n[d];
    c[1] -= n[1] * L_[1];
    c[0] -= n[1] * offset_;
    out.dvx = n[1] * image_speed();
    c[0] -= n[0] * L_[0];
    for (int d = 2; d < D; ++d) c[d] -= n[d] * L_[d];
    double r2 = 0.0;
    for (int d = 0; d < D; ++d) {
      out.dr[d] = c[d];
      r2 += c[d] * c[d];
    }
    out.r2 = r2;
    return out;
  }

  /// Bring a particle back into the box; returns the number of y crossings (signed) it made.
  int wrap(Vec<D>& x, Vec<D>& v) const {
    int crossings = 0;
    if (periodic_[1]) {
      // A particle of a blown-up run can be so far out that adding L_y no longer changes y: the
      // loops below would never end. Leave such a particle (and a non-finite one) where it is;
      // the run's health check stops the run on it (run/health_check.hpp).
      const double periods = std::abs(x[1] - lo_[1]) * inv_L_[1];
      if (!(periods < 64.0)) return 0;
      const double hi = lo_[1] + L_[1];
      while (x[1] >= hi) {
        x[1] -= L_[1];
        if (sheared()) { x[0] -= offset_; v[0] -= image_speed(); }
        ++crossings;
      }
      while (x[1] < lo_[1]) {
        x[1] += L_[1];
        if (sheared()) { x[0] += offset_; v[0] += image_speed(); }
        --crossings;
      }
    }
    for (int d = 0; d < D; ++d) {
      if (d == 1 || !periodic_[d]) continue;
      const double s = std::floor((x[d] - lo_[d]) / L_[d]);
      x[d] -= s * L_[d];
      // floor can leave x == lo + L after rounding; keep the half-open interval.
      if (x[d] >= lo_[d] + L_[d]) x[d] -= L_[d];
    }
    return crossings;
  }

  /// Streaming (mean) velocity at position x: gamma_dot (y - y_centre) in x.
  Vec<D> streaming_velocity(const Vec<D>& x) const {
    Vec<D> u = Vec<D>::Zero();
    u[0] = streaming_speed(x[1]);
    return u;
  }
  /// Its x component, gamma_dot (y - y_centre).
  double streaming_speed(double y) const { return gamma_dot_ * (y - (lo_[1] + 0.5 * L_[1])); }

 private:
  Vec<D> lo_ = Vec<D>::Zero();
  Vec<D> L_ = Vec<D>::Ones();
  Vec<D> inv_L_ = Vec<D>::Ones();
  Vec<D> half_L_ = Vec<D>::Constant(0.5);
  Vec<D> hi_ = Vec<D>::Ones();  ///< lo + L
  std::array<bool, D> periodic_{};
  double gamma_dot_ = 0.0;
  double offset_ = 0.0;
  double offset_unwrapped_ = 0.0;
};

}  // namespace bagnold
