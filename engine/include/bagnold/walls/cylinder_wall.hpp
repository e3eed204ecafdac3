#pragma once
// Cylinder wall: an infinite, rigid circular cylinder with its axis along z (the vorticity axis),
// for gravity flows through an array of horizontal cylinders. Particles live outside it. In 2-D
// it is a fixed circle in the x-y plane.
//
// A sphere of radius r at x touches the cylinder when its distance s from the axis, measured in
// the x-y plane, is below R + r; overlap R + r - s, normal from the axis out to the sphere. The
// separation from the axis goes through Box::image, so a cylinder near a periodic face acts across
// it (on the nearest image only: R + r_max must stay below half of each periodic side in x and y,
// checked by check_fits). The cylinder translates with `velocity` and spins at `spin` (rad/time,
// about +z); the surface velocity at the contact is velocity + spin z x (point - axis), plus the
// Lees-Edwards velocity of the image touched in a sheared box.
#include <cmath>
#include <stdexcept>

#include "bagnold/box.hpp"
#include "bagnold/force_inline.hpp"
#include "bagnold/vec.hpp"
#include "bagnold/walls/wall_contact.hpp"

namespace bagnold {

template <int D>
struct CylinderWall {
  Vec<D> centre = Vec<D>::Zero();    ///< a point of the axis (its z is ignored); torque reference
  double radius = 1.0;               ///< R
  Vec<D> velocity = Vec<D>::Zero();  ///< translation of the whole cylinder (z part: along its axis)
  double spin = 0.0;                 ///< angular velocity about +z

  const Vec<D>& reference_point() const { return centre; }
  double max_speed() const { return velocity.norm() + std::abs(spin) * radius; }

  /// The nearest image is the only one a sphere can touch while R + r_max < L/2 in x and y.
  void check_fits(const Box<D>& box, double r_max) const {
    for (int d = 0; d < 2; ++d) {
      if (box.periodic(d) && !(radius + r_max < 0.5 * box.length()[d])) {
        throw std::invalid_argument("cylinder wall: radius + largest particle radius must be below half the periodic box side");
      }
    }
  }
};

template <int D>
BAGNOLD_FORCE_INLINE bool touch(const CylinderWall<D>& w, const Vec<D>& x, double r, const Box<D>& box,
                                WallContact<D>& c) {
  static_assert(D >= 2);
  Vec<D> s = x - w.centre;
  if constexpr (D == 3) s[2] = 0.0;  // distance from the axis, not from a point
  const PairImage<D> img = box.image(s);
  const double reach = w.radius + r;
  if (img.r2 >= reach * reach) return false;
  const double dist = std::sqrt(img.r2);
  if (!(dist > 0.0)) return false;  // centre on the axis: no normal (only after a blow-up)
  c.n = img.dr * (1.0 / dist);
  c.overlap = reach - dist;
  c.point = x - (dist - w.radius) * c.n;
  c.lever = w.radius * c.n;  // from the axis of the image touched
  c.velocity = w.velocity;
  c.velocity[0] += img.dvx - w.spin * c.lever[1];
  c.velocity[1] += w.spin * c.lever[0];
  return true;
}

}  // namespace bagnold
