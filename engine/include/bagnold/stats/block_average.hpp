#pragma once
// Mean and standard error of a correlated time series: blocking (H. Flyvbjerg and H. G. Petersen,
// J. Chem. Phys. 91, 461 (1989)) extrapolated to infinite block length.
//
// Level 0 is the series itself; level l+1 averages neighbouring pairs of level l (a trailing odd
// sample is dropped), so level l holds n_l = floor(N / 2^l) blocks of B_l = 2^l samples. At every
// level with n_l >= 2 the naive standard error of the mean is
//     SE_l = sqrt( sum_i (b_i - mean_l)^2 / (n_l (n_l - 1)) ).
// For blocks much longer than an exponential correlation time tau (in samples) its expectation is
//     E[SE_l^2] = SE^2 (1 - tau / B_l - tau / N)                                           (*)
// (the tau/B_l term is the correlation inside a block, tau/N the mean subtracted), so a blocked
// SE approaches the true SE only as 1/B. Our runs keep ~10^4 samples and T* has tau ~ 400-600
// samples (~10 independent samples per run): no level with 16 or more blocks is long enough,
// and the former rule (first level agreeing with the next two within their own uncertainty,
// min_blocks = 16) stated SEs 1.6-2.0 times too small (table below).
//
// Rule: L is the last level with n_L >= min_blocks blocks (default 4; its blocks are the longest
// that still give an SE). SE_l^2 there is scaled by n_l B_l / N: a level averages only the first
// n_l B_l samples, and without it the last level overstates SE^2 by up to 25 % (9812 samples:
// 8192 used, 20 %). Through the points (1/B, SE^2) of levels L-1 and L, (*) is a straight
// line; its intercept a = 2 SE_L^2 - SE_{L-1}^2 = SE^2 (1 - tau/N) and slope give
//     tau = B_L (SE_L^2 - SE_{L-1}^2) / a,   SE^2 = a / (1 - tau/N)   (tau/N capped at 1/2),
// floored at SE_{L-1}^2 (a blocked SE can only be too small in expectation, and a noisy SE_L
// makes a <= 0 for a quarter of white-noise series). tau is not reported: when tau << B_L it is
// noise times B_L.
// The result is as noisy as level L: dof = n_L - 1 effective degrees of freedom of SE^2, so a
// verdict "within z SE" must use the Student-t quantile with dof degrees of freedom (3-6 for
// min_blocks = 4); the seed spread of SE^2 measured 3-5 dof on the real runs below.
// plateau is true when the extrapolated SE^2 is at most twice SE_{L-1}^2, i.e. the first-order
// correction did not carry the estimate; false means the series is probably too short compared
// with its correlation time. It is a weak flag (the 4-block level is noisy): measured true for
// 73-79 % of AR(1) series with tau << N, 28 % with tau = N/4 (it only annotates a verdict).
// Short input: N < 2 min_blocks leaves no level L-1, so the SE is the naive level-0 SE (blind to
// correlations), dof = N - 1, plateau = false. N < 2 throws std::invalid_argument, as do
// non-finite samples and min_blocks < 2.
//
// Calibration (reports/statistics/STDERR_CALIBRATION.md; engine/bench/stderr_calibration.py).
// AR(1), N = 9812, tau_int = 1 / 50 / 400 / 1000 samples, 1000 replicas: rms SE / true SE, and
// coverage of |mean - mu| < k SE (nominal 0.954; k = 2 for the former rule, t(dof) for this one).
// Seed ensembles: sd(seed means) / rms stated SE with its 95 % chi^2 interval, for S, P, T*, N1/p;
// "base" = bagnold_scaling base scene (48 seeds, nu 0.3, strain 30), "dense" = fig2 nu 0.5
// (24 seeds, strain 100, tau(T*) ~ 220 samples, ~90 independent samples per run).
//   former rule  AR(1) rms 0.98 / 0.91 / 0.66 / 0.45, coverage .954 / .926 / .796 / .598
//                base  1.56 [1.24,1.87]  1.91 [1.53,2.30]  2.04 [1.63,2.45]  1.34 [1.07,1.61]
//                dense 1.06 [0.76,1.37]  1.03 [0.74,1.33]  1.09 [0.78,1.41]  1.22 [0.87,1.57]
//   this rule    AR(1) rms 1.23 / 1.22 / 1.11 / 0.88, coverage .994 / .991 / .977 / .951
//                base  1.05 [0.84,1.27]  1.10 [0.88,1.32]  1.14 [0.91,1.37]  1.05 [0.84,1.26]
//                dense 0.71 [0.51,0.91]  0.71 [0.51,0.91]  0.76 [0.54,0.97]  0.83 [0.59,1.07]
// The price of always using the longest blocks: when the run is long compared with its
// correlation time the SE is conservative (1.2-1.4 x too large: without the floor and the
// tau/N factor the 4-block intercept is unbiased, 0.98 on white noise, but often negative),
// where the former rule was right.
#include <cstddef>
#include <span>
#include <vector>

namespace bagnold {

struct BlockEstimate {
  double mean = 0.0;          ///< mean of all samples
  double std_error = 0.0;     ///< extrapolated standard error of `mean` (rule above)
  std::size_t block_size = 1; ///< samples per block at the last level used (2^L)
  std::size_t n_blocks = 0;   ///< blocks at the last level used (n_L)
  bool plateau = false;       ///< false if the extrapolation carried the estimate (rule above)
  std::vector<double> se_by_level;  ///< naive SE_l (unscaled) for every level with >= 2 blocks
  double dof = 0.0;           ///< effective degrees of freedom of std_error^2 (n_L - 1)
};

/// Blocking estimate of the mean and its standard error; rule in the header comment.
BlockEstimate block_average(std::span<const double> samples, std::size_t min_blocks = 4);

/// Transient-discard rule shared by every average of a run: samples taken at strain < transient
/// are dropped. Returns the index of the first kept sample (strain.size() if none is kept);
/// `strain` must be non-decreasing (it is a time axis), else std::invalid_argument.
std::size_t first_index_after(std::span<const double> strain, double transient);

}  // namespace bagnold
