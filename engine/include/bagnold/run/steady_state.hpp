#pragma once
// Steady-state averages of a run's samples, with block-averaged standard errors.
//
// Transient rule: samples taken before `transient` (strain for sheared runs, time otherwise) are
// discarded (stats/block_average.hpp, first_index_after). Every average below is over the same
// kept samples. Linear quantities (S = -p_xy, P = tr p / 3, T*, ...) are block-averaged directly.
// Ratios R = <a>/<b> (N1/p, Txx/Tyy, ...) are ratios of means, with the standard error of the
// linearised series a_t - R b_t divided by |<b>| (the delta method applied blockwise), so that
// noisy instantaneous denominators do not bias them.
#include <map>
#include <span>
#include <string>
#include <vector>

#include "bagnold/run/shear_observables.hpp"

namespace bagnold {

struct SteadyValue {
  double mean = 0.0;
  double std_error = 0.0;
  std::size_t block_size = 0;
  std::size_t n_blocks = 0;
  bool plateau = false;
  /// Effective degrees of freedom of std_error^2 (stats/block_average.hpp): a "within z standard
  /// errors" verdict should use the Student-t quantile with this many. 0 = not a statistical
  /// estimate (e.g. a maximum), where std_error is 0.
  double dof = 0.0;
};

struct SteadyState {
  std::size_t first_kept = 0;      ///< index of the first sample kept
  std::size_t n_kept = 0;
  std::map<std::string, SteadyValue> values;
};

/// `axis` is the column used for the transient rule ("strain" or "time").
SteadyState steady_state(std::span<const ShearSample> samples, const std::string& axis, double transient);

}  // namespace bagnold
