// The full engine loop (neighbour list + contact loop + velocity Verlet) on small systems with
// known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/none.hpp"
#include "bagnold/init/packing.hpp"
#include "bagnold/simulation.hpp"

using namespace bagnold;

namespace {

using LinearSmooth = Simulation<3, LinearSpringDashpot, NoTangential>;

// Two equal spheres approach head-on at relative speed 1 in an open box; returns e measured.
// `phase` in [0, 1) sets where within a time step the contact starts (the initial gap is
// (10 + phase) relative-displacements per step), because the dashpot force jumps at the two ends
// of a contact and the error depends on where those jumps fall between steps.
double head_on_restitution(double e, int steps_per_collision, double phase) {
  const LinearSpringDashpot law{1.0e5, e};
  const double tc = law.contact_time(0.5, 0.25, 1.0);
  const double dt = tc / steps_per_collision;
  const double gap = (10.0 + phase) * dt;  // relative speed 1
  Particles<3> p;
  p.add(Vec3(-0.5 - gap / 2, 0, 0), Vec3(0.5, 0, 0), 0.5, 1.0);
  p.add(Vec3(0.5 + gap / 2, 0, 0), Vec3(-0.5, 0, 0), 0.5, 1.0);
  const Box<3> box(Vec3(-10, -10, -10), Vec3(20, 20, 20), {false, false, false});
  LinearSmooth sim(p, box, law, {}, dt, 0.05);
  for (int s = 0; s < 3 * steps_per_collision + 20; ++s) sim.step();
  return sim.particles().v[1][0] - sim.particles().v[0][0];
}

struct PhaseStats {
  double mean = 0.0;   // mean relative error of e over contact-start phases
  double worst = 0.0;  // largest |relative error|
};

PhaseStats restitution_error(double e, int steps_per_collision) {
  PhaseStats st;
  const int k_max = 24;
  for (int k = 0; k < k_max; ++k) {
    const double err = head_on_restitution(e, steps_per_collision, (k + 0.5) / k_max) / e - 1.0;
    st.mean += err / k_max;
    st.worst = std::max(st.worst, std::abs(err));
  }
  return st;
}

TEST(Simulation, HeadOnCollisionRecoversRestitutionAtEveryContactPhase) {
  // Worst case over 24 contact-start phases; tolerance 0.5 % (the issue's). Measured worst:
  // e >= 0.6 meets it at the default dt = t_c/50 (e = 0.8: 5e-4); strongly damped contacts need
  // finer steps (e = 0.3: 4.9 % at t_c/50, 2.4 % at t_c/100, 1.3e-4 at t_c/200), which is why
  // collision scenes with low e set run.steps_per_collision higher.
  for (double e : {0.6, 0.8, 0.9, 1.0}) {
    EXPECT_LT(restitution_error(e, 50).worst, 0.005) << "e = " << e << " at t_c/50";
  }
  for (double e : {0.2, 0.4}) {
    EXPECT_LT(restitution_error(e, 400).worst, 0.005) << "e = " << e << " at t_c/400";
  }
}

TEST(Simulation, PhaseAveragedRestitutionErrorIsSecondOrderInTimeStep) {
  // Away from the rare phases where a contact end falls awkwardly between steps, evaluating the
  // dashpot at the predicted end-of-step velocity makes the error of e fall as dt^2 (plain
  // half-step evaluation is first order). Measured at e = 0.8: 1.3e-4 at t_c/100, 7.9e-6 at t_c/400.
  for (double e : {0.5, 0.8, 0.95}) {
    const double coarse = std::abs(restitution_error(e, 100).mean);
    const double fine = std::abs(restitution_error(e, 400).mean);
    const double order = std::log(coarse / fine) / std::log(4.0);
    EXPECT_GT(order, 1.7) << "e = " << e;
    EXPECT_LT(order, 2.3) << "e = " << e;
  }
}

struct Gas {
  Particles<3> p;
  Box<3> box;
};

Gas elastic_gas(int n, double nu, std::uint64_t seed) {
  const double L = std::cbrt(n * M_PI / 6.0 / nu);
  Gas g{{}, Box<3>(Vec3::Zero(), Vec3(L, L, L), {true, true, true})};
  const std::vector<double> radii(n, 0.5);
  const auto x = random_packing(radii, g.box, seed);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Vec3 mom = Vec3::Zero();
  std::vector<Vec3> v(n);
  for (int i = 0; i < n; ++i) {
    v[i] = Vec3(gauss(rng), gauss(rng), gauss(rng));
    mom += v[i];
  }
  for (int i = 0; i < n; ++i) g.p.add(x[i], v[i] - mom / n, 0.5, 1.0);
  return g;
}

double total_energy(const LinearSmooth& sim) {
  const auto& p = sim.particles();
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) e += 0.5 * p.mass[i] * p.v[i].squaredNorm();
  // elastic energy of the springs in contact
  const double k = sim.forces().normal_law().k();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double dist = sim.box().image(p.x[i] - p.x[j]).dr.norm();
      const double ov = p.radius[i] + p.radius[j] - dist;
      if (ov > 0) e += 0.5 * k * ov * ov;
    }
  }
  return e;
}

// RMS relative energy error of an elastic smooth gas at dt = t_c / n, sampled 5 times per t_c.
// (RMS rather than max: the kink of the force at contact onset makes single crossings erratic.)
double energy_error(std::uint64_t seed, int steps_per_collision, double duration) {
  Gas g = elastic_gas(100, 0.3, seed);
  const LinearSpringDashpot law{1.0e4, 1.0};
  const double dt = law.contact_time(0.5, 0.25, 1.0) / steps_per_collision;
  LinearSmooth sim(g.p, g.box, law, {}, dt, 0.1);
  const double e0 = total_energy(sim);
  double sum2 = 0.0;
  int count = 0;
  const auto steps = static_cast<int>(duration / dt);
  for (int s = 0; s < steps; ++s) {
    sim.step();
    if (s % (steps_per_collision / 5) == 0) {
      const double err = total_energy(sim) / e0 - 1.0;
      sum2 += err * err;
      ++count;
    }
  }
  return std::sqrt(sum2 / count);
}

TEST(Simulation, ElasticGasEnergyErrorIsSecondOrderInTimeStep) {
  // Summed over three seeds, so one unlucky grazing contact does not decide the order.
  // Measured: 2.2e-3 at t_c/25 and 7.3e-6 at t_c/400, order 2.06.
  double coarse = 0.0, fine = 0.0;
  for (std::uint64_t seed : {1, 2, 3}) {
    coarse += energy_error(seed, 25, 2.0);
    fine += energy_error(seed, 400, 2.0);
  }
  const double order = std::log(coarse / fine) / std::log(16.0);
  EXPECT_GT(order, 1.7) << "coarse " << coarse << " fine " << fine;
  EXPECT_LT(order, 2.4) << "coarse " << coarse << " fine " << fine;
}

TEST(Simulation, ElasticGasHasNoSystematicEnergyDriftOver1e5Steps) {
  // Default dt = t_c/50, four independent gases, 1e5 steps each. Each contact onset (the force's
  // kink at zero overlap) adds a small energy error of either sign, so a single run's error
  // wanders like a random walk; a systematic drift would push all runs the same way.
  // Measured (1 thread): worst |error| 1.5e-3; final errors of both signs.
  std::vector<double> final_err;
  double worst = 0.0;
  for (std::uint64_t seed : {5, 6, 7, 8}) {
    Gas g = elastic_gas(100, 0.3, seed);
    const LinearSpringDashpot law{1.0e4, 1.0};
    LinearSmooth sim(g.p, g.box, law, {}, law.contact_time(0.5, 0.25, 1.0) / 50, 0.1);
    const double e0 = total_energy(sim);
    for (int s = 1; s <= 100000; ++s) {
      sim.step();
      if (s % 5000 == 0) worst = std::max(worst, std::abs(total_energy(sim) / e0 - 1.0));
    }
    final_err.push_back(total_energy(sim) / e0 - 1.0);
  }
  double mean = 0.0, var = 0.0;
  for (double x : final_err) mean += x / final_err.size();
  for (double x : final_err) var += (x - mean) * (x - mean) / (final_err.size() - 1);
  const double se = std::sqrt(var / final_err.size());
  EXPECT_LT(worst, 3e-3) << "energy error bound at the default time step";
  EXPECT_LT(std::abs(mean), 3.0 * se + 1e-5) << "mean final error " << mean << " +- " << se;
}

// 150 inelastic smooth spheres at nu = 0.3 in simple shear (gamma_dot = 1), streaming profile
// added to the gas's fluctuations, dt = t_c/50, skin 0.1.
LinearSmooth sheared_gas(std::uint64_t seed) {
  Gas g = elastic_gas(150, 0.3, seed);
  g.box.set_shear_rate(1.0);
  for (std::size_t i = 0; i < g.p.size(); ++i) g.p.v[i] += g.box.streaming_velocity(g.p.x[i]);
  const LinearSpringDashpot law{1.0e4, 0.8};
  LinearSmooth sim(g.p, g.box, law, {}, law.contact_time(0.5, 0.25, 1.0) / 50, 0.1);
  return sim;
}

TEST(Simulation, ShearedGasConservesFluctuationMomentum) {
  LinearSmooth sim = sheared_gas(4);
  for (int s = 0; s < 20000; ++s) sim.step();
  Vec3 mom = Vec3::Zero();
  double scale = 0.0;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 c = p.v[i] - sim.box().streaming_velocity(p.x[i]);
    mom += p.mass[i] * c;
    scale += p.mass[i] * c.norm();
  }
  // Contact forces cancel pairwise and a Lees-Edwards crossing leaves C unchanged, so the
  // fluctuation momentum stays at its initial zero up to rounding.
  EXPECT_LT(mom.norm(), 1e-9 * scale);
  EXPECT_GT(sim.box().offset_unwrapped(), 0.0);
  EXPECT_GT(sim.neighbours().n_builds(), 1u);
}

TEST(Simulation, ResultsDoNotDependOnParticleOrder) {
  Gas g = elastic_gas(80, 0.35, 2);
  const LinearSpringDashpot law{1.0e4, 0.7};
  const double dt = law.contact_time(0.5, 0.25, 1.0) / 50;
  Particles<3> shuffled = g.p;
  std::vector<std::size_t> order(g.p.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(1);
  std::shuffle(order.begin(), order.end(), rng);
  shuffled.permute(order);
  LinearSmooth a(g.p, g.box, law, {}, dt, 0.1), b(shuffled, g.box, law, {}, dt, 0.1);
  for (int s = 0; s < 2000; ++s) {
    a.step();
    b.step();
  }
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];  // slot k of b holds particle id i
    ASSERT_EQ(b.particles().id[k], static_cast<std::int64_t>(i));
    // summation order differs, so agreement is to rounding amplified by the chaotic dynamics
    EXPECT_NEAR((a.particles().x[i] - b.particles().x[k]).norm(), 0.0, 1e-6);
  }
}

}  // namespace

// The contact loop applies the image shift each listed pair got at the list build
// (NeighbourList::shift), refreshed only when a particle is re-inserted through a face or the
// Lees-Edwards offset wraps by L_x. Invariant: after every step each stored shift is the nearest
// image, i.e. what the list would compute from scratch; and the forces equal the all-pairs ones
// (checked every 250 steps: this also tests the skin rule, a missed pair would differ).
TEST(Simulation, StoredPairImagesStayTheNearestImageThroughWrapsAndOffsetWraps) {
  LinearSmooth sim = sheared_gas(7);
  const double lx = sim.box().length()[0];
  int offset_wraps = 0, mismatches = 0, force_mismatches = 0;
  double last_offset = sim.box().offset();
  const auto forces_differ = [&sim]() {
    Particles<3> listed = sim.particles(), ref = sim.particles();
    auto forces = sim.forces();
    forces.compute<false>(listed, sim.box(), sim.neighbours(), sim.dt());
    forces.compute_all_pairs_reference(ref, sim.box(), sim.dt());
    int bad = 0;
    for (std::size_t i = 0; i < ref.size(); ++i)
      for (int d = 0; d < 3; ++d) bad += listed.f[i][d] != ref.f[i][d];
    return bad;
  };
  for (int s = 0; s < 6000; ++s) {
    sim.step();
    if (s % 250 == 0) force_mismatches += forces_differ();
    if (sim.box().offset() < last_offset) ++offset_wraps;
    last_offset = sim.box().offset();
    const auto& nl = sim.neighbours();
    const auto& p = sim.particles();
    for (std::size_t k = 0; k < nl.n_pairs(); ++k) {
      mismatches += !(sim.box().nearest_shift(p.x[nl.owner[k]], p.x[nl.partner[k]]) == nl.shift[k]);
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GE(offset_wraps, 2) << "the run must cross offset wraps to test them (L_x = " << lx << ")";
  // the particles crossed the faces many times: the list was refreshed for re-inserted particles
  EXPECT_GT(sim.box().offset_unwrapped(), 2.0 * lx);

  EXPECT_EQ(force_mismatches + forces_differ(), 0) << "list forces differ from the all-pairs ones";
}
