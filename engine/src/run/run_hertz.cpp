// The time loop instantiated for the Hertz law with each tangential law it can take
// (run_dispatch.hpp).
#include "run_loop.hpp"

namespace bagnold {

template RunResult run_with(const SceneConfig&, const RunOptions&, InitialState, const Laws&, const RunPlan&,
                            const HertzNormal&, const NoTangential&);
template RunResult run_with(const SceneConfig&, const RunOptions&, InitialState, const Laws&, const RunPlan&,
                            const HertzNormal&, const MindlinTangentialSpring&);
template RunResult run_with(const SceneConfig&, const RunOptions&, InitialState, const Laws&, const RunPlan&,
                            const HertzNormal&, const MindlinDeresiewiczTangential&);

}  // namespace bagnold
