// Depth profiles (measure/depth_profile.hpp): each field integrates to its bulk sum, the kinetic
// stress is taken about the local mean velocity, and the kernel and its segment integral are
// what their formulas say.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "bagnold/measure/depth_profile.hpp"

namespace bagnold {
namespace {

// The cells' sum times dy (the grid covers every cutoff).
template <class F>
double integrate(const DepthGrid& g, F f) {
  double sum = 0.0;
  for (std::size_t k = 0; k < g.n; ++k) sum += f(k);
  return sum * g.dy;
}

// w = 0.2, cutoff 5w, dy = w/8 over [-2, 12]: the grid of the chute experiments, a little finer
const GaussianKernel1D kKernel(0.2, 1.0);
const DepthGrid kGrid{-2.0, 0.025, 561};

TEST(GaussianKernel1D, IntegratesToOneAndMatchesItsFormula) {
  EXPECT_NEAR(integrate(kGrid, [](std::size_t k) { return kKernel.cell_weight(kGrid.lo(k), kGrid.hi(k), 3.0); }), 1.0,
              1e-14);
  // sampled at points, the cutoff's jump costs O(jump dy): why the profiles hold cell averages
  EXPECT_GT(std::abs(integrate(kGrid, [](std::size_t k) { return kKernel.weight(kGrid.y(k) - 3.0); }) - 1.0), 1e-8);
  const double w = 0.2, z = std::sqrt(2.0 * std::numbers::pi) * w * std::erf(1.0 / (std::sqrt(2.0) * w));
  EXPECT_DOUBLE_EQ(kKernel.weight(0.1), std::exp(-0.125) / z);
  EXPECT_EQ(kKernel.weight(1.0), 0.0);
  EXPECT_EQ(kKernel.cumulative(-1.5), 0.0);
  EXPECT_EQ(kKernel.cumulative(1.5), 1.0);
  EXPECT_DOUBLE_EQ(kKernel.cumulative(0.0), 0.5);
}

TEST(GaussianKernel1D, SegmentIsTheKernelAveragedAlongTheSegment) {
  // against a 20 000-point midpoint rule along the segment
  for (const auto [a, b, y] : {std::tuple{1.0, 1.9, 1.4}, std::tuple{2.0, 1.3, 1.0}, std::tuple{0.5, 0.9, 1.6}}) {
    double avg = 0.0;
    const int m = 20000;
    for (int s = 0; s < m; ++s) avg += kKernel.weight(y - (a + (s + 0.5) / m * (b - a)));
    EXPECT_NEAR(kKernel.segment(a, b, y), avg / m, 1e-8) << a << " " << b << " " << y;
  }
  // a segment shorter than the cancellation guard (1e-6 w) is its midpoint, to the O(span^2) terms
  EXPECT_NEAR(kKernel.segment(1.0, 1.0 + 1e-9, 1.1), kKernel.weight(0.1 - 5e-10), 1e-12);
  EXPECT_NEAR(kKernel.segment(1.0, 1.0 + 1e-5, 1.1), kKernel.weight(0.1 - 5e-6), 1e-8);
}

TEST(GaussianKernel1D, CellAveragesAreTheKernelAveragedOverTheCell) {
  const double lo = 1.30, hi = 1.325;
  double w = 0.0, s = 0.0, s_short = 0.0;
  const int m = 20000;
  for (int q = 0; q < m; ++q) {
    const double y = lo + (q + 0.5) / m * (hi - lo);
    w += kKernel.weight(y - 1.2);
    s += kKernel.segment(0.9, 1.6, y);
    s_short += kKernel.segment(1.2, 1.2 + 1e-6, y);
  }
  EXPECT_NEAR(kKernel.cell_weight(lo, hi, 1.2), w / m, 1e-9);
  EXPECT_NEAR(kKernel.cell_segment(lo, hi, 0.9, 1.6), s / m, 1e-9);
  EXPECT_NEAR(kKernel.cell_segment(lo, hi, 1.6, 0.9), s / m, 1e-9);        // either direction
  EXPECT_NEAR(kKernel.cell_segment(lo, hi, 1.2, 1.2 + 1e-6), s_short / m, 1e-9);  // the short-segment branch
  EXPECT_NEAR(kKernel.cell_segment(lo, hi, 1.2, 1.2 + 1e-3), kKernel.cell_weight(lo, hi, 1.2005), 1e-5);
  EXPECT_NEAR(integrate(kGrid, [](std::size_t k) { return kKernel.cell_segment(kGrid.lo(k), kGrid.hi(k), 2.0, 3.5); }),
              1.0, 1e-13);
}

struct Scene {
  std::vector<double> y, m, vol;
  std::vector<Eigen::Vector3d> v;
};

Scene random_layer(std::uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 10.0), g(-1.0, 1.0);
  Scene s;
  for (int i = 0; i < n; ++i) {
    s.y.push_back(u(rng));
    s.m.push_back(1.0 + 0.5 * g(rng));
    s.vol.push_back(std::numbers::pi / 6.0);
    s.v.emplace_back(2.0 + s.y.back() + g(rng), g(rng), 0.3 * g(rng));
  }
  return s;
}

TEST(DepthProfile, MassMomentumAndVolumeIntegrateToTheirTotalsPerArea) {
  const Scene s = random_layer(1, 300);
  DepthProfileAccumulator acc(kGrid, kKernel);
  double mass = 0.0, volume = 0.0;
  Eigen::Vector3d momentum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < s.y.size(); ++i) {
    acc.add_particle(s.y[i], s.m[i], s.vol[i], s.v[i]);
    mass += s.m[i];
    volume += s.vol[i];
    momentum += s.m[i] * s.v[i];
  }
  const double area = 20.0 * 10.0;
  const DepthProfile p = acc.finish(area);
  EXPECT_NEAR(integrate(kGrid, [&](std::size_t k) { return p.rho[k]; }), mass / area, 1e-12 * mass / area);
  EXPECT_NEAR(integrate(kGrid, [&](std::size_t k) { return p.nu[k]; }), volume / area, 1e-12 * volume / area);
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(integrate(kGrid, [&](std::size_t k) { return p.rho[k] * p.velocity[k][d]; }), momentum[d] / area,
                1e-12 * momentum.norm() / area);
  }
}

TEST(DepthProfile, KineticStressIsTakenAboutTheLocalMeanVelocity) {
  // A layer moving as one body has no kinetic stress anywhere: V(y) is its velocity, and the
  // second moment about it vanishes to rounding (about a fixed streaming profile it would not).
  const Scene s = random_layer(2, 200);
  DepthProfileAccumulator acc(kGrid, kKernel);
  const Eigen::Vector3d u(3.0, -0.5, 1.0);
  for (std::size_t i = 0; i < s.y.size(); ++i) acc.add_particle(s.y[i], s.m[i], s.vol[i], u);
  const DepthProfile p = acc.finish(1.0);
  for (std::size_t k = 0; k < kGrid.n; ++k) {
    EXPECT_LT(p.kinetic_stress[k].cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, p.rho[k] * u.squaredNorm())) << k;
    EXPECT_LT(p.temperature[k], 1e-12);
    if (p.rho[k] > 1e-6) EXPECT_NEAR((p.velocity[k] - u).norm(), 0.0, 1e-12);
  }
  // two particles at one height, velocities +-c along x: T = c^2 / 3 there
  DepthProfileAccumulator two(kGrid, kKernel);
  two.add_particle(5.0, 1.0, 1.0, Eigen::Vector3d(1.5, 0.0, 0.0));
  two.add_particle(5.0, 1.0, 1.0, Eigen::Vector3d(-1.5, 0.0, 0.0));
  const DepthProfile q = two.finish(1.0);
  const std::size_t at5 = 280;  // the cell centred on y = -2 + 280 * 0.025 = 5
  EXPECT_NEAR(q.temperature[at5], 0.75, 1e-12);
  EXPECT_NEAR(q.kinetic_stress[at5](0, 0), 2.25 * q.rho[at5], 1e-12);
}

TEST(DepthProfile, ContactStressIntegratesToTheBulkVirialPerArea) {
  // int sigma_c dy = sum r (x) f / A: the profile holds exactly the bulk contact stress times the
  // height (the Walton 1988 virial of ARCHITECTURE.md), whatever the segments' orientation
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(1.0, 9.0), g(-1.0, 1.0);
  DepthProfileAccumulator acc(kGrid, kKernel);
  Eigen::Matrix3d virial = Eigen::Matrix3d::Zero();
  for (int c = 0; c < 400; ++c) {
    const double yi = u(rng);
    const Eigen::Vector3d r(g(rng), g(rng), g(rng));
    const Eigen::Vector3d f(g(rng), 2.0 * g(rng), g(rng));
    acc.add_contact(yi, yi - r[1], r, f);  // the partner at x_i - r
    virial += r * f.transpose();
  }
  acc.add_contact(0.5, 0.0, Eigen::Vector3d(0.0, 0.5, 0.0), Eigen::Vector3d(0.2, 3.0, 0.0));  // on a floor at y = 0
  virial += Eigen::Vector3d(0.0, 0.5, 0.0) * Eigen::Vector3d(0.2, 3.0, 0.0).transpose();
  const double area = 4.0;
  const DepthProfile p = acc.finish(area);
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(integrate(kGrid, [&](std::size_t k) { return p.contact_stress[k](a, b); }), virial(a, b) / area,
                  1e-12 * virial.norm()) << a << b;
    }
  }
}

TEST(DepthProfile, AStaticColumnCarriesItsWeightLinearlyWithDepth) {
  // A vertical chain of touching unit spheres resting on a floor under g: contact i-(i+1) carries
  // the weight of the spheres above it. The coarse-grained sigma_yy between centres is then the
  // weight above that height per area: the momentum balance d sigma_yy / dy = -rho g that the
  // chute experiments score, here exactly (away from the ends, where the kernel is cut by the
  // floor and the free top).
  const int n = 10;
  const double g = 1.0, m = 1.0, area = 1.0;
  DepthProfileAccumulator acc(DepthGrid{-1.0, 0.01, 1301}, kKernel);
  for (int i = 0; i < n; ++i) acc.add_particle(0.5 + i, m, 1.0, Eigen::Vector3d::Zero());
  acc.add_contact(0.5, 0.0, Eigen::Vector3d(0.0, 0.5, 0.0), Eigen::Vector3d(0.0, n * m * g, 0.0));  // floor
  for (int i = 1; i < n; ++i) {
    // sphere i (upper) on sphere i-1: r = x_i - x_{i-1} = +1 y, force on i upward = weight above
    acc.add_contact(0.5 + i, 0.5 + i - 1, Eigen::Vector3d(0.0, 1.0, 0.0), Eigen::Vector3d(0.0, (n - i) * m * g, 0.0));
  }
  const DepthProfile p = acc.finish(area);
  // midway between centres three segments reach (cutoff 5w = 1 d): their weights at y sum to 1
  // (a telescoping sum of the cumulative kernel) and the loads are linear in the segment, so
  // sigma_yy there is the middle contact's load exactly, to rounding
  for (int i = 2; i < n - 2; ++i) {
    const std::size_t k = static_cast<std::size_t>(std::lround((i + 1.0) / 0.01));  // y = i (between i-1 and i)
    EXPECT_NEAR(p.contact_stress[k](1, 1), (n - i) * m * g / area, 1e-12 * n) << i;
  }
  // and integrated over the column, the total weight times the mean height of the load
  double total = 0.0;
  for (std::size_t k = 0; k < 1301; ++k) total += p.contact_stress[k](1, 1) * 0.01;
  EXPECT_NEAR(total, (0.5 * n + 0.5 * n * (n - 1)) * m * g / area, 1e-9);
}

}  // namespace
}  // namespace bagnold
