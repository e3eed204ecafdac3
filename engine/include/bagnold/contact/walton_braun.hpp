#pragma once
// Walton-Braun partially latching spring: the normal law of Walton's own simulations.
//
//   loading   (delta >= delta_max):  fn = K1 delta,            delta_max := delta
//   unloading (delta <  delta_max):  fn = K2 (delta - delta0),  delta0 = delta_max (1 - K1/K2)
//   fn = max(0, ...): the spring "latches" at delta0 and never pulls.
//
// Written as one expression, fn = max(0, K2 delta - (K2 - K1) delta_max) after updating
// delta_max; for delta < delta_max the unloading line lies below the loading line and meets it at
// delta_max, so reloading before separation climbs the unloading line (elastically, no further
// loss) up to the loading line and then continues on K1. The law never reads overlap_rate: the
// hysteresis is a function of (delta, delta_max) only, so it does not care how a time step falls.
//
// Restitution [DERIVED, REFERENCES.md sec. 3]: loading stores K1 delta_max^2 / 2; unloading from
// delta_max to delta0 returns K2 (delta_max - delta0)^2 / 2 = K1^2 delta_max^2 / (2 K2), so
//   e^2 = K1 / K2,   e = sqrt(K1 / K2),  independent of impact speed and reduced mass.
// Contact time [DERIVED]: loading is a quarter period of omega1 = sqrt(K1/m*), unloading (from rest
// at delta_max to fn = 0 at delta0) a quarter period of omega2 = sqrt(K2/m*):
//   t_c = (pi/2) (sqrt(m*/K1) + sqrt(m*/K2)) = (pi/2) sqrt(m*/K1) (1 + e).
// This is the duration of non-zero force, which is what dt must resolve; the bodies still overlap
// geometrically for delta0 / (e v) afterwards, without force.
//
// Variable unloading stiffness (Walton & Braun 1986, J. Rheol. 30, 949, doi:10.1122/1.549893;
// the form as implemented in DEMLab's ContactForceN_ElastoPlasticLinear):
//   K2 = K1 + S F_max,   F_max = K1 delta_max,   so K2 = K1 (1 + S delta_max).
// S [1/length] is the growth of the unloading stiffness per unit peak force, in units of K1;
// 1/S is the peak overlap at which K2 = 2 K1 (e = 1/sqrt 2). Loading is unaffected by K2, so a
// head-on impact at speed v reaches F_max = v sqrt(m* K1) and
//   e(v) = [1 + S v sqrt(m*/K1)]^(-1/2),
// which falls as impact speed rises and tends to 1 as v -> 0 (no inelastic collapse).
//
// Walls (wall_forces.hpp): a sphere-wall contact is this law with m* = m_i and the wall's own K1
// and e ([[wall]] `stiffness`, `restitution`, each defaulting to [contact]; laws_from_scene.hpp).
// With a reference speed, a wall's e is, like the particles', the e of the reference pair (m* =
// m_ref, half a reference sphere) at that speed; the sphere-wall impact at that speed, with m* =
// m_i, rebounds a little lower (e(v) above).
//
// Units: stiffnesses force/length, overlaps length, S 1/length. Sign conventions: kinematics.hpp.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "bagnold/contact/kinematics.hpp"

namespace bagnold {

namespace detail {
/// fn on the partially latching spring, given the already-updated maximum overlap.
inline double walton_braun_force(double k1, double k2, double delta, double delta_max) {
  return std::max(0.0, k2 * delta - (k2 - k1) * delta_max);
}

inline double walton_braun_contact_time(double k1, double k2, double m_eff) {
  return 0.5 * std::numbers::pi * (std::sqrt(m_eff / k1) + std::sqrt(m_eff / k2));
}

inline void require_positive(const char* key, double value) {
  if (!(value > 0.0 && std::isfinite(value)))
    throw std::invalid_argument(std::string(key) + " = " + std::to_string(value) +
                                ": must be finite and > 0");
}

inline void require_restitution(const char* key, double e) {
  if (!(e > 0.0 && e <= 1.0))
    throw std::invalid_argument(std::string(key) + " = " + std::to_string(e) +
                                ": must be in (0, 1]");
}
}  // namespace detail

/// Constant restitution: K1 and K2 fixed.
struct WaltonBraun {
  double k1 = 0.0;  ///< loading stiffness [force/length]
  double k2 = 0.0;  ///< unloading stiffness [force/length], k2 >= k1

  struct History {
    double delta_max = 0.0;  ///< largest overlap reached in this contact
    // checkpoint serialisation (Simulation::checkpoint)
    static constexpr std::size_t kDoubles = 1;
    void save(double* out) const { out[0] = delta_max; }
    void load(const double* in) { delta_max = in[0]; }
    bool operator==(const History&) const = default;
  };

  /// K2 = K1 / e^2.
  static WaltonBraun from_restitution(double k1, double e) {
    detail::require_positive("k1", k1);
    detail::require_restitution("e", e);
    return {k1, k1 / (e * e)};
  }

  double restitution() const { return std::sqrt(k1 / k2); }

  void validate() const {
    detail::require_positive("k1", k1);
    detail::require_positive("k2", k2);
    if (k2 < k1)
      throw std::invalid_argument("k2 = " + std::to_string(k2) + ": must be >= k1 = " +
                                  std::to_string(k1) + " (e = sqrt(k1/k2) <= 1)");
  }

  template <int D>
  double force(const ContactKinematics<D>& c, History& h) const {
    h.delta_max = std::max(h.delta_max, c.overlap);
    return detail::walton_braun_force(k1, k2, c.overlap, h.delta_max);
  }

  double contact_time(double m_eff, double /*r_eff*/, double /*v_impact*/) const {
    return detail::walton_braun_contact_time(k1, k2, m_eff);
  }
};

/// Restitution falling with impact speed: K2 = K1 + S F_max.
struct WaltonBraunVariable {
  double k1 = 0.0;  ///< loading stiffness [force/length]
  double s = 0.0;   ///< S [1/length]: unloading-stiffness growth per unit peak force, per K1

  struct History {
    double delta_max = 0.0;  ///< largest overlap reached in this contact
    // checkpoint serialisation (Simulation::checkpoint)
    static constexpr std::size_t kDoubles = 1;
    void save(double* out) const { out[0] = delta_max; }
    void load(const double* in) { delta_max = in[0]; }
    bool operator==(const History&) const = default;
  };

  /// S chosen so that a head-on impact of reduced mass m_ref at speed v_ref rebounds with e_ref.
  static WaltonBraunVariable from_reference(double k1, double e_ref, double m_ref, double v_ref) {
    detail::require_positive("k1", k1);
    detail::require_restitution("e_ref", e_ref);
    detail::require_positive("m_ref", m_ref);
    detail::require_positive("v_ref", v_ref);
    const double f_max = v_ref * std::sqrt(m_ref * k1);
    return {k1, k1 * (1.0 / (e_ref * e_ref) - 1.0) / f_max};
  }

  double unloading_stiffness(double delta_max) const { return k1 + s * (k1 * delta_max); }

  /// Restitution of a head-on impact at speed v_impact (derived above).
  double restitution(double m_eff, double v_impact) const {
    return 1.0 / std::sqrt(1.0 + s * v_impact * std::sqrt(m_eff / k1));
  }

  void validate() const {
    detail::require_positive("k1", k1);
    if (!(s >= 0.0 && std::isfinite(s)))
      throw std::invalid_argument("s = " + std::to_string(s) + ": must be finite and >= 0");
  }

  template <int D>
  double force(const ContactKinematics<D>& c, History& h) const {
    h.delta_max = std::max(h.delta_max, c.overlap);
    return detail::walton_braun_force(k1, unloading_stiffness(h.delta_max), c.overlap,
                                      h.delta_max);
  }

  /// Force duration of a head-on impact at v_impact (K2 from that impact's F_max).
  double contact_time(double m_eff, double /*r_eff*/, double v_impact) const {
    const double delta_max = v_impact * std::sqrt(m_eff / k1);
    return detail::walton_braun_contact_time(k1, unloading_stiffness(delta_max), m_eff);
  }
};

}  // namespace bagnold
