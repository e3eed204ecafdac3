#pragma once
// Initial state from a scene. Generated (periodic / Lees-Edwards) cells: box from N, nu and
// aspect; non-overlapping random packing; velocities = streaming profile + seeded Gaussian
// fluctuations with zero mean fluctuation momentum. Explicit scenes: the listed particles, box,
// walls and gravity as given.
#include "bagnold/box.hpp"
#include "bagnold/particles.hpp"
#include "bagnold/scene/scene.hpp"
#include "bagnold/walls/wall_shape.hpp"

namespace bagnold {

struct InitialState {
  Particles<3> particles;
  Box<3> box;
  std::vector<WallShape<3>> walls;  ///< the scene's walls, in order (their laws: laws_from_scene)
  Vec3 gravity = Vec3::Zero();
};

/// `threads`: the run's thread count, which resolves particles.order = "auto".
InitialState make_initial_state(const SceneConfig& scene, int threads = 1);

/// The slot order particles.order resolves to on `threads` threads: "packing" or "layers".
std::string resolved_order(const SceneConfig& scene, int threads);

}  // namespace bagnold
