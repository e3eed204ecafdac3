#pragma once
// The (normal, tangential) law pairs a scene can run, each compiled in the translation unit of its
// normal-law family (run_linear.cpp, run_walton_braun.cpp, run_hertz.cpp), so that no file
// instantiates the time loop for a pair laws_from_scene.cpp can never make: the linear and
// Walton-Braun laws take no tangential law or the tangential spring, Hertz takes none, Mindlin's
// spring or Mindlin-Deresiewicz micro-slip. A new law adds its pairs here and in its file.
#include <type_traits>

#include "bagnold/run/run_scene.hpp"
#include "initial_state.hpp"
#include "laws_from_scene.hpp"
#include "run_plan.hpp"

namespace bagnold {

template <class N, class T>
inline constexpr bool kValidLawPair =
    ((std::is_same_v<N, LinearSpringDashpot> || std::is_same_v<N, WaltonBraun> ||
      std::is_same_v<N, WaltonBraunVariable>) &&
     (std::is_same_v<T, NoTangential> || std::is_same_v<T, TangentialSpring>)) ||
    (std::is_same_v<N, HertzNormal> &&
     (std::is_same_v<T, NoTangential> || std::is_same_v<T, MindlinTangentialSpring> ||
      std::is_same_v<T, MindlinDeresiewiczTangential>));

/// The time loop for one valid pair (run_loop.hpp), defined in its family's translation unit.
template <class Normal, class Tangential>
RunResult run_with(const SceneConfig& scene, const RunOptions& options, InitialState state, const Laws& laws,
                   const RunPlan& plan, const Normal& normal, const Tangential& tangential);

}  // namespace bagnold
