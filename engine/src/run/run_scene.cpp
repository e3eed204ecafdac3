#include "bagnold/run/run_scene.hpp"

#include <cmath>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "initial_state.hpp"
#include "laws_from_scene.hpp"
#include "run_dispatch.hpp"
#include "run_plan.hpp"

namespace bagnold {

RunResult run_scene(const SceneConfig& sc, const RunOptions& opt) {
  check_particle_memory(sc);
  InitialState st = make_initial_state(sc, opt.threads);
  if (sc.explicit_particles()) check_explicit_state(sc, st);
  // Characteristic impact speed for speed-dependent contact times: the relative streaming speed
  // across a sheared cell; for explicit scenes twice the fastest particle (head-on partners) or
  // wall, or the speed of a fall through the box under gravity, whichever is larger.
  double v_char = 0.0;
  if (sc.sheared()) {
    v_char = sc.shear_rate * st.box.length()[1];
  } else if (sc.explicit_particles()) {
    for (const auto& v : st.particles.v) v_char = std::max(v_char, 2.0 * v.norm());
    for (const auto& w : st.walls) v_char = std::max(v_char, 2.0 * max_speed(w));  // a wall hitting a resting sphere
    v_char = std::max(v_char, std::sqrt(2.0 * st.gravity.norm() * st.box.length().maxCoeff()));
  } else {
    v_char = sc.velocity_fluctuation;
  }
  v_char = std::max(v_char, 1e-12);
  const Laws laws = make_laws(sc, v_char);
  const RunPlan plan = make_run_plan(sc, st, laws, opt.threads);
  return std::visit(
      [&](const auto& normal, const auto& tangential) -> RunResult {
        using N = std::decay_t<decltype(normal)>;
        using T = std::decay_t<decltype(tangential)>;
        if constexpr (kValidLawPair<N, T>) {
          return run_with(sc, opt, std::move(st), laws, plan, normal, tangential);
        } else {
          throw std::logic_error("laws_from_scene made a (normal, tangential) pair that cannot run");
        }
      },
      laws.normal, laws.tangential);
}

}  // namespace bagnold
