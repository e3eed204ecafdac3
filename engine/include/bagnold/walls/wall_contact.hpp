#pragma once
// What a wall shape tells the wall pass (wall_forces.hpp) about one sphere touching it. The pass
// never knows the shape: every shape is a small value type in a file of its own (plane_wall.hpp,
// cylinder_wall.hpp) with one free function
//
//   bool touch(const Shape& w, const Vec<D>& x, double r, const Box<D>& box, WallContact<D>& c);
//
// which returns whether the sphere (centre x, radius r, x inside the box) touches the wall and,
// if it does, fills `c`; and two members: `reference_point()` (the point the wall's torque is
// taken about, in the scene's coordinates) and `max_speed()` (the fastest its surface moves, for
// the health check's energy floor). Periodicity goes through the Box alone (Box::image), as for
// particle pairs: a shape that can reach across a periodic face asks the box for the nearest image
// of itself; a shape that cannot (a plane whose normal lies along an open axis) ignores the box.
// The wall is rigid and infinitely massive; it may move (translate, and a cylinder spin) at a
// prescribed velocity, which the shape turns into the surface velocity at the contact.
//
// Conventions (the particle pair loop's, kinematics.hpp): n points from the wall into the
// particle, the force on the particle is fn n + ft, the wall receives its opposite.
#include "bagnold/vec.hpp"

namespace bagnold {

template <int D>
struct WallContact {
  double overlap;   ///< delta > 0: how far the sphere's surface reaches into the wall
  Vec<D> n;         ///< unit normal, from the wall into the particle
  Vec<D> point;     ///< contact point: the point of the wall's surface nearest the centre, x - (r - delta) n
  Vec<D> lever;     ///< point minus the wall's reference point (of the periodic image touched)
  Vec<D> velocity;  ///< the wall's surface velocity at `point`
};

}  // namespace bagnold
