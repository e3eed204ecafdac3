// The time loop instantiated for Walton and Braun's partially latching spring (constant and
// speed-dependent e) with each tangential law it can take (run_dispatch.hpp).
#include "run_loop.hpp"

namespace bagnold {

template RunResult run_with(const SceneConfig&, const RunOptions&, InitialState, const Laws&, const RunPlan&,
                            const WaltonBraun&, const NoTangential&);
template RunResult run_with(const SceneConfig&, const RunOptions&, InitialState, const Laws&, const RunPlan&,
                            const WaltonBraun&, const TangentialSpring&);
template RunResult run_with(const SceneConfig&, const RunOptions&, InitialState, const Laws&, const RunPlan&,
                            const WaltonBraunVariable&, const NoTangential&);
template RunResult run_with(const SceneConfig&, const RunOptions&, InitialState, const Laws&, const RunPlan&,
                            const WaltonBraunVariable&, const TangentialSpring&);

}  // namespace bagnold
