#pragma once
// The coarse-graining kernel of depth profiles: a Gaussian in one coordinate (y, normal to a
// chute's base), truncated at a cutoff and renormalised so that it integrates to exactly 1.
//
//   phi(u) = exp(-u^2 / (2 w^2)) / Z   for |u| < c,   0 beyond,   Z = sqrt(2 pi) w erf(c / (sqrt 2 w))
//
// w is the width (units of length; Weinhart et al. 2012 use w = 0.2 d) and c the cutoff (3w-5w).
// Because phi integrates to 1, every field built from it conserves what it spreads: the
// integral over y of a density profile is the total over the particles, per unit base area
// (Goldhirsch 2010, Granular Matter 12, 239; Weinhart, Thornton, Luding & Bokhove 2012, Granular
// Matter 14, 289).
//
// A contact's stress is spread along the line between the two points it joins (two centres, or
// a centre and a wall's contact point): the kernel integrated along that segment,
//
//   segment(ya, yb, y) = int_0^1 phi(y - (ya + s (yb - ya))) ds
//                      = [Phi(y - ya) - Phi(y - yb)] / (yb - ya),
//
// with Phi the kernel's cumulative integral; it too integrates to 1 over y.
//
// Profiles are stored as averages over grid cells [y - dy/2, y + dy/2], not as point values: a
// cell average of phi is a difference of Phi, and of `segment` a second difference of
// Psi = int Phi, so the cells' sum times dy is the integral exactly (to rounding), whatever the
// grid spacing and despite the cutoff's small jump (exp(-c^2 / 2w^2) of the peak), which costs
// a point-sampled grid O(jump * dy) (2e-7 of the total at w = 0.2, c = 5w, dy = w/8).
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bagnold {

class GaussianKernel1D {
 public:
  GaussianKernel1D(double width, double cutoff) : w_(width), c_(cutoff) {
    if (!(width > 0.0) || !std::isfinite(width)) throw std::invalid_argument("kernel width must be positive");
    if (!(cutoff >= width) || !std::isfinite(cutoff)) throw std::invalid_argument("kernel cutoff must be >= its width");
    const double erf_c = std::erf(c_ / (std::sqrt(2.0) * w_));
    norm_ = 1.0 / (std::sqrt(2.0 * std::acos(-1.0)) * w_ * erf_c);
    half_over_erf_c_ = 0.5 / erf_c;
  }

  double width() const { return w_; }
  double cutoff() const { return c_; }

  /// phi(u): the weight at distance u from a point.
  double weight(double u) const {
    if (std::abs(u) >= c_) return 0.0;
    return norm_ * std::exp(-0.5 * u * u / (w_ * w_));
  }

  /// Phi(u) = int_{-inf}^{u} phi: 0 below -c, 1 above c.
  double cumulative(double u) const {
    const double t = std::clamp(u, -c_, c_);
    return 0.5 + half_over_erf_c_ * std::erf(t / (std::sqrt(2.0) * w_));
  }

  /// Psi(u) = int_{-c}^{u} Phi: 0 below -c, u - c + Psi(c) above c.
  double cumulative2(double u) const {
    const double s = std::sqrt(2.0) * w_;
    const auto g = [&](double t) { return t * std::erf(t / s) + s / std::sqrt(std::acos(-1.0)) * std::exp(-t * t / (s * s)); };
    if (u <= -c_) return 0.0;
    const double t = std::min(u, c_);
    const double inside = 0.5 * (t + c_) + half_over_erf_c_ * (g(t) - g(-c_));
    return u > c_ ? inside + (u - c_) : inside;
  }

  /// phi(y - y_i) averaged over the cell [y_lo, y_hi].
  double cell_weight(double y_lo, double y_hi, double y_i) const {
    return (cumulative(y_hi - y_i) - cumulative(y_lo - y_i)) / (y_hi - y_lo);
  }

  /// segment(ya, yb, y) averaged over y in the cell [y_lo, y_hi].
  double cell_segment(double y_lo, double y_hi, double ya, double yb) const {
    const double span = yb - ya;
    // below this the second difference loses digits; the midpoint's cell weight is then exact to
    // O((span/w)^2 / 24) ~ 4e-10
    if (std::abs(span) < 1e-4 * w_) return cell_weight(y_lo, y_hi, 0.5 * (ya + yb));
    const double da = cumulative2(y_hi - ya) - cumulative2(y_lo - ya);
    const double db = cumulative2(y_hi - yb) - cumulative2(y_lo - yb);
    return (da - db) / ((y_hi - y_lo) * span);
  }

  /// The kernel at y averaged along the segment from ya to yb (see the top comment).
  double segment(double ya, double yb, double y) const {
    const double span = yb - ya;
    // Below this the difference quotient loses digits to cancellation; the midpoint value is
    // then exact to O((span/w)^2), far below rounding.
    if (std::abs(span) < 1e-6 * w_) return weight(y - 0.5 * (ya + yb));
    return (cumulative(y - ya) - cumulative(y - yb)) / span;
  }

 private:
  double w_, c_;
  double norm_ = 0.0;
  double half_over_erf_c_ = 0.0;
};

}  // namespace bagnold
