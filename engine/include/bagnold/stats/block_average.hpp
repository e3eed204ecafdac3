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
// n_l B_l samples, and without it 4 blocks overstate SE^2 by up to 20 % (9812 samples: 8192
// used). Through the points (1/B, SE^2) of levels L-1 and L, (*) is a straight
// line; its intercept a = 2 SE_L^2 - SE_{L-1}^2 = SE^2 (1 - tau/N) and slope give
//     tau = B_L (SE_L^2 - SE_{L-1}^2) / a,   SE^2 = a / (1 - tau/N)   (tau/N capped at 1/2),
// (tau is not reported: when tau << B_L it is noise times B_L),
// floored at SE_{L-1}^2 (a blocked SE can only be too small, and a noisy SE_L can make a tiny).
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
// Calibration (reports/statistics/STDERR_CALIBRATION.md; engine/bench/stderr_calibration.py):
//   estimator          AR(1) N = 9812, tau 1 / 50 / 400 / 1000 samples:     48 seeds, bagnold_scaling base scene:
//                      rms SE / true SE; coverage of +-t SE (nominal .954)  sd(seed means) / rms SE, 95 % CI
//   former FP plateau  0.98 / 0.91 / 0.64 / 0.45;  .97 / .92 / .82 / .71     S 1.56 [1.24,1.87]  P 1.91 [1.53,2.30]
//                                                                           T* 2.04 [1.63,2.45] N1/p 1.34 [1.07,1.61]
//   this rule          1.32 / 1.28 / 1.22 / 0.91;  1.0 / 1.0 / .98 / .94     S 0.97 [0.78,1.17]  P 1.02 [0.82,1.23]
//                                                                           T* 1.05 [0.84,1.26] N1/p 0.98 [0.78,1.17]
// It is conservative (SE ~1.3 x too large) when the correlation time is short compared with the
// run, the price of using the longest blocks everywhere.
#include <cstddef>
#include <span>
#include <vector>

namespace bagnold {

struct BlockEstimate {
  double mean = 0.0;          ///< mean of all samples
  double std_error = 0.0;     ///< extrapolated standard error of `mean` (rule above)
  std::size_t block_size = 1; ///< samples per block at the last level used (2^L)
  std::size_t n_blocks = 0;   ///< blocks at the last level used (n_L)
  bool plateau = false;       ///< true if the extrapolation is a first-order correction (rule above)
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
