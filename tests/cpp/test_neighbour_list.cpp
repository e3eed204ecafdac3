// The fast path (cell list -> Verlet list -> contact loop) against the all-pairs reference,
// including across periodic and Lees-Edwards faces at several offsets.
#include <gtest/gtest.h>

#include <random>

#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/none.hpp"
#include "bagnold/contact_forces.hpp"
#include "bagnold/neighbour_list.hpp"

using namespace bagnold;

namespace {

// Random, heavily overlapping configuration (dense: many contacts, many across the faces).
Particles<3> random_particles(int n, const Box<3>& box, std::uint64_t seed, bool polydisperse) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles<3> p;
  for (int i = 0; i < n; ++i) {
    Vec3 x;
    for (int d = 0; d < 3; ++d) x[d] = box.lo()[d] + u(rng) * box.length()[d];
    const Vec3 v(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    const double r = polydisperse ? 0.35 + 0.3 * u(rng) : 0.5;
    p.add(x, v, r, 1.0 + u(rng));
  }
  return p;
}

void expect_same_forces(const Particles<3>& a, const Particles<3>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(a.f[i][d], b.f[i][d], 1e-9 * (1.0 + std::abs(b.f[i][d]))) << "particle " << i;
    }
  }
}

struct Case {
  double offset_fraction;  // Lees-Edwards offset as a fraction of L_x
  bool polydisperse;
  Vec3 length;
};

class FastVersusAllPairs : public ::testing::TestWithParam<Case> {};

TEST_P(FastVersusAllPairs, SameForcesOnRandomDenseConfiguration) {
  const Case cs = GetParam();
  Box<3> box(Vec3(-1.0, 2.0, 0.5), cs.length, {true, true, true});
  box.set_shear_rate(0.7);
  box.set_offset_unwrapped(cs.offset_fraction * cs.length[0] / 1.0);
  Particles<3> p = random_particles(300, box, 42, cs.polydisperse);
  ContactForces<3, LinearSpringDashpot, NoTangential> forces(LinearSpringDashpot{1000.0, 0.8}, {});
  NeighbourList<3> nl(0.3);
  nl.build(p, box);
  forces.on_rebuild(nl);
  Particles<3> ref = p;
  forces.compute<false>(p, box, nl, 1e-3);
  forces.compute_all_pairs_reference(ref, box, 1e-3);
  expect_same_forces(p, ref);

  // Every listed pair is unique: a duplicate would double a force (ESPResSo issue 2051).
  for (std::size_t i = 0; i + 1 < nl.row_start.size(); ++i) {
    for (auto k = nl.row_start[i]; k + 1 < nl.row_start[i + 1]; ++k) {
      EXPECT_LT(nl.partner[k], nl.partner[k + 1]);
    }
  }
  // Each pair's image comes from its stencil entry: it must be the nearest image.
  int wrong_images = 0;
  for (std::size_t k = 0; k < nl.n_pairs(); ++k) {
    wrong_images += !(box.nearest_shift(p.x[nl.owner[k]], p.x[nl.partner[k]]) == nl.shift[k]);
  }
  EXPECT_EQ(wrong_images, 0);

  // Built on 2 or 3 threads (blocks of rows joined in order): exactly the same list.
  for (int threads : {2, 3}) {
    NeighbourList<3> par(0.3);
    par.set_threads(threads);
    par.build(p, box);
    EXPECT_EQ(par.row_start, nl.row_start) << threads << " threads";
    EXPECT_EQ(par.partner, nl.partner) << threads << " threads";
    EXPECT_EQ(par.owner, nl.owner) << threads << " threads";
    EXPECT_EQ(par.active, nl.active) << threads << " threads";
    EXPECT_TRUE(par.shift == nl.shift) << threads << " threads";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Offsets, FastVersusAllPairs,
    ::testing::Values(Case{0.0, false, Vec3(7, 7, 7)}, Case{0.5, false, Vec3(7, 7, 7)},
                      Case{0.999999, false, Vec3(7, 7, 7)}, Case{0.3141, true, Vec3(7, 7, 7)},
                      // few cells per side: a stencil sees one cell through several images
                      Case{0.37, false, Vec3(2.7, 2.8, 2.9)}, Case{0.5, true, Vec3(9, 3.35, 4.1)}));

TEST(NeighbourList, RefusesBoxSmallerThanTwiceTheCutoff) {
  Box<3> box(Vec3::Zero(), Vec3(1.5, 5, 5), {true, true, true});
  Particles<3> p;
  p.add(Vec3(0.5, 0.5, 0.5), Vec3::Zero(), 0.5, 1.0);
  p.add(Vec3(1.0, 2.5, 2.5), Vec3::Zero(), 0.5, 1.0);
  NeighbourList<3> nl(0.1);
  try {
    nl.build(p, box);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("box side x"), std::string::npos) << e.what();
  }
}

TEST(NeighbourList, CarryOverKeepsDataWithItsPair) {
  Box<3> box(Vec3::Zero(), Vec3(6, 6, 6), {true, true, true});
  Particles<3> p = random_particles(120, box, 7, false);
  NeighbourList<3> nl(0.4);
  nl.build(p, box);
  std::vector<std::uint64_t> tag(nl.n_pairs());
  for (std::size_t i = 0; i + 1 < nl.row_start.size(); ++i)
    for (auto k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) tag[k] = i * 100000 + nl.partner[k];
  // move a few particles so the list changes, then rebuild
  for (std::size_t i = 0; i < p.size(); i += 3) p.x[i] += Vec3(0.3, -0.2, 0.1);
  for (std::size_t i = 0; i < p.size(); ++i) box.wrap(p.x[i], p.v[i]);
  nl.build(p, box);
  nl.carry_over(tag);
  std::size_t kept = 0;
  for (std::size_t i = 0; i + 1 < nl.row_start.size(); ++i)
    for (auto k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
      if (tag[k] != 0) {
        EXPECT_EQ(tag[k], i * 100000 + nl.partner[k]);
        ++kept;
      }
    }
  EXPECT_GT(kept, 0u);
}

}  // namespace
