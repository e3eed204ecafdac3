// Event-driven engine throughput in collisions per wall second (issue #22's goal: >= 1e6 per
// core at N = 1e4), sheared smooth spheres at e = 0.8, N = 1e3 and 1e4, nu = 0.1 and 0.3.
//
// Units: d = 1, rho_p = 1, gammadot = 1. Each configuration is packed, started at the Lun-ish
// fluctuation speed of the fig2 scenes and sheared to strain 5 once (the steady temperature is
// reached in a few strain units at e = 0.8); every benchmark iteration then advances the same
// engine by a strain of 0.05, so successive iterations time statistically equivalent windows of
// the steady state. Single thread; wall-clock time. Counters: collisions/s, and all events
// (collisions, cell crossings, stale entries, brick shifts) per second.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <tuple>
#include <vector>

#include "bagnold/event/event_driven_shear.hpp"
#include "bagnold/init/packing.hpp"

using namespace bagnold;
using namespace bagnold::event;

namespace {

constexpr double kRestitution = 0.8;
constexpr double kWarmupStrain = 5.0;
constexpr double kStrainPerIteration = 0.05;

std::unique_ptr<EventDrivenShear> make_engine(int n, double nu) {
  const double pi = std::numbers::pi;
  const double L = std::cbrt(n * pi / 6.0 / nu);
  Box<3> box(Vec3::Zero(), Vec3::Constant(L), {true, true, true});
  box.set_shear_rate(1.0);
  const std::vector<double> padded(static_cast<std::size_t>(n), 0.5 * 1.001);
  const std::vector<Vec3> x = random_packing(padded, box, 2024);
  const double fluct = nu < 0.2 ? 3.2 : 1.3;  // rms speed of the fig2 scenes at these nu
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, fluct / std::sqrt(3.0));
  Particles<3> p;
  for (int i = 0; i < n; ++i) {
    p.add(x[i], Vec3(normal(rng), normal(rng), normal(rng)) + box.streaming_velocity(x[i]), 0.5, pi / 6.0);
  }
  auto ed = std::make_unique<EventDrivenShear>(std::move(p), box, EventDrivenOptions{kRestitution, {}});
  ed->advance_to(kWarmupStrain);
  return ed;
}

/// One warmed-up engine per (N, nu), shared by the repetitions.
EventDrivenShear& engine(int n, double nu) {
  static std::map<std::tuple<int, double>, std::unique_ptr<EventDrivenShear>> cache;
  auto& slot = cache[{n, nu}];
  if (!slot) slot = make_engine(n, nu);
  return *slot;
}

void BM_EventDrivenShear(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double nu = static_cast<double>(state.range(1)) / 100.0;
  EventDrivenShear& ed = engine(n, nu);
  const EventCounts before = ed.counts();
  for (auto _ : state) {
    ed.advance_to(ed.time() + kStrainPerIteration);
  }
  const EventCounts after = ed.counts();
  const double collisions = static_cast<double>(after.collisions - before.collisions);
  const double events = collisions + static_cast<double>(after.crossings - before.crossings) +
                        static_cast<double>(after.stale - before.stale) +
                        static_cast<double>(after.brick_shifts - before.brick_shifts);
  state.counters["collisions_per_s"] = benchmark::Counter(collisions, benchmark::Counter::kIsRate);
  state.counters["events_per_s"] = benchmark::Counter(events, benchmark::Counter::kIsRate);
  state.counters["crossings_per_collision"] =
      collisions > 0 ? static_cast<double>(after.crossings - before.crossings) / collisions : 0.0;
}

BENCHMARK(BM_EventDrivenShear)
    ->ArgNames({"N", "nu_pct"})
    ->Args({1000, 10})
    ->Args({1000, 30})
    ->Args({10000, 10})
    ->Args({10000, 30})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
