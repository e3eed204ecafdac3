#include "laws_from_scene.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <limits>
#include <numbers>

#include "bagnold/contact/material.hpp"
#include "bagnold/scene/strict_table.hpp"

namespace bagnold {

namespace {

double sphere_mass(double d, double rho) { return rho * std::numbers::pi / 6.0 * d * d * d; }

/// The parameters of one kind of contact: the particles' [contact] values, or a wall's with its
/// own values put in (laws_from_scene.hpp says the rule).
struct ContactParams {
  double stiffness, restitution, friction;
  ElasticMaterial partner;  ///< hertz: the other body's material (a sphere's, or the wall's)
};

ContactParams particle_params(const ContactSpec& k) {
  return {k.stiffness, k.restitution, k.friction, {k.youngs_modulus, k.poisson_ratio}};
}

ContactParams wall_params(const ContactSpec& k, const WallSpec& w) {
  ContactParams c = particle_params(k);
  c.stiffness = w.stiffness.value_or(c.stiffness);
  c.restitution = w.restitution.value_or(c.restitution);
  c.friction = w.friction.value_or(c.friction);
  c.partner = w.rigid ? ElasticMaterial::rigid()
                      : ElasticMaterial{w.youngs_modulus.value_or(k.youngs_modulus), w.poisson_ratio.value_or(k.poisson_ratio)};
  return c;
}

std::string material_text(const ElasticMaterial& m) {
  return m.youngs_modulus == std::numeric_limits<double>::infinity()
             ? std::string("rigid")
             : fmt::format("E={:g} nu={:g}", m.youngs_modulus, m.poisson_ratio);
}

// m_ref, v_ref: the reference pair of Walton-Braun's speed-dependent restitution (a wall's e is
// also that of this reference pair at that speed: its law is the particles' with its own e).
WallLaws build(const ContactSpec& k, const ContactParams& c, double m_ref, double v_ref) {
  WallLaws laws;
  const ElasticMaterial mat{k.youngs_modulus, k.poisson_ratio};
  if (k.normal == "linear") {
    laws.normal = LinearSpringDashpot{c.stiffness, c.restitution, k.limit_damping};
    laws.description = fmt::format("linear spring-dashpot k={:g} e={:g}{}", c.stiffness, c.restitution,
                                   k.limit_damping ? " (limit_damping)" : "");
  } else if (k.normal == "walton_braun") {
    if (k.wb_reference_speed > 0.0) {
      auto law = WaltonBraunVariable::from_reference(c.stiffness, c.restitution, m_ref, v_ref);
      law.validate();
      laws.normal = law;
      laws.description = fmt::format("Walton-Braun K1={:g}, K2=K1+S Fmax with S={:g} (e={:g} at impact speed {:g})",
                                     c.stiffness, law.s, c.restitution, v_ref);
    } else {
      auto law = WaltonBraun::from_restitution(c.stiffness, c.restitution);
      law.validate();
      laws.normal = law;
      laws.description = fmt::format("Walton-Braun K1={:g} K2={:g} (e={:g})", law.k1, law.k2, c.restitution);
    }
  } else {
    auto law = HertzNormal::from_materials(mat, c.partner, c.restitution, k.limit_damping);
    law.validate();
    laws.normal = law;
    laws.description = fmt::format("Hertz E={:g} nu={:g} e={:g}", k.youngs_modulus, k.poisson_ratio, c.restitution);
    if (c.partner.youngs_modulus != mat.youngs_modulus || c.partner.poisson_ratio != mat.poisson_ratio) {
      laws.description += fmt::format(" against {}", material_text(c.partner));
    }
  }

  if (k.tangential == "none") {
    laws.tangential = NoTangential{};
    laws.description += ", smooth";
  } else if (k.tangential == "mindlin_deresiewicz") {  // scene.cpp: only with normal = hertz
    auto t = MindlinDeresiewiczTangential::from_materials(mat, c.partner, c.friction);
    t.validate();
    laws.tangential = t;
    laws.description += fmt::format(", Mindlin-Deresiewicz micro-slip tangential mu={:g}", c.friction);
  } else if (k.normal == "hertz") {
    auto t = MindlinTangentialSpring::from_materials(mat, c.partner, c.friction);
    t.validate();
    laws.tangential = t;
    laws.description += fmt::format(", Mindlin tangential spring mu={:g}", c.friction);
  } else {
    auto t = TangentialSpring::from_normal_stiffness(c.stiffness, c.friction, k.tangential_stiffness_ratio);
    t.validate();
    laws.tangential = t;
    laws.description += fmt::format(", tangential spring kt/kn={:g} mu={:g}", k.tangential_stiffness_ratio, c.friction);
  }
  return laws;
}

}  // namespace

Laws make_laws(const SceneConfig& sc, double impact_speed) {
  const ContactSpec& k = sc.contact;
  Laws laws;
  laws.impact_speed = impact_speed;
  const double d_ref = sc.reference_diameter();
  const double m_ref = 0.5 * sphere_mass(d_ref, sc.reference_density());
  const double speed_unit = sc.sheared() ? sc.shear_rate * d_ref : 1.0;
  const double v_ref = k.wb_reference_speed * speed_unit;

  try {
    WallLaws particles = build(k, particle_params(k), m_ref, v_ref);
    laws.normal = particles.normal;
    laws.tangential = particles.tangential;
    laws.description = particles.description;
  } catch (const std::invalid_argument& e) {
    throw SceneError(fmt::format("scene table [contact]: {}", e.what()));
  }
  for (std::size_t w = 0; w < sc.walls.size(); ++w) {
    try {
      laws.walls.push_back(build(k, wall_params(k, sc.walls[w]), m_ref, v_ref));
    } catch (const std::invalid_argument& e) {
      throw SceneError(fmt::format("scene table wall[{}] (with [contact]): {}", w, e.what()));
    }
  }

  // Stiffest contact: the shortest over all pairs of particle kinds and every particle kind
  // against every wall with the wall's own laws (a partner of infinite mass and radius).
  double t_c = std::numeric_limits<double>::infinity();
  auto consider = [&](const NormalLaw& normal, double m_eff, double r_eff) {
    const double tc = std::visit([&](const auto& law) { return law.contact_time(m_eff, r_eff, impact_speed); }, normal);
    t_c = std::min(t_c, tc);
  };
  const auto kinds = sc.particle_kinds();
  for (const auto& a : kinds) {
    const double ma = sphere_mass(a[0], a[1]);
    for (const auto& b : kinds) {
      const double mb = sphere_mass(b[0], b[1]);
      consider(laws.normal, ma * mb / (ma + mb), 0.5 * a[0] * b[0] / (a[0] + b[0]));
    }
    for (const auto& w : laws.walls) consider(w.normal, ma, 0.5 * a[0]);
  }
  laws.contact_time = t_c;
  return laws;
}

}  // namespace bagnold
