#pragma once
// Checkpoint files of `bagnold run`: the Simulation's Checkpoint plus the samples taken so far and
// the scene they belong to, in one HDF5 file written atomically (temp file + rename), so a run
// killed at any moment leaves either the previous complete checkpoint or the new one.
#include <string>
#include <vector>

#include "bagnold/io/h5_file.hpp"
#include "bagnold/run/health_check.hpp"
#include "bagnold/run/shear_observables.hpp"
#include "bagnold/simulation.hpp"

namespace bagnold {

/// The run's own counts up to the checkpoint, carried into the summary of a restarted run.
struct RunCounters {
  int threads = 1;  ///< results are bit-reproducible for a given thread count only
  std::int64_t neighbour_builds = 0, neighbour_prunes = 0;
  HealthCounts health;
};

struct RunCheckpoint {
  Checkpoint<3> state;
  std::vector<ShearSample> samples;
  std::string scene_toml;  ///< the resolved scene the run was started with
  std::vector<double> wall_samples;  ///< WallSamples::rows (wall_loads.hpp); empty without walls
  RunCounters counters;
};

void write_run_checkpoint(const std::string& path, const RunCheckpoint& cp);
/// `group` "/" is a checkpoint file; "/last_good" the last good state in the output of a run the
/// health check stopped (same layout, inside the group).
RunCheckpoint read_run_checkpoint(const std::string& path, const std::string& group = "/");

/// The checkpoint layout written into `group` of an open file ("/" = the file's root).
void write_checkpoint_group(H5File& h5, const std::string& group, const RunCheckpoint& cp);

}  // namespace bagnold
