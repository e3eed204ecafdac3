// Engine throughput in particle-steps per second (N x steps / wall second), for the scenes of
// the LAMMPS side-by-side (engine/bench/run_bench.py) and the "skip what a scene does not need"
// ratio (general frictional kernel at mu = 0 vs the smooth-sphere specialisation).
//
// Units: d = 1, rho_p = 1, gamma_dot = 1 (or, unsheared, an rms fluctuation speed of 1 per
// component), k = k_star rho_p d^3 gamma_dot^2 with k_star = 1e5, e = 0.8, dt = t_c / 50,
// skin 0.1 d: the defaults of a shear scene (CONTRACT_RUN.md).
//
// Honest timing:
//  - wall-clock (UseRealTime): CPU time would hide or double-count the engine's threads;
//  - sheared cells are warmed up to strain the warm-up strain first (steady-ish temperature and
//    contact count), once per configuration; every benchmark call starts from a copy of that
//    state, so repetitions time statistically equivalent windows;
//  - an unsheared inelastic (or frictional) gas cools, so its collision rate falls over time;
//    the periodic-box benchmarks restart from the same initial state every kWindow steps
//    (the copy is excluded from timing), so every repetition times the same stretch;
//  - one benchmark iteration is one full step (kick, drift, wrap, neighbour check/rebuild,
//    contact loop, kick); no stress tally (sampling cost is measured by `bagnold run` itself).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>
#include <map>
#include <numbers>
#include <random>
#include <tuple>

#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/none.hpp"
#include "bagnold/contact/tangential_spring.hpp"
#include "bagnold/init/packing.hpp"
#include "bagnold/simulation.hpp"
#include "bagnold/thread_team.hpp"

using namespace bagnold;

namespace {

constexpr int kParticles = 1000;
constexpr double kStiffness = 1.0e5;  // k_star = 1e5 with rho_p = d = gamma_dot = 1
constexpr double kRestitution = 0.8;
constexpr double kStepsPerCollision = 50.0;
constexpr double kSkin = 0.1;
// T* relaxes in a few strain units at e = 0.8; --warmup_strain=X overrides (run_bench.py --quick)
double g_warmup_strain = 5.0;
constexpr int kWindow = 5000;          // steps between restarts of the cooling periodic gas

using Smooth = Simulation<3, LinearSpringDashpot, NoTangential>;
using Frictional = Simulation<3, LinearSpringDashpot, TangentialSpring>;

struct Initial {
  Particles<3> p;
  Box<3> box;
};

// Random non-overlapping packing, Gaussian fluctuations of rms `v_rms` per component with zero
// total momentum, plus the streaming profile if sheared. Slots sorted by y, as the engine's
// default order does on more than one thread (particles.order = "auto": each thread's block of
// slots is then a y slab), for both thread counts so that 1 and 2 threads run the same scene.
Initial initial_state(double nu, double gamma_dot, double v_rms, std::uint64_t seed) {
  const double L = std::cbrt(kParticles * std::numbers::pi / 6.0 / nu);
  Initial s{{}, Box<3>(Vec3::Zero(), Vec3(L, L, L), {true, true, true})};
  s.box.set_shear_rate(gamma_dot);
  const std::vector<double> radii(kParticles, 0.5);
  auto x = random_packing(radii, s.box, seed);
  std::sort(x.begin(), x.end(), [](const Vec3& a, const Vec3& b) { return a[1] < b[1]; });
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, v_rms);
  std::vector<Vec3> v(kParticles);
  Vec3 mom = Vec3::Zero();
  for (auto& vi : v) {
    vi = Vec3(gauss(rng), gauss(rng), gauss(rng));
    mom += vi;
  }
  const double mass = std::numbers::pi / 6.0;  // rho_p d^3 pi/6
  for (int i = 0; i < kParticles; ++i) {
    s.p.add(x[i], v[i] - mom / kParticles + s.box.streaming_velocity(x[i]), 0.5, mass);
  }
  return s;
}

LinearSpringDashpot normal_law() { return LinearSpringDashpot{kStiffness, kRestitution}; }

double time_step() {
  const double mass = std::numbers::pi / 6.0;
  return normal_law().contact_time(0.5 * mass, 0.25, 1.0) / kStepsPerCollision;
}

template <class Sim, class Tangential>
Sim make_sim(double nu, double gamma_dot, Tangential tangential) {
  Initial s = initial_state(nu, gamma_dot, gamma_dot > 0 ? 0.5 : 1.0, 2024);
  return Sim(s.p, s.box, normal_law(), tangential, time_step(), kSkin);
}

TangentialSpring friction(double mu) { return TangentialSpring::from_normal_stiffness(kStiffness, mu); }

void report(benchmark::State& state, const auto& sim, std::size_t timed_builds) {
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(kParticles) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["n_particles"] = kParticles;
  state.counters["threads"] = sim.threads();
  // list rebuilds per 1000 timed steps: shows that the timed windows are comparable
  state.counters["rebuilds_per_1000_steps"] =
      1000.0 * static_cast<double>(timed_builds) /
      static_cast<double>(state.iterations());
}

// Unsheared periodic gas, restarted every kWindow steps.
template <class Sim>
void run_periodic(benchmark::State& state, const Sim& initial) {
  Sim sim = initial;
  sim.set_threads(static_cast<int>(state.range(0)));
  int in_window = 0;
  std::size_t builds = 0;  // accumulated over the windows, restarts excluded
  for (auto _ : state) {
    if (in_window == kWindow) {
      state.PauseTiming();
      builds += sim.neighbours().n_builds() - initial.neighbours().n_builds();
      sim = initial;
      sim.set_threads(static_cast<int>(state.range(0)));
      in_window = 0;
      state.ResumeTiming();
    }
    sim.step();
    ++in_window;
  }
  sim.check_finite();
  builds += sim.neighbours().n_builds() - initial.neighbours().n_builds();
  report(state, sim, builds);
}

// Sheared cell: warm state cached per (kind, nu), timed from a copy.
template <class Sim>
void run_sheared(benchmark::State& state, const Sim& warm) {
  Sim sim = warm;
  sim.set_threads(static_cast<int>(state.range(0)));
  for (auto _ : state) sim.step();
  sim.check_finite();
  report(state, sim, sim.neighbours().n_builds() - warm.neighbours().n_builds());
}

template <class Sim>
const Sim& warmed(double nu, double mu, auto tangential) {
  static std::map<std::pair<double, double>, Sim> cache;
  auto it = cache.find({nu, mu});
  if (it == cache.end()) {
    Sim sim = make_sim<Sim>(nu, 1.0, tangential);
    const auto steps = static_cast<std::int64_t>(g_warmup_strain / sim.dt());
    for (std::int64_t s = 0; s < steps; ++s) sim.step();
    sim.check_finite();
    it = cache.emplace(std::make_pair(nu, mu), std::move(sim)).first;
  }
  return it->second;
}

void BM_PeriodicSmooth_nu030(benchmark::State& state) {
  static const Smooth initial = make_sim<Smooth>(0.3, 0.0, NoTangential{});
  run_periodic(state, initial);
}

void BM_PeriodicFriction_mu050_nu030(benchmark::State& state) {
  static const Frictional initial = make_sim<Frictional>(0.3, 0.0, friction(0.5));
  run_periodic(state, initial);
}

void BM_ShearSmooth_nu030(benchmark::State& state) {
  run_sheared(state, warmed<Smooth>(0.3, 0.0, NoTangential{}));
}

void BM_ShearSmooth_nu050(benchmark::State& state) {
  run_sheared(state, warmed<Smooth>(0.5, 0.0, NoTangential{}));
}

// The general kernel at mu = 0: the same trajectory physics as BM_ShearSmooth_nu030 (ft = 0 on
// every contact), but with tangential history, torque accumulation and rotation integration.
void BM_ShearGeneralKernelMu0_nu030(benchmark::State& state) {
  run_sheared(state, warmed<Frictional>(0.3, 0.0, friction(0.0)));
}

void BM_ShearFriction_mu050_nu030(benchmark::State& state) {
  run_sheared(state, warmed<Frictional>(0.3, 0.5, friction(0.5)));
}

void BM_ShearFriction_mu050_nu050(benchmark::State& state) {
  run_sheared(state, warmed<Frictional>(0.5, 0.5, friction(0.5)));
}

#define BAGNOLD_BENCH(fn) \
  BENCHMARK(fn)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond)

BAGNOLD_BENCH(BM_PeriodicSmooth_nu030);
BAGNOLD_BENCH(BM_PeriodicFriction_mu050_nu030);
BAGNOLD_BENCH(BM_ShearSmooth_nu030);
BAGNOLD_BENCH(BM_ShearSmooth_nu050);
BAGNOLD_BENCH(BM_ShearGeneralKernelMu0_nu030);
BAGNOLD_BENCH(BM_ShearFriction_mu050_nu030);
BAGNOLD_BENCH(BM_ShearFriction_mu050_nu050);

// What a threaded step pays to synchronise (thread_team.hpp; two fork-joins and a barrier per
// step): an empty job on the 2-member team, and one barrier inside a running job. Both follow the
// cache line round trip between the two vCPUs, which on this machine has been ~0.19 us at some
// times and ~0.46-0.51 us at others (PROFILE.md, session 6).
void BM_TeamForkJoin(benchmark::State& state) {
  ThreadTeam& team = thread_team(2);
  const auto empty = [](int) {};
  for (auto _ : state) team.run(empty);
}

void BM_TeamBarrier(benchmark::State& state) {
  ThreadTeam& team = thread_team(2);
  constexpr int kBarriers = 1000;
  const auto job = [&](int) {
    for (int i = 0; i < kBarriers; ++i) team.barrier();
  };
  for (auto _ : state) team.run(job);
  // seconds per barrier (the run's own fork-join adds 1/1000 of one)
  state.counters["s_per_barrier"] = benchmark::Counter(static_cast<double>(state.iterations()) * kBarriers,
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_TeamForkJoin)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TeamBarrier)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  // Our own flag first (Google Benchmark rejects unknown flags), then the library's.
  std::vector<char*> args;
  const std::string flag = "--warmup_strain=";
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind(flag, 0) == 0) {
      try {
        g_warmup_strain = std::stod(a.substr(flag.size()));
      } catch (const std::exception&) {
        g_warmup_strain = -1.0;
      }
      if (!(g_warmup_strain >= 0.0)) {
        std::fprintf(stderr, "bench_engine: %s: the warm-up strain must be a number >= 0\n", a.c_str());
        return 2;
      }
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
