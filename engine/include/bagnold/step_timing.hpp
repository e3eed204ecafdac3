#pragma once
// Wall time of the phases of a run's steps (`bagnold run --timing`), as LAMMPS's timing
// breakdown at the end of a run: where the time goes, and how each phase scales with threads.
// Off by default. A timed step reads the clock four times (and a check or sample twice more):
// 6.54 against 6.48 us per step with and without it (1000 spheres, nu 0.3 smooth, pinned,
// medians of 5 interleaved runs), ~1 %, within the run-to-run noise.
#include <chrono>

namespace bagnold {

struct StepTiming {
  double integrate = 0.0;        ///< half kicks, drift, Lees-Edwards re-insertion (s)
  double neighbour_build = 0.0;  ///< list rebuilds, with their prune and history carry-over (s)
  double neighbour_prune = 0.0;  ///< between builds: the list checks, prunes, image refreshes (s)
  double forces = 0.0;           ///< the contact loop (s)

  static double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
};

}  // namespace bagnold
