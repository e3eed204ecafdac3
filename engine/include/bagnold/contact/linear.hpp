#pragma once
// Linear spring-dashpot normal law:  fn = k delta + c d(delta)/dt.
//
// Parameterised by the stiffness k and the restitution e; the damping is derived per pair from
// its reduced mass m*, so that every pair rebounds with exactly e (REFERENCES.md sec. 3):
//   zeta = -ln e / sqrt(pi^2 + ln^2 e),  c = 2 zeta sqrt(k m*),
//   t_c  = pi / (omega0 sqrt(1 - zeta^2)),  omega0 = sqrt(k / m*).
// e is exact only if the contact ends when delta returns to 0, which means the dashpot pulls
// (fn < 0) for a short time at the end; that is the classic model and LAMMPS gran/hooke's default.
// `limit_damping = true` clamps fn >= 0 instead (no attraction, e then slightly above input).
// Walls (wall_forces.hpp): a sphere-wall contact is this law with m* = m_i and the wall's own k
// and e ([[wall]] `stiffness`, `restitution`; each not given is the particles' [contact] value,
// src/run/laws_from_scene.hpp), so it rebounds from that wall with the wall's e.
#include <cmath>
#include <numbers>

#include "bagnold/contact/kinematics.hpp"

namespace bagnold {

class LinearSpringDashpot {
 public:
  struct History {};

  LinearSpringDashpot() = default;
  /// k: normal stiffness [force/length]; e: normal restitution, 0 < e <= 1; limit_damping: clamp
  /// fn >= 0. The damping ratio is derived here once, not per contact and step (a log and a
  /// square root: 2-3 % of a run's instructions when it was per contact).
  LinearSpringDashpot(double k, double e, bool limit_damping = false)
      : k_(k), e_(e), limit_damping_(limit_damping), two_zeta_(2.0 * damping_ratio(e)) {}

  double k() const { return k_; }
  double e() const { return e_; }
  bool limit_damping() const { return limit_damping_; }

  /// Damping ratio zeta for restitution e.
  static double damping_ratio(double e) {
    const double l = std::log(e);
    return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
  }

  template <int D>
  double force(const ContactKinematics<D>& c, History&) const {
    // c = 2 zeta sqrt(k m*), one square root of the product: sqrt(k) sqrt(m*) would break the
    // bit-exact power-of-2 scaling of d (k and m* both x8, and sqrt(8) is inexact), which
    // experiments/bagnold_scaling checks.
    const double damping = two_zeta_ * std::sqrt(k_ * c.m_eff);
    const double fn = k_ * c.overlap + damping * c.overlap_rate;
    return (limit_damping_ && fn < 0.0) ? 0.0 : fn;
  }

  double contact_time(double m_eff, double /*r_eff*/, double /*v_impact*/) const {
    const double z = damping_ratio(e_);
    return std::numbers::pi / (std::sqrt(k_ / m_eff) * std::sqrt(1.0 - z * z));
  }

 private:
  double k_ = 0.0;
  double e_ = 1.0;
  bool limit_damping_ = false;
  double two_zeta_ = 0.0;
};

}  // namespace bagnold
