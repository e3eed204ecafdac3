#pragma once
// The wall shapes a scene can hold. Adding a shape: write walls/<shape>.hpp with its value type,
// `reference_point()`, `max_speed()` and `touch(...)` (walls/wall_contact.hpp says what they
// return), and add the type to this variant; the wall pass visits each wall's shape once per
// step, so the per-particle loop is compiled for the shape and nothing else changes.
#include <variant>

#include "bagnold/walls/cylinder_wall.hpp"
#include "bagnold/walls/plane_wall.hpp"

namespace bagnold {

template <int D>
using WallShape = std::variant<PlaneWall<D>, CylinderWall<D>>;

/// The point a wall's torque is taken about.
template <int D>
Vec<D> reference_point(const WallShape<D>& shape) {
  return std::visit([](const auto& w) { return Vec<D>(w.reference_point()); }, shape);
}

/// The fastest the wall's surface moves.
template <int D>
double max_speed(const WallShape<D>& shape) {
  return std::visit([](const auto& w) { return w.max_speed(); }, shape);
}

}  // namespace bagnold
