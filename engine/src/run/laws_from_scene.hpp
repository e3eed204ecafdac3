#pragma once
// Turn the scene's [contact] table into concrete law objects, once at setup. The time loop is then
// instantiated for exactly that pair of laws by one std::visit (no dispatch inside the loop).
//
// Walls: every [[wall]] gets law objects of the same two types with its own parameters. Each
// material key a wall gives (restitution, friction, stiffness for linear/walton_braun,
// youngs_modulus/poisson_ratio or rigid for hertz) replaces the particles' [contact] value; every
// key it does not give takes that value. So a wall that gives nothing is, for the linear and
// Walton-Braun laws, a sphere-wall contact with the particles' k, e and mu, and for the Hertz laws
// a wall made of the particles' own material (E* and G* of a sphere against a body of the same E
// and nu; it is not rigid: `rigid = true` makes E infinite, so that the sphere alone deforms).
#include <string>
#include <variant>
#include <vector>

#include "bagnold/contact/hertz_mindlin.hpp"
#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/mindlin_deresiewicz.hpp"
#include "bagnold/contact/none.hpp"
#include "bagnold/contact/tangential_spring.hpp"
#include "bagnold/contact/walton_braun.hpp"
#include "bagnold/scene/scene.hpp"

namespace bagnold {

using NormalLaw = std::variant<LinearSpringDashpot, WaltonBraun, WaltonBraunVariable, HertzNormal>;
using TangentialLaw =
    std::variant<NoTangential, TangentialSpring, MindlinTangentialSpring, MindlinDeresiewiczTangential>;

/// One wall's laws (the same alternatives as the particles').
struct WallLaws {
  NormalLaw normal;
  TangentialLaw tangential;
  std::string description;
};

struct Laws {
  NormalLaw normal;
  TangentialLaw tangential;
  std::vector<WallLaws> walls;  ///< one per scene wall, in scene order
  double contact_time = 0.0;  ///< t_c of the stiffest contact (pairs and particle-wall) at the characteristic impact speed
  double impact_speed = 0.0;  ///< that speed
  std::string description;    ///< human-readable, for the summary and figure captions
};

/// `impact_speed` is the characteristic relative speed that sets t_c for speed-dependent laws.
Laws make_laws(const SceneConfig& scene, double impact_speed);

}  // namespace bagnold
