#pragma once
// Hertz normal law with the viscoelastic damping of the "Hertz-Mindlin (no slip)" model.
// (Its tangential partner, the Mindlin spring, is MindlinTangentialSpring, tangential_spring.hpp.)
//
//   fn = (4/3) E* sqrt(R*) delta^(3/2)  +  2 sqrt(5/6) zeta sqrt(S_n m*) d(delta)/dt
//   S_n = 2 E* sqrt(R* delta)                 (tangent stiffness d(fn_elastic)/d(delta))
//   zeta = -ln e / sqrt(ln^2 e + pi^2)        (the same zeta as LinearSpringDashpot; EDEM writes
//                                              beta = -zeta and F_d = -2 sqrt(5/6) beta ...)
// The damping form (coefficient growing as delta^(1/4)) is Tsuji, Tanaka & Ishida (1992), Powder
// Technol. 71, 239, doi:10.1016/0032-5910(92)88030-L; the sqrt(5/6) beta parameterisation is the
// one of the EDEM theory reference guide (Hertz-Mindlin no slip), also used by YADE
// (HertzMindlin.cpp, citing Tsuji 1992) and LIGGGHTS `model hertz`.
// Because the coefficient scales as delta^(1/4), the rebound ratio is independent of impact speed
// (a scaling argument: delta ~ v^(4/5), t ~ v^(-1/5)); but zeta(e) is the linear-spring relation
// reused, so the rebound ratio is close to, not exactly, the input e: measured (head-on ODE,
// tests/cpp/test_contact_laws.cpp) 0.20046, 0.40074, 0.60066, 0.80044, 0.90016 for
// e = 0.2, 0.4, 0.6, 0.8, 0.9, i.e. within 0.2 %; with limit_damping = true it is higher.
//
// limit_damping: the same choice as LinearSpringDashpot. false (default) lets the dashpot pull at
// the end of a contact (the classic model; e as above); true clamps fn >= 0.
//
// Elastic peak overlap, peak force and contact time of a head-on impact at relative speed v
// (REFERENCES.md sec. 3; the constant is 2 (15/16)^(2/5) (2/5) B(2/5, 1/2) = 2.8683):
//   delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5),  F_max = (4/3) E* sqrt(R*) delta_max^(3/2),
//   t_c = 2.8683 (m*^2 / (R* E*^2 v))^(1/5).
// contact_time() returns this undamped value for any e (damping shortens the force duration a
// little; used to choose dt, the elastic value is the conservative one).
//
// Walls (wall_forces.hpp): a sphere-wall contact has R* = r_i, m* = m_i and E* from the sphere's
// (E, nu) and the wall's own ([[wall]] `youngs_modulus`, `poisson_ratio`, each defaulting to the
// particles' value, so a wall that gives neither is made of the sphere's material, E* = E / (2 (1 -
// nu^2)); `rigid = true` is ElasticMaterial::rigid(), E* = E / (1 - nu^2)), and the wall's own e
// (`restitution`). src/run/laws_from_scene.hpp.
//
// Units: E* force/area, R* length, m* mass; fn force. Sign conventions: kinematics.hpp.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "bagnold/contact/kinematics.hpp"
#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/material.hpp"

namespace bagnold {

struct HertzNormal {
  double e_star = 0.0;         ///< effective Young's modulus E* [force/area]
  double e = 1.0;              ///< normal restitution parameter, 0 < e <= 1
  bool limit_damping = false;  ///< clamp fn >= 0

  struct History {};

  /// E* from the two materials' (E, nu); pass ElasticMaterial::rigid() for a wall.
  static HertzNormal from_materials(const ElasticMaterial& a, const ElasticMaterial& b,
                                    double restitution = 1.0, bool limit_damping = false) {
    HertzNormal law{effective_youngs_modulus(a, b), restitution, limit_damping};
    law.validate();
    return law;
  }

  void validate() const {
    if (!(e_star > 0.0 && std::isfinite(e_star)))
      throw std::invalid_argument("e_star = " + std::to_string(e_star) +
                                  ": must be finite and > 0");
    if (!(e > 0.0 && e <= 1.0))
      throw std::invalid_argument("e = " + std::to_string(e) + ": must be in (0, 1]");
  }

  template <int D>
  double force(const ContactKinematics<D>& c, History&) const {
    const double delta = std::max(c.overlap, 0.0);
    const double a = std::sqrt(c.r_eff * delta);  // contact radius
    const double elastic = (4.0 / 3.0) * e_star * a * delta;
    const double s_n = 2.0 * e_star * a;
    const double damping = 2.0 * std::sqrt(5.0 / 6.0) * LinearSpringDashpot::damping_ratio(e) *
                           std::sqrt(s_n * c.m_eff);
    const double fn = elastic + damping * c.overlap_rate;
    return (limit_damping && fn < 0.0) ? 0.0 : fn;
  }

  double max_overlap(double m_eff, double r_eff, double v_impact) const {
    return std::pow(15.0 * m_eff * v_impact * v_impact / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
  }

  double max_force(double m_eff, double r_eff, double v_impact) const {
    return (4.0 / 3.0) * e_star * std::sqrt(r_eff) *
           std::pow(max_overlap(m_eff, r_eff, v_impact), 1.5);
  }

  /// 2 (15/16)^(2/5) int_0^1 dx / sqrt(1 - x^(5/2)) = 2.86827 (the 2.8683 of REFERENCES.md).
  static double contact_time_constant() {
    const double integral =
        0.4 * std::tgamma(0.4) * std::sqrt(std::numbers::pi) / std::tgamma(0.9);
    return 2.0 * std::pow(15.0 / 16.0, 0.4) * integral;
  }

  /// Undamped (elastic) Hertz contact time, for any e.
  double contact_time(double m_eff, double r_eff, double v_impact) const {
    return contact_time_constant() *
           std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v_impact), 0.2);
  }
};

}  // namespace bagnold
