// Threads: forces agree across thread counts to rounding; a run with a given thread count is
// bit-reproducible.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/tangential_spring.hpp"
#include "bagnold/init/packing.hpp"
#include "bagnold/run/health_check.hpp"
#include "bagnold/run/shear_observables.hpp"
#include "bagnold/simulation.hpp"

using namespace bagnold;

namespace {

using Sim = Simulation<3, LinearSpringDashpot, TangentialSpring>;

// layered: slots sorted by y (as particles.order = "layers"), so each thread's pairs write only
// part of the slot range (ContactForces clears and adds only that part of its buffer)
Sim make(int threads, bool layered = false) {
  const int n = 400;
  const double L = std::cbrt(n * M_PI / 6.0 / 0.5);
  Box<3> box(Vec3::Zero(), Vec3(L, L, L), {true, true, true});
  box.set_shear_rate(1.0);
  const std::vector<double> radii(n, 0.5);
  auto x = random_packing(radii, box, 3);
  if (layered) std::sort(x.begin(), x.end(), [](const Vec3& a, const Vec3& b) { return a[1] < b[1]; });
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 0.5);
  Particles<3> p;
  for (int i = 0; i < n; ++i) p.add(x[i], box.streaming_velocity(x[i]) + Vec3(g(rng), g(rng), g(rng)), 0.5, 1.0);
  Sim sim(p, box, LinearSpringDashpot{1e5, 0.7}, TangentialSpring::from_normal_stiffness(1e5, 0.5), 2e-4, 0.1);
  sim.set_threads(threads);
  return sim;
}

TEST(Threads, TwoThreadsAgreeWithOneToRoundingOverShortRuns) {
  for (const bool layered : {false, true}) {
    Sim one = make(1, layered), two = make(2, layered), three = make(3, layered);
    for (int s = 0; s < 200; ++s) {
      one.step();
      two.step();
      three.step();
    }
    double worst = 0.0, worst_w = 0.0;
    for (std::size_t i = 0; i < one.particles().size(); ++i) {
      for (const Sim* other : {&two, &three}) {
        worst = std::max(worst, (one.particles().v[i] - other->particles().v[i]).norm());
        worst_w = std::max(worst_w, (one.particles().w[i] - other->particles().w[i]).norm());
      }
    }
    // Only the order of summing a particle's contact forces differs: differences stay at rounding
    // level over 200 steps (chaos amplifies them later, which is why runs agree only statistically).
    EXPECT_LT(worst, 1e-9) << (layered ? "layered" : "random") << " slot order";
    EXPECT_LT(worst_w, 1e-9) << (layered ? "layered" : "random") << " slot order";
  }
}

TEST(Threads, SameThreadCountIsBitReproducible) {
  Sim a = make(2), b = make(2);
  for (int s = 0; s < 500; ++s) {
    a.step();
    b.step();
  }
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    ASSERT_EQ(a.particles().x[i], b.particles().x[i]);
    ASSERT_EQ(a.particles().w[i], b.particles().w[i]);
  }
}

// The check and sample passes of `bagnold run` on 1, 2 and 3 threads (reduce_blocks): the same
// slots named (the first non-finite one, the first of the fastest), sums equal to rounding.
TEST(Threads, StateScanAndSampleAgreeAcrossThreadCounts) {
  Sim sim = make(1);
  ContactTally<3> tally;
  for (int s = 0; s < 50; ++s) sim.step(s == 49 ? &tally : nullptr);
  Particles<3> p = sim.particles();
  const StateScan one = scan_state(p, sim.box(), 1);
  const ShearSample sample_one = ShearSample::measure(p, sim.box(), tally, sim.time(), {}, 1);
  for (const int threads : {2, 3}) {
    const StateScan s = scan_state(p, sim.box(), threads);
    EXPECT_TRUE(s.finite);
    EXPECT_EQ(s.fastest_slot, one.fastest_slot) << threads << " threads";
    EXPECT_EQ(s.fastest_speed, one.fastest_speed) << threads << " threads";
    EXPECT_NEAR(s.kinetic_energy, one.kinetic_energy, 1e-12 * one.kinetic_energy) << threads << " threads";
    const ShearSample sample = ShearSample::measure(p, sim.box(), tally, sim.time(), {}, threads);
    for (std::size_t k = 0; k < kSampleColumns.size(); ++k) {
      EXPECT_NEAR(sample.values[k], sample_one.values[k], 1e-12 * (1.0 + std::abs(sample_one.values[k])))
          << kSampleColumns[k] << ", " << threads << " threads";
    }
  }
  // the fastest particle copied to a later slot (in the last block): the earlier slot is named
  p.v[p.size() - 1] = p.v[one.fastest_slot];
  p.x[p.size() - 1] = p.x[one.fastest_slot];
  for (const int threads : {1, 2, 3}) EXPECT_EQ(scan_state(p, sim.box(), threads).fastest_slot, one.fastest_slot);
  // two non-finite particles in different blocks: the first is named
  p.v[p.size() - 2][0] = std::numeric_limits<double>::quiet_NaN();
  p.x[p.size() / 2 - 1][2] = std::numeric_limits<double>::infinity();
  for (const int threads : {1, 2, 3}) {
    const StateScan s = scan_state(p, sim.box(), threads);
    EXPECT_FALSE(s.finite);
    EXPECT_EQ(s.bad_slot, p.size() / 2 - 1) << threads << " threads";
  }
}

}  // namespace
