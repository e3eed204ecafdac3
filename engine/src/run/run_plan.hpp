#pragma once
// What a run will do, decided and checked before its first step: the time step, the number of
// steps and samples, the memory they need, and an initial state the health check would pass
// (run/health_check.hpp applies the same rules at every check that follows). Anything a run
// could only discover late (a zero-step run, a step count that overflows, a
// non-finite derived quantity, particles that overlap or sit behind a wall) is bad input here,
// named by the scene key that causes it; a run with too few samples for steady values is warned.
#include <cstdint>
#include <string>
#include <vector>

#include "initial_state.hpp"
#include "laws_from_scene.hpp"

namespace bagnold {

struct RunPlan {
  double dt = 0.0;
  double run_time = 0.0;             ///< scene time units (strain / shear_rate if sheared)
  std::int64_t total_steps = 0;
  std::int64_t steady_samples = 0;   ///< samples after the transient (at least 2)
  std::vector<std::string> warnings; ///< for the summary's `warnings`
};

/// Before the particles are made: refuse a particle count whose memory exceeds what this process
/// can have (physical memory, or the address-space limit if lower).
void check_particle_memory(const SceneConfig& scene);

/// Throws SceneError naming the key. `threads` is the run's thread count.
RunPlan make_run_plan(const SceneConfig& scene, const InitialState& state, const Laws& laws, int threads);

/// The explicit particle list against the box, the walls and each other (pairs of fixed
/// particles excepted: they never interact). Throws SceneError naming the list entries.
void check_explicit_state(const SceneConfig& scene, const InitialState& state);

}  // namespace bagnold
