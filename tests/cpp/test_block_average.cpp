#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "bagnold/stats/block_average.hpp"

using namespace bagnold;

namespace {

// Stationary AR(1): x_{n+1} = phi x_n + sqrt(1 - phi^2) xi, unit variance, x_0 ~ N(0, 1).
// Integrated correlation time tau_int = (1 + phi) / (2 (1 - phi)) samples.
std::vector<double> ar1(double phi, std::size_t n, std::mt19937_64& rng) {
  std::normal_distribution<double> xi(0.0, 1.0);
  std::vector<double> x(n);
  x[0] = xi(rng);
  const double a = std::sqrt(1.0 - phi * phi);
  for (std::size_t i = 1; i < n; ++i) x[i] = phi * x[i - 1] + a * xi(rng);
  return x;
}

double phi_for_tau(double tau_int) { return (2.0 * tau_int - 1.0) / (2.0 * tau_int + 1.0); }

// Exact sd of the mean of n unit-variance AR(1) samples: Var = (1 + 2 sum_k (1 - k/n) phi^k) / n.
double ar1_true_se(double phi, std::size_t n) {
  double s = 1.0, p = 1.0;
  for (std::size_t k = 1; k < n; ++k) {
    p *= phi;
    s += 2.0 * (1.0 - static_cast<double>(k) / static_cast<double>(n)) * p;
  }
  return std::sqrt(s / static_cast<double>(n));
}

struct Replicas {
  double rms_se_over_true = 0.0;  ///< sqrt(mean SE^2) / exact sd of the mean
  double t_coverage = 0.0;        ///< fraction with |mean - 0| < t(dof) SE at the 2-sigma level
  double plateau_fraction = 0.0;
};

// Student-t quantiles at the two-sided probability of +-2 sigma (0.9545), from
// scipy.stats.t.ppf(0.97725, dof); the series below all end at n_L = 4 blocks (dof 3) or,
// for the 2^16 ones, also dof 3 (65536 / 16384).
double t_quantile_2sigma(double dof) {
  if (dof == 3.0) return 3.3068;
  ADD_FAILURE() << "no t quantile tabulated for dof " << dof;
  return 2.0;
}

Replicas replicas(double phi, std::size_t n, std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double true_se = ar1_true_se(phi, n);
  double se2 = 0.0;
  std::size_t covered = 0, plateaus = 0;
  for (std::size_t r = 0; r < count; ++r) {
    const BlockEstimate b = block_average(ar1(phi, n, rng));
    se2 += b.std_error * b.std_error;
    if (std::abs(b.mean) < t_quantile_2sigma(b.dof) * b.std_error) ++covered;
    if (b.plateau) ++plateaus;
  }
  const double c = static_cast<double>(count);
  return {std::sqrt(se2 / c) / true_se, covered / c, plateaus / c};
}

}  // namespace

TEST(BlockAverage, ShortCorrelatedSeriesIsCoveredAtTheStatedLevel) {
  // tau_int = 100 samples in N = 4096: ~20 independent samples, like T* in our runs (~10-12,
  // reports/statistics/STDERR_CALIBRATION.md). 1000 replicas: the binomial sd of a coverage near
  // 0.954 is 0.0066, so 3 sd below nominal is 0.934. Measured with the Python mirror
  // (engine/bench/stderr_estimators.py engine_rule, 4000 replicas): t-coverage 0.988,
  // rms SE / true SE 1.16. The former rule (FP plateau, min_blocks 16, z = 2) gave coverage 0.84
  // and rms SE / true 0.75 here, so both assertions fail with it; an SE scaled by 0.8 gives
  // rms 0.93 (fails the lower bound), by 1.5 gives 1.75 (fails the upper bound).
  const Replicas r = replicas(phi_for_tau(100.0), 4096, 1000, 20261214);
  EXPECT_GE(r.t_coverage, 0.934);
  // 0.95: the SE must not be small (sd of this 1000-replica rms ratio is ~0.015); 1.35: the
  // measured 1.16 plus the conservatism the header states (up to ~1.3 at short tau).
  EXPECT_GE(r.rms_se_over_true, 0.95);
  EXPECT_LE(r.rms_se_over_true, 1.35);
}

TEST(BlockAverage, LongSeriesIsConservativeNotSmall) {
  // phi = 0.9 (tau_int 9.5) and white noise in N = 2^16: the correlation time is short compared
  // with the 16384-sample blocks, where the rule is conservative by design (header: mirror
  // measured rms SE / true 1.25 and 1.21 over 300 replicas). 100 replicas: sd of the rms ratio
  // ~0.05 (SE^2 has 3 dof), so [0.95, 1.45] is the measured values -6 / +4 sd.
  for (const double phi : {0.9, 0.0}) {
    const Replicas r = replicas(phi, std::size_t{1} << 16, 100, 77);
    EXPECT_GE(r.rms_se_over_true, 0.95) << "phi " << phi;
    EXPECT_LE(r.rms_se_over_true, 1.45) << "phi " << phi;
    EXPECT_GE(r.t_coverage, 0.954 - 3.0 * 0.021) << "phi " << phi;  // binomial sd over 100: 0.021
  }
}

TEST(BlockAverage, PlateauFlagSeparatesShortAndLongCorrelation) {
  // Mirror, 400 replicas: plateau true for 79 % of white-noise series and 28 % at phi = 0.999
  // (tau_int ~1000 = N/4). Over 200 replicas the binomial sd is <= 0.035; the bounds are ~3 sd
  // inside the measured values.
  EXPECT_GE(replicas(0.0, 4096, 200, 5).plateau_fraction, 0.65);
  EXPECT_LE(replicas(0.999, 4096, 200, 6).plateau_fraction, 0.45);
}

TEST(BlockAverage, ReportsTheLastLevelAndItsDof) {
  std::mt19937_64 rng(3);
  const auto x = ar1(0.5, 10000, rng);
  const BlockEstimate b = block_average(x);
  // Last level with >= 4 blocks: 10000 / 2^11 = 4.88 -> 4 blocks of 2048.
  EXPECT_EQ(b.block_size, 2048u);
  EXPECT_EQ(b.n_blocks, 4u);
  EXPECT_EQ(b.dof, 3.0);
  // Never below the SE of the level before it (9 blocks of 1024, scaled to all 10000 samples by
  // 9216 / 10000), the floor of the rule.
  EXPECT_GE(b.std_error, b.se_by_level[10] * std::sqrt(9216.0 / 10000.0));
  const BlockEstimate c = block_average(x, 16);
  EXPECT_EQ(c.n_blocks, 19u);  // 10000 / 512
  EXPECT_EQ(c.dof, 18.0);
}

TEST(BlockAverage, ConstantSeriesHasZeroError) {
  const std::vector<double> x(1000, 0.1);
  const BlockEstimate b = block_average(x);
  EXPECT_EQ(b.std_error, 0.0);
  EXPECT_EQ(b.mean, 0.1);
  EXPECT_TRUE(b.plateau);
  EXPECT_EQ(b.n_blocks, 7u);  // 1000 -> 500 -> ... -> 7 blocks of 128
  EXPECT_EQ(b.block_size, 128u);
}

TEST(BlockAverage, ShortInputGivesFiniteErrorWithoutPlateau) {
  std::mt19937_64 rng(3);
  // 31 < 2 * 16 samples: only level 0 has >= 16 blocks, nothing to extrapolate from.
  const auto x = ar1(0.5, 31, rng);
  const BlockEstimate b = block_average(x, 16);
  EXPECT_FALSE(b.plateau);
  EXPECT_TRUE(std::isfinite(b.std_error));
  EXPECT_GT(b.std_error, 0.0);
  EXPECT_EQ(b.block_size, 1u);
  EXPECT_EQ(b.n_blocks, 31u);
  EXPECT_EQ(b.dof, 30.0);
  EXPECT_DOUBLE_EQ(b.std_error, b.se_by_level[0]);
  // 7 < 2 * 4 samples with the default, and fewer samples than min_blocks: still level 0, flagged.
  for (const std::size_t n : {7u, 3u}) {
    const BlockEstimate c = block_average(std::span(x).first(n));
    EXPECT_FALSE(c.plateau) << n;
    EXPECT_TRUE(std::isfinite(c.std_error)) << n;
    EXPECT_EQ(c.n_blocks, n);
    EXPECT_DOUBLE_EQ(c.std_error, c.se_by_level[0]) << n;
  }
}

TEST(BlockAverage, RejectsUnusableInput) {
  const std::vector<double> one{1.0};
  EXPECT_THROW(block_average(one), std::invalid_argument);
  EXPECT_THROW(block_average(std::vector<double>{}), std::invalid_argument);
  const std::vector<double> two{1.0, 2.0};
  EXPECT_THROW(block_average(two, 1), std::invalid_argument);
  std::vector<double> bad(100, 1.0);
  bad[42] = std::numeric_limits<double>::quiet_NaN();
  try {
    block_average(bad);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 42"), std::string::npos) << e.what();
  }
}

TEST(FirstIndexAfter, DropsSamplesBeforeTheTransient) {
  const std::vector<double> strain{0.0, 5.0, 10.0, 19.99, 20.0, 25.0};
  EXPECT_EQ(first_index_after(strain, 20.0), 4u);
  EXPECT_EQ(first_index_after(strain, 0.0), 0u);
  EXPECT_EQ(first_index_after(strain, 100.0), strain.size());
  EXPECT_EQ(first_index_after(std::vector<double>{}, 1.0), 0u);
  const std::vector<double> backwards{0.0, 2.0, 1.0};
  EXPECT_THROW(first_index_after(backwards, 1.0), std::invalid_argument);
}
