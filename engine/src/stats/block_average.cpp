#include "bagnold/stats/block_average.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/core.h>

namespace bagnold {
namespace {

struct Level {
  std::size_t n_blocks;
  double se;
};

// Naive SE of the mean of `x` (n >= 2), two-pass for accuracy.
double naive_se(const std::vector<double>& x) {
  const double n = static_cast<double>(x.size());
  double sum = 0.0;
  for (double v : x) sum += v;
  const double mean = sum / n;
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / (n * (n - 1.0)));
}

}  // namespace

BlockEstimate block_average(std::span<const double> samples, std::size_t min_blocks) {
  if (min_blocks < 2)
    throw std::invalid_argument(
        fmt::format("block_average: min_blocks = {} is not allowed; it must be >= 2", min_blocks));
  if (samples.size() < 2)
    throw std::invalid_argument(fmt::format(
        "block_average: {} sample(s) given; a standard error needs at least 2", samples.size()));
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (!std::isfinite(samples[i]))
      throw std::invalid_argument(
          fmt::format("block_average: sample {} is {}; all samples must be finite", i, samples[i]));

  // Working on x - x[0] keeps a constant series exactly constant (SE exactly 0) and avoids
  // cancellation when the fluctuations are small compared with the mean.
  const double shift = samples[0];
  std::vector<double> x(samples.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    x[i] = samples[i] - shift;
    sum += x[i];
  }

  BlockEstimate out;
  out.mean = shift + sum / static_cast<double>(x.size());

  std::vector<Level> levels;
  while (x.size() >= 2) {
    const double se = naive_se(x);
    levels.push_back({x.size(), se});
    out.se_by_level.push_back(se);
    const std::size_t half = x.size() / 2;
    for (std::size_t i = 0; i < half; ++i) x[i] = 0.5 * (x[2 * i] + x[2 * i + 1]);
    x.resize(half);
  }

  // Levels are ordered by decreasing n_blocks, so the eligible ones are a prefix.
  std::size_t last = 0;
  while (last + 1 < levels.size() && levels[last + 1].n_blocks >= min_blocks) ++last;
  out.block_size = std::size_t{1} << last;
  out.n_blocks = levels[last].n_blocks;
  out.dof = static_cast<double>(levels[last].n_blocks) - 1.0;
  if (last == 0 || levels[last].n_blocks < min_blocks) {
    // Nothing to extrapolate from (last == 0 here): the naive SE, flagged.
    out.std_error = levels[0].se;
    out.plateau = false;
    return out;
  }

  // Level l averages only n_l 2^l of the N samples (trailing ones dropped), so its SE^2 is that
  // of a mean over n_l 2^l samples: scaled by n_l 2^l / N (>= 4/5 at the last level, whose
  // n_L is 4..7) to refer to the mean of all N.
  const double n = static_cast<double>(samples.size());
  auto full_se2 = [&](std::size_t l) {
    const double used =
        static_cast<double>(levels[l].n_blocks) * static_cast<double>(std::size_t{1} << l);
    return levels[l].se * levels[l].se * used / n;
  };
  const double se2_long = full_se2(last);
  const double se2_short = full_se2(last - 1);
  const double b_long = static_cast<double>(out.block_size);
  const double intercept = 2.0 * se2_long - se2_short;
  double se2 = se2_short;
  if (intercept > 0.0) {
    const double tau = std::max(0.0, b_long * (se2_long - se2_short) / intercept);
    se2 = std::max(se2_short, intercept / std::max(1.0 - tau / n, 0.5));
  }
  out.std_error = std::sqrt(se2);
  // The extrapolation at most doubles the variance of level L-1 (a constant series, SE exactly 0,
  // passes trivially).
  out.plateau = se2 <= 2.0 * se2_short;
  return out;
}

std::size_t first_index_after(std::span<const double> strain, double transient) {
  for (std::size_t i = 1; i < strain.size(); ++i)
    if (strain[i] < strain[i - 1])
      throw std::invalid_argument(fmt::format(
          "first_index_after: strain[{}] = {} < strain[{}] = {}; strain must be non-decreasing", i,
          strain[i], i - 1, strain[i - 1]));
  return static_cast<std::size_t>(
      std::lower_bound(strain.begin(), strain.end(), transient) - strain.begin());
}

}  // namespace bagnold
