#pragma once
// Tangential spring with a Coulomb limit (Cundall & Strack 1979, Geotechnique 29, 47; the
// tangential part of Walton's model, REFERENCES.md sec. 3), in two stiffness flavours:
//   TangentialSpring         constant kt           (for the linear and Walton-Braun normal laws)
//   MindlinTangentialSpring  kt = 8 G* sqrt(R* delta)  (Mindlin 1949 no-slip stiffness, for
//                            HertzNormal; G* from effective_shear_modulus in material.hpp)
//
// Per-contact history: xi, the elastic tangential displacement of i relative to j [length].
// The force on i is ft = -kt xi - gamma_t vt (j receives -ft); both lie in the tangent plane.
// One call, with n, vt and dt from ContactKinematics and fn from the normal law:
//  (e) if fn <= 0 (a dashpot pulling, or a latched Walton-Braun spring): no normal load, no
//      friction: ft = 0 and xi is reset to 0 (the stored elastic displacement is released).
//  (a) rotate: xi may lie in last step's tangent plane. Project out the normal component,
//      xi -= (xi . n) n, then rescale to the previous length |xi| (Luding 2008, Granular Matter
//      10, 235, eq. 17; LAMMPS pair granular `linear_history`, rotate_rescale_vec), so a rigid
//      rotation of the contact neither stores nor releases spring energy. If the projection is
//      exactly 0 (xi was parallel to n) xi stays 0.
//  (b) increment: xi += vt dt (vt already has no normal part).
//  (c) trial force ft = -kt xi - gamma_t vt. If |ft| > mu fn, slide: ft := mu fn ft/|ft| and
//      xi := -(ft + gamma_t vt)/kt, so the stored spring is exactly consistent with the truncated
//      force (the next step starts from the sliding state, not from an overstretched spring).
//  (d) damping: gamma_t = 2 zeta_t sqrt(kt m*) (constant kt), gamma_t = 2 sqrt(5/6) zeta_t
//      sqrt(kt m*) (Mindlin, the EDEM form). zeta_t is a damping ratio; the default is 0: Walton's
//      model dissipates tangentially only by sliding. damping_ratio_for_restitution(e) gives the
//      zeta of the normal law (EDEM uses the normal e for both directions).
// Convention for kt = (2/7) kn (from_normal_stiffness): equal normal and tangential oscillation
// periods for solid spheres, whose tangential reduced mass is (2/7) m* (Silbert et al. 2001,
// PRE 64, 051302, as in LAMMPS bench/in.chute). For disks the equivalent ratio is 1/3.
//
// The history is stored with 3 components for every D (the 2-D z component stays 0), so that
// History is one type per law, as the interface in kinematics.hpp asks; in 2-D it costs one
// double per contact.
//
// Walls (wall_forces.hpp): a sphere-wall contact uses the wall's own mu ([[wall]] `friction`) and
// stiffness: kt = ratio x the wall's k (TangentialSpring), or G* from the sphere's and the
// wall's materials (MindlinTangentialSpring, as for HertzNormal); each key not given is the
// particles' [contact] value (src/run/laws_from_scene.hpp). The lever arm is r_i (wall_forces.hpp).
//
// Units: kt force/length, G* force/area, gamma_t force*time/length, xi length. Sign
// conventions: kinematics.hpp.
#include <cmath>
#include <stdexcept>
#include <string>

#include "bagnold/contact/kinematics.hpp"
#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/material.hpp"

namespace bagnold {

struct TangentialHistory {
  Vec<3> xi = Vec<3>::Zero();  ///< elastic tangential displacement; first D components used
  // checkpoint serialisation (Simulation::checkpoint)
  static constexpr std::size_t kDoubles = 3;
  void save(double* out) const { out[0] = xi[0]; out[1] = xi[1]; out[2] = xi[2]; }
  void load(const double* in) { xi = Vec<3>(in[0], in[1], in[2]); }
  bool operator==(const TangentialHistory& o) const { return xi == o.xi; }
};

namespace detail {
inline void require_nonnegative(const char* key, double value) {
  if (!(value >= 0.0 && std::isfinite(value)))
    throw std::invalid_argument(std::string(key) + " = " + std::to_string(value) +
                                ": must be finite and >= 0");
}

/// The checks shared by the Mindlin-type laws (G* from materials, Coulomb mu, damping ratio).
inline void validate_mindlin(double g_star, double mu, double damping_ratio) {
  if (!(g_star > 0.0 && std::isfinite(g_star)))
    throw std::invalid_argument("g_star = " + std::to_string(g_star) + ": must be finite and > 0");
  require_nonnegative("mu", mu);
  require_nonnegative("damping_ratio", damping_ratio);
}

/// Mindlin's no-slip tangential stiffness 8 G* a, contact radius a = sqrt(R* delta).
inline double mindlin_no_slip_stiffness(double g_star, double r_eff, double overlap) {
  return overlap > 0.0 ? 8.0 * g_star * std::sqrt(r_eff * overlap) : 0.0;
}

/// Steps (e), (a), (b), (c) of the header comment, for a given kt > 0 and gamma_t >= 0.
template <int D>
Vec<D> coulomb_spring_force(const ContactKinematics<D>& c, double fn, double mu, double kt,
                            double gamma_t, TangentialHistory& h) {
  auto xi = h.xi.template head<D>();
  if (!(fn > 0.0) || !(kt > 0.0)) {
    h.xi.setZero();
    return Vec<D>::Zero();
  }
  // Squared norms, so the common cases (fresh contact, sticking) take at most one square root.
  const double length2 = xi.squaredNorm();
  xi -= xi.dot(c.n) * c.n;
  const double projected2 = xi.squaredNorm();
  if (projected2 > 0.0) xi *= std::sqrt(length2 / projected2);

  xi += c.vt * c.dt;

  Vec<D> ft = -kt * xi - gamma_t * c.vt;
  const double limit = mu * fn;
  const double magnitude2 = ft.squaredNorm();
  if (magnitude2 > limit * limit) {
    ft *= limit / std::sqrt(magnitude2);
    xi = -(ft + gamma_t * c.vt) / kt;
  }
  return ft;
}
}  // namespace detail

/// zeta = -ln e / sqrt(pi^2 + ln^2 e): the damping ratio that gives a linear spring restitution e.
inline double damping_ratio_for_restitution(double e) {
  return LinearSpringDashpot::damping_ratio(e);
}

/// Constant tangential stiffness kt.
struct TangentialSpring {
  static constexpr bool kHasTorque = true;
  using History = TangentialHistory;

  double kt = 0.0;             ///< tangential stiffness [force/length]
  double mu = 0.0;             ///< Coulomb friction coefficient
  double damping_ratio = 0.0;  ///< zeta_t; gamma_t = 2 zeta_t sqrt(kt m*)

  /// kt = ratio * kn; the default ratio 2/7 (see header comment).
  static TangentialSpring from_normal_stiffness(double kn, double mu, double ratio = 2.0 / 7.0,
                                                double damping_ratio = 0.0) {
    TangentialSpring law{ratio * kn, mu, damping_ratio};
    law.validate();
    return law;
  }

  void validate() const {
    if (!(kt > 0.0 && std::isfinite(kt)))
      throw std::invalid_argument("kt = " + std::to_string(kt) + ": must be finite and > 0");
    detail::require_nonnegative("mu", mu);
    detail::require_nonnegative("damping_ratio", damping_ratio);
  }

  template <int D>
  Vec<D> force(const ContactKinematics<D>& c, double fn, History& h) const {
    const double gamma_t = damping_ratio > 0.0 ? 2.0 * damping_ratio * std::sqrt(kt * c.m_eff) : 0.0;
    return detail::coulomb_spring_force(c, fn, mu, kt, gamma_t, h);
  }
};

/// Mindlin no-slip stiffness kt = 8 G* sqrt(R* delta), growing with the contact radius.
struct MindlinTangentialSpring {
  static constexpr bool kHasTorque = true;
  using History = TangentialHistory;

  double g_star = 0.0;         ///< effective shear modulus G* [force/area]
  double mu = 0.0;             ///< Coulomb friction coefficient
  double damping_ratio = 0.0;  ///< zeta_t; gamma_t = 2 sqrt(5/6) zeta_t sqrt(kt m*)

  /// G* from the two materials' (E, nu); pass ElasticMaterial::rigid() for a wall.
  static MindlinTangentialSpring from_materials(const ElasticMaterial& a, const ElasticMaterial& b,
                                                double mu, double damping_ratio = 0.0) {
    MindlinTangentialSpring law{effective_shear_modulus(a, b), mu, damping_ratio};
    law.validate();
    return law;
  }

  void validate() const { detail::validate_mindlin(g_star, mu, damping_ratio); }

  double stiffness(double r_eff, double overlap) const {
    return detail::mindlin_no_slip_stiffness(g_star, r_eff, overlap);
  }

  template <int D>
  Vec<D> force(const ContactKinematics<D>& c, double fn, History& h) const {
    const double kt = stiffness(c.r_eff, c.overlap);
    const double gamma_t = 2.0 * std::sqrt(5.0 / 6.0) * damping_ratio * std::sqrt(kt * c.m_eff);
    return detail::coulomb_spring_force(c, fn, mu, kt, gamma_t, h);
  }
};

}  // namespace bagnold
