#pragma once
// What a contact law is told about one contact, and what every law provides.
//
// The pair loop (contact_forces.hpp) computes this once per touching pair, the wall pass
// (wall_forces.hpp) once per particle-wall contact, and passes it to the normal law, then the
// tangential law. Laws are small value types
// with no knowledge of boxes, neighbour lists or particle storage (HOOMD's "evaluator" idea).
//
// Sign conventions, shared by all laws:
//   n            unit normal pointing from j (or the wall) to i; the force on i is
//                F = fn * n + ft, and j receives -F.
//   overlap      delta = r_i + r_j - |x_i - x_j| > 0 while touching.
//   overlap_rate d(delta)/dt = -(v_i - v_j) . n, positive while approaching.
//   vt           tangential velocity of i's surface relative to j's at the contact point:
//                (v_i - v_j + w_i x (-a_i n) - w_j x (a_j n)) minus its normal part, with the
//                lever arms a = r - delta/2 for a pair (contact point mid-overlap, so that
//                a_i + a_j = |x_i - x_j|) and a = r_i for a wall (wall_forces.hpp).
//   fn           returned by the normal law; positive = repulsive. Whether a law may return
//                fn < 0 (a dashpot pulling at the end of a contact) is each law's documented
//                choice (see `limit_damping` in the laws).
//
// A law provides:
//   struct History;                 per-contact state, value-initialised when a contact opens and
//                                   dropped when it closes (an empty struct costs nothing)
//   double force(const ContactKinematics<D>&, History&) const;        (normal laws)
//   Vec<D> force(const ContactKinematics<D>&, double fn, History&) const;  (tangential laws)
//   double contact_time(double m_eff, double r_eff, double v_impact) const;  (normal laws: the
//                                   duration of a head-on collision, used to choose dt)
//   static constexpr bool kHasTorque;  (tangential laws: false lets the engine drop rotation)
#include <limits>

#include "bagnold/vec.hpp"

namespace bagnold {

template <int D>
struct ContactKinematics {
  Vec<D> n;             ///< unit normal, from j to i
  double overlap;       ///< delta > 0
  double overlap_rate;  ///< d(delta)/dt, > 0 approaching
  Vec<D> vt;            ///< tangential relative velocity at the contact point (i relative to j)
  double m_eff;         ///< reduced mass m_i m_j/(m_i+m_j); m_i for a wall or fixed partner
  double r_eff;         ///< reduced radius r_i r_j/(r_i+r_j); r_i for a wall
  double dt;            ///< time step (tangential springs integrate vt over it)
};

/// Reduced value a b/(a+b); an infinite (or fixed) partner is passed as b = +inf and gives a.
inline double reduced(double a, double b) {
  if (b == std::numeric_limits<double>::infinity()) return a;
  return a * b / (a + b);
}

}  // namespace bagnold
