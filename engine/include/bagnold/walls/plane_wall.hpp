#pragma once
// Plane wall: an infinite, rigid half-space boundary (a chute base, a glass side wall, a shear
// plate).
//
// `normal` is the unit normal pointing into the region where particles live; a sphere of radius
// r at x touches the wall when h = (x - point) . normal < r, with overlap r - h. The plane moves
// with `velocity` (a sliding plate) but does not rotate. It is never imaged: give it a normal
// along an open (non-periodic) axis of the box, as the scene parser's users do (base normal along
// y, side walls along z); a plane across a periodic axis would see particles wrap through it.
#include "bagnold/box.hpp"
#include "bagnold/force_inline.hpp"
#include "bagnold/vec.hpp"
#include "bagnold/walls/wall_contact.hpp"

namespace bagnold {

template <int D>
struct PlaneWall {
  Vec<D> point = Vec<D>::Zero();     ///< a point of the plane; also the torque's reference point
  Vec<D> normal = Vec<D>::UnitY();   ///< unit, into the particles' side
  Vec<D> velocity = Vec<D>::Zero();  ///< of the whole plane

  const Vec<D>& reference_point() const { return point; }
  double max_speed() const { return velocity.norm(); }
};

template <int D>
BAGNOLD_FORCE_INLINE bool touch(const PlaneWall<D>& w, const Vec<D>& x, double r, const Box<D>& /*box*/,
                                WallContact<D>& c) {
  const double gap = (x - w.point).dot(w.normal);
  if (gap >= r) return false;
  c.overlap = r - gap;
  c.n = w.normal;
  c.point = x - gap * w.normal;
  c.lever = c.point - w.point;
  c.velocity = w.velocity;
  return true;
}

}  // namespace bagnold
