#pragma once
// The time loop of one scene, as a template on its (normal, tangential) laws. Included only by
// the translation units that instantiate it, one per normal-law family (run_linear.cpp,
// run_walton_braun.cpp, run_hertz.cpp), for the valid pairs of run_dispatch.hpp: the sixteen
// instantiations of every variant pair in one file took 66 s and 1.2 GB to compile.
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "bagnold/io/h5_file.hpp"
#include "bagnold/io/progress.hpp"
#include "bagnold/run/health_check.hpp"
#include "bagnold/run/shear_observables.hpp"
#include "bagnold/run/steady_state.hpp"
#include "bagnold/scene/strict_table.hpp"
#include "bagnold/simulation.hpp"
#include "bagnold/version.hpp"
#include "checkpoint_io.hpp"
#include "depth_profiles.hpp"
#include "initial_state.hpp"
#include "laws_from_scene.hpp"
#include "run_plan.hpp"
#include "wall_loads.hpp"

#include "bagnold/run/run_scene.hpp"
#include "run_dispatch.hpp"

namespace bagnold::run_detail {

using Clock = std::chrono::steady_clock;

/// Scenes with at most this many particles list their final state in the summary JSON.
constexpr std::size_t kListParticlesUpTo = 64;

inline nlohmann::json to_json(const SteadyValue& v) {
  return {{"mean", v.mean}, {"stderr", v.std_error}, {"block_size", v.block_size},
          {"n_blocks", v.n_blocks}, {"plateau", v.plateau}, {"dof", v.dof}};
}

inline void write_final_state(H5File& h5, const Particles<3>& p, double time, double offset, std::int64_t step) {
  const std::size_t n = p.size();
  std::vector<double> x(3 * n), v(3 * n), w(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      x[3 * i + d] = p.x[i][d];
      v[3 * i + d] = p.v[i][d];
      w[3 * i + d] = p.w[i][d];
    }
  }
  h5.write_dataset("/final/x", x, {n, 3});
  h5.write_dataset("/final/v", v, {n, 3});
  h5.write_dataset("/final/w", w, {n, 3});
  h5.write_dataset("/final/radius", p.radius, {n});
  h5.write_dataset("/final/id", p.id, {n});
  h5.write_double_attribute("/final", "time", time);
  h5.write_double_attribute("/final", "lees_edwards_offset", offset);
  h5.write_double_attribute("/final", "step", static_cast<double>(step));
}

/// Kinetic energy the drive can put into the particles at once (the energy rule's floor, see
/// run/health_check.hpp): every particle at the streaming-velocity difference across the cell,
/// a fall through the whole box, every particle at the fastest wall's speed.
template <class Sim>
inline double drive_energy(const Sim& sim) {
  const auto& p = sim.particles();
  double mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) mass += p.fixed[i] ? 0.0 : p.mass[i];
  const double u = sim.box().image_speed();
  double v_wall = 0.0;
  for (const auto& w : sim.wall_forces().walls()) v_wall = std::max(v_wall, max_speed(w.shape));
  return 0.5 * mass * (u * u + v_wall * v_wall) + mass * sim.gravity().norm() * sim.box().length().maxCoeff();
}

template <class Normal, class Tangential>
RunResult run_loop(const SceneConfig& sc, const RunOptions& opt, InitialState st, const Laws& laws, const RunPlan& plan,
                   const Normal& normal, const Tangential& tangential) {
  const double d = sc.reference_diameter();
  const double rho = sc.reference_density();
  const double dt = plan.dt;
  ShearScales scales;
  if (sc.sheared()) {
    scales = {rho * d * d * sc.shear_rate * sc.shear_rate, d * d * sc.shear_rate * sc.shear_rate, d, sc.shear_rate};
  } else {
    scales = {1.0, 1.0, d, 0.0};
  }
  const std::int64_t total_steps = plan.total_steps;

  using Sim = Simulation<3, Normal, Tangential>;
  typename Sim::Walls walls;  // each wall its own laws (same types as the particles')
  for (std::size_t w = 0; w < st.walls.size(); ++w) {
    walls.push_back({st.walls[w], std::get<Normal>(laws.walls[w].normal), std::get<Tangential>(laws.walls[w].tangential)});
  }
  std::unique_ptr<Sim> sim_ptr;
  std::vector<ShearSample> samples;
  WallSamples wall_samples;
  wall_samples.walls = walls.size();
  samples.reserve(static_cast<std::size_t>(total_steps / sc.sample_every + 1));
  RunCounters before;  // counted up to the checkpoint a restarted run continues from
  std::optional<DepthProfiles> profiles;
  if (sc.profile.enabled) profiles.emplace(sc, st.box, plan.steady_samples);
  if (!opt.restart.empty()) {
    if (profiles) {
      throw SceneError("--restart: a run with [measure.profile] cannot be restarted yet (its checkpoints do not "
                       "carry the profile sums); run it whole");
    }
    RunCheckpoint cp;
    try {
      cp = read_run_checkpoint(opt.restart);
    } catch (const std::exception& e) {
      throw SceneError(fmt::format("--restart `{}`: not a checkpoint of this engine ({})", opt.restart, e.what()));
    }
    if (cp.scene_toml != sc.resolved_toml) {
      throw SceneError(fmt::format("--restart `{}`: the checkpoint belongs to a different scene (the resolved "
                                   "scene text differs); restart with the scene and --set options it was started with",
                                   opt.restart));
    }
    if (cp.counters.threads != opt.threads) {
      throw SceneError(fmt::format("--restart `{}`: the checkpoint was written by a run on {} threads, this one has "
                                   "--threads {}; a run is bit-reproducible for a given thread count only, so "
                                   "restart with --threads {}",
                                   opt.restart, cp.counters.threads, opt.threads, cp.counters.threads));
    }
    if (cp.state.step >= total_steps) {
      throw SceneError(fmt::format("--restart `{}`: the checkpoint is at step {}, the scene's run ends at step {}: "
                                   "nothing is left to run",
                                   opt.restart, cp.state.step, total_steps));
    }
    before = cp.counters;
    sim_ptr = std::make_unique<Sim>(RestoreTag{}, cp.state, st.box, normal, tangential, dt, sc.skin * d,
                                    st.gravity, walls);
    samples = std::move(cp.samples);
    wall_samples.rows = std::move(cp.wall_samples);
    if (!walls.empty() && (wall_samples.size() != samples.size() ||
                           wall_samples.rows.size() != wall_samples.size() * wall_samples.width())) {
      throw std::runtime_error(fmt::format("--restart `{}`: the checkpoint's wall samples do not match its samples",
                                           opt.restart));
    }
  } else {
    sim_ptr = std::make_unique<Sim>(std::move(st.particles), st.box, normal, tangential, dt, sc.skin * d,
                                    st.gravity, walls);
  }
  Sim& sim = *sim_ptr;
  sim.set_threads(opt.threads);
  const std::size_t n = sim.particles().size();
  const bool checkpointing = sc.checkpoint_every > 0 && !opt.checkpoint.empty();

  std::optional<H5File> h5;
  std::unique_ptr<H5TimeSeries> series;
  std::unique_ptr<H5TimeSeries> wall_series;  // scenes with walls only
  if (!opt.out_h5.empty()) {
    h5.emplace(H5File::create(opt.out_h5));
    h5->write_string_attribute("/config", "scene_toml", sc.resolved_toml);
    h5->write_string_attribute("/config", "engine_version", kVersion);
    h5->write_string_attribute("/config", "laws", laws.description);
    std::vector<std::string> cols(kSampleColumns.begin(), kSampleColumns.end());
    series = std::make_unique<H5TimeSeries>(*h5, "/timeseries", cols);
    for (const auto& old : samples) series->append(old.values);  // restored samples first
    if (!walls.empty()) {
      wall_series = std::make_unique<H5TimeSeries>(*h5, "/wall_timeseries", wall_samples.columns());
      for (std::size_t k = 0; k < wall_samples.size(); ++k) {
        wall_series->append(std::span<const double>(wall_samples.row(k), wall_samples.width()));
      }
    }
  }
  std::vector<std::string> warnings = plan.warnings;
  for (const auto& w : warnings) fmt::print(stderr, "bagnold run: warning: {}\n", w);
  HealthLimits limits;
  limits.max_overlap = sc.max_overlap;
  limits.warn_overlap = sc.warn_overlap;
  limits.energy_window = sc.sheared() ? 1.0 / sc.shear_rate : 100.0 * laws.contact_time;
  limits.drive_energy = drive_energy(sim);
  limits.dt = dt;
  limits.contact_time = laws.contact_time;
  limits.impact_speed = laws.impact_speed;
  HealthMonitor health(limits);
  health.resume(before.health);
  const auto counters = [&] {
    return RunCounters{opt.threads, before.neighbour_builds + static_cast<std::int64_t>(sim.neighbours().n_builds()),
                       before.neighbour_prunes + static_cast<std::int64_t>(sim.neighbours().n_prunes()),
                       health.counts()};
  };
  health.set_initial_energy(scan_state(sim.particles(), sim.box()).kinetic_energy);
  // The state at the last check that passed is what a stopped run writes as its last good state.
  // Copying it at every check cost ~3 % of a 1000-sphere run (perf, nu 0.5, checks every 20
  // steps); a snapshot is copied every kSnapshotChecks checks (and on checkpoint steps) instead,
  // and a stopped run is replayed from it to the last good step: runs are bit-reproducible for a
  // given thread count, so the replay ends in exactly that state.
  constexpr int kSnapshotChecks = 16;
  Checkpoint<3> snapshot = sim.checkpoint();
  std::int64_t last_good_step = sim.steps();
  int checks_since_snapshot = 0;
  std::optional<HealthVerdict> stop;

  Progress progress("bagnold run", static_cast<double>(total_steps), opt.progress, "steps");
  RunResult result;
  StepTiming timing;
  double checks_s = 0.0;  // health checks, snapshots, samples (with --timing)
  if (opt.timing) sim.set_timing(&timing);
  const auto t0 = Clock::now();
  std::int64_t s = 0;
  try {
    for (s = sim.steps() + 1; s <= total_steps; ++s) {
      const bool sample = s % sc.sample_every == 0;
      const bool save = checkpointing && s % sc.checkpoint_every == 0;
      if (sample || save || s % sc.check_every == 0 || s == total_steps) {
        ContactTally<3> tally;
        tally.keep_contacts = profiles && sample;
        sim.step(&tally);
        const double t_check = opt.timing ? StepTiming::now() : 0.0;
        HealthVerdict verdict = health.check(sim, tally);
        if (!verdict.ok()) {
          stop = std::move(verdict);
          break;
        }
        if (health.take_new_warning()) {
          const auto& p = sim.particles();
          const std::int64_t id_i = p.id[tally.worst_i];
          fmt::print(stderr,
                     "bagnold run: warning: overlap of particle id {} and {} reached {:.4g} of their radius "
                     "sum at step {} (above run.warn_overlap = {:g}; reported once, the summary counts every check)\n",
                     id_i, tally.worst_j == tally.worst_i ? std::string("a wall") : fmt::format("id {}", p.id[tally.worst_j]),
                     tally.overlap_max_ratio, sim.steps(), sc.warn_overlap);
        }
        last_good_step = sim.steps();
        if (save || ++checks_since_snapshot == kSnapshotChecks) {
          snapshot = sim.checkpoint();
          checks_since_snapshot = 0;
        }
        if (sample) {
          samples.push_back(ShearSample::measure(sim.particles(), sim.box(), tally, sim.time(), scales, sim.threads()));
          // the steady window as steady_state() takes it: samples at or after the transient
          if (profiles && samples.back().get(sc.sheared() ? "strain" : "time") >= sc.transient) {
            profiles->add(sim.particles(), tally, sim.time());
          }
          if (series) series->append(samples.back().values);
          if (!walls.empty()) {
            wall_samples.append(sim.time(), tally);
            if (wall_series) wall_series->append(std::span<const double>(wall_samples.row(wall_samples.size() - 1), wall_samples.width()));
          }
        }
        if (opt.timing) checks_s += StepTiming::now() - t_check;
      } else {
        sim.step();
      }
      if (s % 1024 == 0) progress.update(static_cast<double>(s));
      if (save) write_run_checkpoint(opt.checkpoint, {snapshot, samples, sc.resolved_toml, wall_samples.rows, counters()});
    }
  } catch (const SimulationFailure& e) {
    result.ok = false;
    result.failure = e.what();
  }
  if (stop) {
    result.ok = false;
    result.health_stop = true;
    result.failure = stop->message;
  }
  progress.finish();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  Checkpoint<3> last_good;
  if (stop) {
    Sim replay(RestoreTag{}, snapshot, st.box, normal, tangential, dt, sc.skin * d, st.gravity, walls);
    replay.set_threads(opt.threads);
    while (replay.steps() < last_good_step) replay.step();
    last_good = replay.checkpoint();
  }
  const std::int64_t steps_done = sim.steps();

  nlohmann::json& js = result.summary;
  js["engine_version"] = kVersion;
  js["scene_name"] = sc.name;
  js["laws"] = laws.description;
  js["n_particles"] = n;
  js["dimension"] = 3;
  js["solids_fraction"] = sc.solids_fraction;
  js["box"] = {sim.box().length()[0], sim.box().length()[1], sim.box().length()[2]};
  js["dt"] = dt;
  js["contact_time"] = laws.contact_time;
  js["steps"] = steps_done;
  js["threads"] = opt.threads;
  if (!sc.explicit_particles()) js["particle_order"] = resolved_order(sc, opt.threads);
  js["wall_s"] = wall;
  js["particle_steps_per_s"] = wall > 0 ? static_cast<double>(n) * steps_done / wall : 0.0;
  // a restarted run counts from the start of the run, the rebuild on restart included
  js["neighbour_builds"] = counters().neighbour_builds;
  js["neighbour_prunes"] = counters().neighbour_prunes;  // builds included (each ends with one)
  if (opt.timing) {
    const double timed = timing.integrate + timing.neighbour_build + timing.neighbour_prune + timing.forces + checks_s;
    js["timing_s"] = {{"integrate", timing.integrate},
                      {"neighbour_build", timing.neighbour_build},
                      {"neighbour_prune", timing.neighbour_prune},
                      {"forces", timing.forces},
                      {"checks_and_samples", checks_s},
                      {"other", wall - timed}};
  }
  js["units"] = sc.sheared() ? "stress / (rho_p d^2 gamma_dot^2), temperature / (d gamma_dot)^2"
                             : "dimensional (scene units)";
  js[sc.sheared() ? "strain" : "time"] = sc.sheared() ? sc.strain : sc.time;
  js[sc.sheared() ? "transient_strain" : "transient_time"] = sc.transient;
  js["transient_rule"] = fmt::format("samples with {} < {} discarded", sc.sheared() ? "strain" : "time", sc.transient);
  js["n_samples"] = samples.size();
  if (const std::string w = health.overlap_warning(); !w.empty()) warnings.push_back(w);
  js["warnings"] = warnings;
  js["health"] = {{"check_every", sc.check_every},
                  {"checks", health.checks()},
                  {"largest_overlap_ratio", health.largest_overlap_ratio()},
                  {"checks_above_warn_overlap", health.checks_above_warning()},
                  {"max_overlap", sc.max_overlap},
                  {"warn_overlap", sc.warn_overlap},
                  {"energy_growth_limit", limits.energy_growth},
                  {"energy_window", limits.energy_window},
                  {"energy_floor", health.energy_floor()}};
  js["ok"] = result.ok;
  if (!result.ok) js["failure"] = result.failure;
  if (stop) {
    js["failure_kind"] = to_string(stop->stop);
    js["failure_step"] = stop->step;
    js["failure_ids"] = {stop->id_i, stop->id_j};
    js["last_good_step"] = last_good.step;
    js["last_good_time"] = last_good.time;
  }
  // After a stop the output holds the last good state, not the one that failed the check.
  const Particles<3>& final_p = stop ? last_good.particles : sim.particles();
  const double final_time = stop ? last_good.time : sim.time();
  const double final_offset = stop ? last_good.offset_unwrapped : sim.box().offset_unwrapped();
  const std::int64_t final_step = stop ? last_good.step : sim.steps();

  if (n <= kListParticlesUpTo) {
    // small scenes (collisions, verification): the final state in the summary itself
    nlohmann::json parts = nlohmann::json::array();
    const auto& p = final_p;
    for (std::size_t i = 0; i < n; ++i) {
      parts.push_back({{"id", p.id[i]},
                       {"position", {p.x[i][0], p.x[i][1], p.x[i][2]}},
                       {"velocity", {p.v[i][0], p.v[i][1], p.v[i][2]}},
                       {"angular_velocity", {p.w[i][0], p.w[i][1], p.w[i][2]}}});
    }
    js["final_particles"] = parts;
  }

  const SteadyState steady = steady_state(samples, sc.sheared() ? "strain" : "time", sc.transient);
  js["n_samples_steady"] = steady.n_kept;
  nlohmann::json sj = nlohmann::json::object();
  for (const auto& [name, v] : steady.values) sj[name] = to_json(v);
  js["steady"] = sj;
  if (profiles) js["profiles"] = profiles->summary();
  if (!walls.empty()) {
    std::vector<std::string> wall_laws;
    for (const auto& w : laws.walls) wall_laws.push_back(w.description);
    js["walls"] = wall_samples.summary(st.walls, wall_laws, steady.first_kept);
  }

  if (h5) {
    series->flush();
    series.reset();
    if (wall_series) {
      wall_series->flush();
      wall_series.reset();
    }
    write_final_state(*h5, final_p, final_time, final_offset, final_step);
    if (profiles) profiles->write(*h5);
    if (stop) {
      write_checkpoint_group(*h5, "/last_good", {last_good, samples, sc.resolved_toml, wall_samples.rows, counters()});
      h5->write_string_attribute("/failure", "kind", to_string(stop->stop));
      h5->write_string_attribute("/failure", "message", stop->message);
      h5->write_double_attribute("/failure", "step", static_cast<double>(stop->step));
      h5->write_double_attribute("/failure", "id_i", static_cast<double>(stop->id_i));
      h5->write_double_attribute("/failure", "id_j", static_cast<double>(stop->id_j));
      h5->write_double_attribute("/failure", "last_good_step", static_cast<double>(last_good.step));
    }
    h5->write_string_attribute("/summary", "json", js.dump());
    for (const auto& [name, v] : steady.values) {
      h5->write_double_attribute("/summary", name, v.mean);
      h5->write_double_attribute("/summary", name + "_stderr", v.std_error);
    }
    h5->flush();
  }
  return result;
}

}  // namespace bagnold::run_detail

namespace bagnold {

template <class Normal, class Tangential>
RunResult run_with(const SceneConfig& scene, const RunOptions& options, InitialState state, const Laws& laws,
                   const RunPlan& plan, const Normal& normal, const Tangential& tangential) {
  static_assert(kValidLawPair<Normal, Tangential>);
  return run_detail::run_loop(scene, options, std::move(state), laws, plan, normal, tangential);
}

}  // namespace bagnold
