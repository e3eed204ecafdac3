// The time loop instantiated for the linear spring-dashpot with each tangential law it can take
// (run_dispatch.hpp).
#include "run_loop.hpp"

namespace bagnold {

template RunResult run_with(const SceneConfig&, const RunOptions&, InitialState, const Laws&, const RunPlan&,
                            const LinearSpringDashpot&, const NoTangential&);
template RunResult run_with(const SceneConfig&, const RunOptions&, InitialState, const Laws&, const RunPlan&,
                            const LinearSpringDashpot&, const TangentialSpring&);

}  // namespace bagnold
