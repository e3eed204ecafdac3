// The pruned neighbour list (neighbour_list.hpp): the contact loop visits only the active pairs,
// so the prune rule must never leave a touching pair out, and pruning must not change a
// trajectory at all (the touching pairs are visited in list order either way).
#include <gtest/gtest.h>

#include <random>

#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/tangential_spring.hpp"
#include "bagnold/init/packing.hpp"
#include "bagnold/simulation.hpp"

using namespace bagnold;

namespace {

using Sim = Simulation<3, LinearSpringDashpot, TangentialSpring>;

// 300 frictional spheres at nu = 0.5 in simple shear (gamma_dot = 1): dense, so many listed pairs
// sit just outside contact, and sheared, so pairs meet through the Lees-Edwards faces.
Sim dense_sheared(double prune_fraction) {
  const int n = 300;
  const double L = std::cbrt(n * M_PI / 6.0 / 0.5);
  Box<3> box(Vec3::Zero(), Vec3(L, L, L), {true, true, true});
  box.set_shear_rate(1.0);
  const std::vector<double> radii(n, 0.5);
  const auto x = random_packing(radii, box, 5);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.5);
  Particles<3> p;
  for (int i = 0; i < n; ++i) p.add(x[i], box.streaming_velocity(x[i]) + Vec3(g(rng), g(rng), g(rng)), 0.5, 1.0);
  const LinearSpringDashpot normal{1e5, 0.8};
  Sim sim(p, box, normal, TangentialSpring::from_normal_stiffness(normal.k(), 0.5),
          normal.contact_time(0.25, 0.25, 1.0) / 50, 0.1);
  sim.set_prune_fraction(prune_fraction);
  return sim;
}

// Touching pairs by brute force (nearest image), and how many of them the active list holds.
struct TouchCount {
  int touching = 0, active_touching = 0;
};

TouchCount count_touching(const Sim& sim) {
  const auto& p = sim.particles();
  const auto& nl = sim.neighbours();
  TouchCount c;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.radius[i] + p.radius[j];
      c.touching += sim.box().image(p.x[i] - p.x[j]).r2 < reach * reach;
    }
  }
  for (std::uint32_t k : nl.active) {
    const std::uint32_t i = nl.owner[k], j = nl.partner[k];
    const double reach = p.radius[i] + p.radius[j];
    c.active_touching += sim.box().image(p.x[i] - p.x[j]).r2 < reach * reach;
  }
  return c;
}

TEST(Pruning, ActivePairsHoldEveryTouchingPairAtEveryStep) {
  Sim sim = dense_sheared(NeighbourList<3>::kPruneFraction);
  int missed = 0, worst_step = -1;
  long touching = 0;
  for (int s = 0; s < 3000; ++s) {
    sim.step();
    const TouchCount c = count_touching(sim);
    touching += c.touching;
    if (c.active_touching != c.touching && worst_step < 0) worst_step = s;
    missed += c.touching - c.active_touching;
  }
  EXPECT_EQ(missed, 0) << "first at step " << worst_step;
  // the test means something only if the list was pruned between builds, pairs were dropped,
  // and contacts happened
  const auto& nl = sim.neighbours();
  EXPECT_GT(nl.n_prunes(), 2 * nl.n_builds());
  EXPECT_LT(nl.n_active(), nl.n_pairs());
  EXPECT_GT(touching, 3000);
}

TEST(Pruning, DoesNotChangeAFrictionalTrajectory) {
  // Prune fraction 1 keeps every pair within the full skin active (the list as it was before
  // pruning); the default and a very small fraction (a prune nearly every step) must give
  // bit-identical states, tangential springs included.
  Sim whole = dense_sheared(1.0), pruned = dense_sheared(NeighbourList<3>::kPruneFraction),
      tiny = dense_sheared(0.005);
  for (int s = 0; s < 2000; ++s) {
    whole.step();
    pruned.step();
    tiny.step();
  }
  EXPECT_LT(pruned.neighbours().n_active(), whole.neighbours().n_active());
  for (std::size_t i = 0; i < whole.particles().size(); ++i) {
    ASSERT_EQ(whole.particles().x[i], pruned.particles().x[i]) << "slot " << i;
    ASSERT_EQ(whole.particles().w[i], pruned.particles().w[i]) << "slot " << i;
    ASSERT_EQ(whole.particles().x[i], tiny.particles().x[i]) << "slot " << i;
    ASSERT_EQ(whole.particles().v[i], tiny.particles().v[i]) << "slot " << i;
  }
}

TEST(Pruning, RejectsAPruneFractionOutsideZeroToOne) {
  NeighbourList<3> nl(0.1);
  EXPECT_THROW(nl.set_prune_fraction(0.0), std::invalid_argument);
  EXPECT_THROW(nl.set_prune_fraction(1.5), std::invalid_argument);
  EXPECT_NO_THROW(nl.set_prune_fraction(1.0));
}

}  // namespace
