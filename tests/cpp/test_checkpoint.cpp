// A run stopped and continued from its checkpoint matches an uninterrupted run bit for bit
// (sheared, frictional, with history-carrying laws; and a pile on frictional walls of their own
// material, whose sparse wall history must come back), and a checkpoint from other laws is refused.
#include <gtest/gtest.h>

#include <random>

#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/tangential_spring.hpp"
#include "bagnold/contact/walton_braun.hpp"
#include "bagnold/init/packing.hpp"
#include "bagnold/simulation.hpp"

using namespace bagnold;

namespace {

template <class Normal>
void expect_bit_identical_restart(const Normal& normal) {
  const int n = 150;
  const double L = std::cbrt(n * M_PI / 6.0 / 0.45);
  Box<3> box(Vec3::Zero(), Vec3(L, L, L), {true, true, true});
  box.set_shear_rate(1.0);
  const std::vector<double> radii(n, 0.5);
  const auto x = random_packing(radii, box, 21);
  std::mt19937_64 rng(21);
  std::normal_distribution<double> g(0.0, 0.3);
  Particles<3> p;
  for (int i = 0; i < n; ++i) p.add(x[i], box.streaming_velocity(x[i]) + Vec3(g(rng), g(rng), g(rng)), 0.5, 1.0);
  const TangentialSpring tang = TangentialSpring::from_normal_stiffness(1e5, 0.5);
  const double dt = 2e-4;
  using Sim = Simulation<3, Normal, TangentialSpring>;

  Sim straight(p, box, normal, tang, dt, 0.1);
  for (int s = 0; s < 6000; ++s) straight.step();

  Sim first(p, box, normal, tang, dt, 0.1);
  for (int s = 0; s < 3000; ++s) first.step();
  const Checkpoint<3> cp = first.checkpoint();
  ASSERT_GT(cp.pair_i.size(), 0u) << "the test needs contacts with history at the checkpoint";
  Sim resumed(RestoreTag{}, cp, box, normal, tang, dt, 0.1);
  for (int s = 0; s < 3000; ++s) resumed.step();

  ASSERT_EQ(resumed.steps(), straight.steps());
  EXPECT_EQ(resumed.box().offset_unwrapped(), straight.box().offset_unwrapped());
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      ASSERT_EQ(resumed.particles().x[i][d], straight.particles().x[i][d]) << "particle " << i;
      ASSERT_EQ(resumed.particles().v[i][d], straight.particles().v[i][d]) << "particle " << i;
      ASSERT_EQ(resumed.particles().w[i][d], straight.particles().w[i][d]) << "particle " << i;
    }
  }
}

TEST(Checkpoint, LinearFrictionalShearRestartsBitIdentically) {
  expect_bit_identical_restart(LinearSpringDashpot{1e5, 0.8});
}

TEST(Checkpoint, WaltonBraunFrictionalShearRestartsBitIdentically) {
  expect_bit_identical_restart(WaltonBraun::from_restitution(1e5, 0.8));
}

TEST(Checkpoint, PileOnFrictionalWallsRestartsBitIdentically) {
  using Normal = WaltonBraun;
  using Sim = Simulation<3, Normal, TangentialSpring>;
  const Normal normal = WaltonBraun::from_restitution(1e5, 0.8);
  const TangentialSpring tang = TangentialSpring::from_normal_stiffness(1e5, 0.5);
  // x periodic; a floor of another material (stiffer, more dissipative, less friction) and two
  // glass-like side walls across z, one sliding
  Box<3> box(Vec3::Zero(), Vec3(6.0, 20.0, 4.0), {true, false, false});
  const Sim::Walls walls{
      {PlaneWall<3>{Vec3::Zero(), Vec3::UnitY(), Vec3::Zero()}, WaltonBraun::from_restitution(2e5, 0.6),
       TangentialSpring::from_normal_stiffness(2e5, 0.3)},
      {PlaneWall<3>{Vec3::Zero(), Vec3::UnitZ(), Vec3(0.5, 0.0, 0.0)}, normal, tang},
      {PlaneWall<3>{Vec3(0.0, 0.0, 4.0), -Vec3::UnitZ(), Vec3::Zero()}, normal, tang}};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles<3> p;
  for (int ix = 0; ix < 5; ++ix)
    for (int iy = 0; iy < 3; ++iy)
      for (int iz = 0; iz < 3; ++iz)
        p.add(Vec3(0.6 + 1.15 * ix, 0.6 + 1.1 * iy, 0.55 + 1.45 * iz), Vec3(u(rng), u(rng), 2 * u(rng)), 0.5, 0.52);
  const Vec3 g(3.0, -50.0, 0.0);
  const double dt = 1e-4;
  // checkpoint at the first step after 1500 with side-wall contacts (they come and go)
  Sim first(p, box, normal, tang, dt, 0.1, g, walls);
  int steps = 0;
  while (steps < 1500 || (first.wall_forces().history(1).empty() && first.wall_forces().history(2).empty())) {
    first.step();
    ASSERT_LT(++steps, 30000) << "no side-wall contact";
  }
  const Checkpoint<3> cp = first.checkpoint();
  Sim straight(p, box, normal, tang, dt, 0.1, g, walls);
  for (int s = 0; s < steps + 3000; ++s) straight.step();
  std::vector<int> per_wall(3, 0);
  for (auto w : cp.wall_index) ++per_wall[w];
  ASSERT_GT(per_wall[0], 0) << "the test needs floor contacts with history at the checkpoint";
  ASSERT_GT(per_wall[1] + per_wall[2], 0) << "the test needs side-wall contacts at the checkpoint";
  Sim resumed(RestoreTag{}, cp, box, normal, tang, dt, 0.1, g, walls);
  for (int s = 0; s < 3000; ++s) resumed.step();
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(resumed.particles().x[i], straight.particles().x[i]) << "particle " << i;
    ASSERT_EQ(resumed.particles().v[i], straight.particles().v[i]) << "particle " << i;
    ASSERT_EQ(resumed.particles().w[i], straight.particles().w[i]) << "particle " << i;
  }
  EXPECT_THROW(Sim(RestoreTag{}, cp, box, normal, tang, dt, 0.1, g, std::vector<WallShape<3>>{}), std::invalid_argument)
      << "a checkpoint with wall contacts restored into a simulation without those walls";
}

}  // namespace
