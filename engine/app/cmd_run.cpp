// bagnold run SCENE.toml: run one scene and write its HDF5 output and summary.
#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <new>
#include <thread>

#include "bagnold/run/run_scene.hpp"
#include "bagnold/scene/strict_table.hpp"
#include "commands.hpp"
#include "output_paths.hpp"

namespace bagnold::cli {

namespace {

/// More threads than cores only wait on each other (the team spins, then sleeps: thread_team.hpp);
/// up to this many per core are accepted so that a run made on a larger machine can be repeated
/// bit for bit (results depend on the thread count) on a smaller one, slowly.
constexpr int kThreadsPerCore = 4;

int checked_threads(int threads) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (threads > kThreadsPerCore * cores) {
    throw SceneError(fmt::format("--threads {}: above the limit of {} x the {} cores of this machine ({}); more "
                                 "threads than cores wait on each other and the run crawls",
                                 threads, kThreadsPerCore, cores, kThreadsPerCore * cores));
  }
  if (threads > cores) {
    fmt::print(stderr, "bagnold run: warning: --threads {} is more than the {} cores of this machine: the threads "
                       "beyond them wait on each other (the results are those of {} threads)\n",
               threads, cores, threads);
  }
  return threads;
}

}  // namespace

void register_run(CLI::App& app) {
  struct Args {
    std::string scene;
    std::string out;
    std::string summary;
    std::vector<std::string> sets;
    int threads = 1;
    bool quiet = false;
    bool timing = false;
    std::string checkpoint;
    std::string restart;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("run", "Run one scene file (TOML); see ARCHITECTURE.md for the format");
  cmd->footer(
      "Exit codes: 0 ok; 1 the run failed (I/O or engine error); 2 bad input (the message names the key, "
      "the value and what is allowed); 3 stopped by the health check (non-finite state, overlap beyond "
      "run.max_overlap, energy explosion): the message names the step, the pair and the probable cause, and "
      "the output keeps the time series so far and the last good state (/final, /last_good).");
  cmd->add_option("scene", args->scene, "scene file (TOML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "HDF5 output file (config, time series, final state)");
  cmd->add_option("--summary", args->summary, "JSON summary (steady-state averages with standard errors)");
  cmd->add_option("--set", args->sets, "override a scene key, e.g. --set run.strain=10 (repeatable)");
  cmd->add_option("--threads", args->threads, "threads (results are bit-reproducible for a given count)")->check(CLI::Range(1, 1024));
  cmd->add_flag("--quiet", args->quiet, "no progress line");
  cmd->add_flag("--timing", args->timing,
                "time the phases of every step (integrate, neighbour build, neighbour prune, forces, checks and "
                "samples): summary key timing_s, wall seconds");
  cmd->add_option("--checkpoint", args->checkpoint,
                  "checkpoint file, rewritten atomically every run.checkpoint_every steps");
  cmd->add_option("--restart", args->restart, "continue from a checkpoint of the same scene")
      ->check(CLI::ExistingFile);
  cmd->callback([args] {
    try {
      const SceneConfig scene = load_scene(args->scene, args->sets);
      RunOptions opt;
      opt.out_h5 = args->out;
      opt.summary_json = args->summary;
      opt.threads = checked_threads(args->threads);
      opt.timing = args->timing;
      opt.progress = !args->quiet && isatty(STDERR_FILENO);
      opt.checkpoint = args->checkpoint;
      opt.restart = args->restart;
      if (scene.checkpoint_every > 0 && opt.checkpoint.empty()) {
        throw SceneError(fmt::format("scene key `run.checkpoint_every` = {}: needs --checkpoint FILE",
                                     scene.checkpoint_every));
      }
      if (scene.checkpoint_every == 0 && !opt.checkpoint.empty()) {
        throw SceneError(fmt::format("--checkpoint `{}`: needs scene key `run.checkpoint_every` > 0 (steps between "
                                     "checkpoints; it is 0, so no checkpoint would be written)",
                                     opt.checkpoint));
      }
      check_run_files({{"scene", args->scene, false},
                       {"--restart", opt.restart, false},
                       {"--out", opt.out_h5, true},
                       {"--summary", opt.summary_json, true},
                       {"--checkpoint", opt.checkpoint, true}});
      const RunResult r = run_scene(scene, opt);
      const std::string summary = r.summary.dump(2) + "\n";
      if (!args->summary.empty()) {
        write_text_atomically(args->summary, summary);
      } else {
        fmt::print("{}", summary);
      }
      if (!r.ok) {
        fmt::print(stderr, "bagnold run: stopped: {}\n", r.failure);
        std::exit(r.health_stop ? kBlowUp : kRuntimeFailure);
      }
    } catch (const SceneError& e) {
      fmt::print(stderr, "bagnold run: {}\n", e.what());
      std::exit(kBadInput);
    } catch (const std::bad_alloc&) {
      fmt::print(stderr, "bagnold run: out of memory: the scene needs more memory than this machine could give "
                         "(lower particles.count, or raise measure.every for fewer stored samples)\n");
      std::exit(kRuntimeFailure);
    } catch (const std::exception& e) {
      fmt::print(stderr, "bagnold run: {}\n", e.what());
      std::exit(kRuntimeFailure);
    }
  });
}

}  // namespace bagnold::cli
