#pragma once
// Two rigid spheres: when they touch, and the impulse of a smooth inelastic collision.
//
// Geometry is in the sliding-brick (Lees-Edwards) image frame of Box: for i and j inside the box
// at the same time t, with the box's offset at t, the pair's separation is dr = x_i - x_j' with
// j' the nearest image of j, and the relative velocity is dv = v_i - v_j - dvx x_hat, where dvx
// is the image's velocity relative to j (n_y gammadot L_y, Box::image_shifted). Between events
// both move on straight lines and the image frame slides at a constant speed, so dr(t + s) =
// dr + dv s exactly: the image named at t stays the one that touches, as long as the pair is
// closer than half a box side (the engine's cells guarantee that).
//
// Smooth spheres, constant normal restitution e (0 < e <= 1): with n = dr/|dr| and the normal
// relative speed g_n = dv . n < 0 (approaching), the impulse on i is
//   J = -(1 + e) m_eff g_n n,   m_eff = m_i m_j / (m_i + m_j),
// so v_i += J/m_i, v_j -= J/m_j: momentum is conserved, g_n' = -e g_n, the tangential relative
// velocity is unchanged, and the kinetic energy falls by (1 - e^2) m_eff g_n^2 / 2.
#include <cmath>

#include "bagnold/box.hpp"
#include "bagnold/event/event_calendar.hpp"
#include "bagnold/vec.hpp"

namespace bagnold::event {

template <int D>
struct ImagePair {
  Vec<D> dr;  ///< x_i - (nearest image of x_j)
  Vec<D> dv;  ///< v_i - (velocity of that image)
};

/// The pair seen through the nearest image, for positions inside the box at the time whose
/// offset `box` holds (the same arithmetic as the soft engine's listed pairs).
template <int D>
BAGNOLD_FORCE_INLINE ImagePair<D> image_pair(const Box<D>& box, const Vec<D>& xi, const Vec<D>& vi,
                                             const Vec<D>& xj, const Vec<D>& vj) {
  const PairImage<D> img = box.image_shifted(xi, xj, box.nearest_shift(xi, xj));
  ImagePair<D> out{img.dr, vi - vj};
  out.dv[0] -= img.dvx;
  return out;
}

/// Time s >= 0 from now until |dr + dv s| = sigma while approaching, or kNever. A pair that
/// already overlaps (by rounding, after a chain of collisions) and approaches collides now.
/// The root is taken as c / (-b + sqrt(disc)), which does not cancel for grazing pairs.
template <int D>
BAGNOLD_FORCE_INLINE double collision_time(const Vec<D>& dr, const Vec<D>& dv, double sigma) {
  const double b = dr.dot(dv);
  if (b >= 0.0) return kNever;  // separating or moving parallel
  const double c = dr.squaredNorm() - sigma * sigma;
  if (c <= 0.0) return 0.0;
  const double a = dv.squaredNorm();
  const double disc = b * b - a * c;
  if (disc <= 0.0) return kNever;  // passes by
  return c / (-b + std::sqrt(disc));
}

/// The impulse on i of a smooth collision with normal restitution e (zero if not approaching).
template <int D>
BAGNOLD_FORCE_INLINE Vec<D> smooth_impulse(const Vec<D>& dr, const Vec<D>& dv, double m_i, double m_j,
                                           double e) {
  const Vec<D> n = dr / dr.norm();
  const double gn = dv.dot(n);
  if (!(gn < 0.0)) return Vec<D>::Zero();
  const double m_eff = m_i * m_j / (m_i + m_j);
  return (-(1.0 + e) * m_eff * gn) * n;
}

}  // namespace bagnold::event
