#pragma once
// The loads on a scene's walls, sampled with the other measurements (on the same steps, from the
// same tally) and reduced to steady values for the summary. Kept apart from kSampleColumns,
// whose columns are fixed: a scene with walls gets its own time series, `/wall_timeseries` in the
// output (columns `time`, then per wall w `wall<w>_fx fy fz tx ty tz contacts`), and
// summary["walls"], one entry per wall with the time-averaged force on it and torque on it about
// its reference point, with block-averaged standard errors over the steady samples (the same
// transient rule as `steady`). Scene units (dimensional); x flow, y normal to a base, z vorticity.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "bagnold/contact_tally.hpp"
#include "bagnold/walls/wall_shape.hpp"

namespace bagnold {

struct WallSamples {
  static constexpr std::size_t kPerWall = 7;  ///< fx fy fz tx ty tz contacts
  std::size_t walls = 0;
  std::vector<double> rows;  ///< flat, width() values per sample

  std::size_t width() const { return 1 + kPerWall * walls; }
  std::size_t size() const { return walls ? rows.size() / width() : 0; }
  std::vector<std::string> columns() const;
  /// Append one sample: `time`, then the tally's wall loads (zero for a wall without contacts).
  void append(double time, const ContactTally<3>& tally);
  const double* row(std::size_t k) const { return rows.data() + k * width(); }

  /// summary["walls"]: per wall its shape, reference point, laws and steady loads over the
  /// samples from `first_kept` on.
  nlohmann::json summary(const std::vector<WallShape<3>>& shapes, const std::vector<std::string>& laws,
                         std::size_t first_kept) const;
};

}  // namespace bagnold
