#pragma once
// Run one scene end to end: initial state, laws, the time loop with sampling, the steady-state
// statistics, and the outputs (HDF5 file, summary JSON). The `bagnold run` command is a thin
// wrapper around this. Output layout: ARCHITECTURE.md ("Output files").
#include <nlohmann/json.hpp>
#include <string>

#include "bagnold/scene/scene.hpp"

namespace bagnold {

struct RunOptions {
  std::string out_h5;        ///< "" = no HDF5 file
  std::string summary_json;  ///< "" = no summary file
  int threads = 1;
  bool progress = false;     ///< progress line on stderr
  bool timing = false;       ///< time the phases of the steps (summary key timing_s)
  std::string checkpoint;    ///< checkpoint file written every run.checkpoint_every steps
  std::string restart;       ///< continue from this checkpoint (same scene required)
};

struct RunResult {
  bool ok = true;
  bool health_stop = false;  ///< stopped by the health check (run/health_check.hpp)
  std::string failure;       ///< why the run stopped early (empty if ok)
  nlohmann::json summary;    ///< what --summary writes
};

RunResult run_scene(const SceneConfig& scene, const RunOptions& options);

}  // namespace bagnold
