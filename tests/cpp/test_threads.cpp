// OpenMP: forces agree across thread counts to rounding; a run with a given thread count is
// bit-reproducible.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/tangential_spring.hpp"
#include "bagnold/init/packing.hpp"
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

}  // namespace
