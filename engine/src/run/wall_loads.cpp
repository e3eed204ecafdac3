#include "wall_loads.hpp"

#include <fmt/core.h>

#include "bagnold/stats/block_average.hpp"

namespace bagnold {

std::vector<std::string> WallSamples::columns() const {
  std::vector<std::string> out{"time"};
  for (std::size_t w = 0; w < walls; ++w) {
    for (const char* c : {"fx", "fy", "fz", "tx", "ty", "tz", "contacts"}) out.push_back(fmt::format("wall{}_{}", w, c));
  }
  return out;
}

void WallSamples::append(double time, const ContactTally<3>& tally) {
  rows.push_back(time);
  for (std::size_t w = 0; w < walls; ++w) {
    const WallLoad<3> load = w < tally.wall_loads.size() ? tally.wall_loads[w] : WallLoad<3>{};
    for (int d = 0; d < 3; ++d) rows.push_back(load.force[d]);
    for (int d = 0; d < 3; ++d) rows.push_back(load.torque[d]);
    rows.push_back(static_cast<double>(load.contacts));
  }
}

nlohmann::json WallSamples::summary(const std::vector<WallShape<3>>& shapes, const std::vector<std::string>& laws,
                                    std::size_t first_kept) const {
  nlohmann::json out = nlohmann::json::array();
  const std::size_t n = size();
  const std::size_t kept = n > first_kept ? n - first_kept : 0;
  for (std::size_t w = 0; w < walls; ++w) {
    const auto series = [&](std::size_t q) {
      std::vector<double> x(kept);
      for (std::size_t k = 0; k < kept; ++k) x[k] = row(first_kept + k)[1 + kPerWall * w + q];
      return x;
    };
    nlohmann::json mean = nlohmann::json::array(), err = nlohmann::json::array(), dof = nlohmann::json::array();
    for (std::size_t q = 0; q < kPerWall; ++q) {
      if (kept < 2) break;
      const BlockEstimate b = block_average(series(q));
      mean.push_back(b.mean);
      err.push_back(b.std_error);
      dof.push_back(b.dof);
    }
    const Vec3 ref = reference_point(shapes[w]);
    nlohmann::json j = {{"shape", std::holds_alternative<PlaneWall<3>>(shapes[w]) ? "plane" : "cylinder"},
                        {"reference_point", {ref[0], ref[1], ref[2]}},
                        {"laws", laws[w]},
                        {"n_samples", kept}};
    if (kept >= 2) {
      const auto part = [](const nlohmann::json& a, std::size_t lo, std::size_t hi) {
        nlohmann::json o = nlohmann::json::array();
        for (std::size_t q = lo; q < hi; ++q) o.push_back(a[q]);
        return o;
      };
      j["force"] = part(mean, 0, 3);
      j["force_stderr"] = part(err, 0, 3);
      j["force_dof"] = part(dof, 0, 3);
      j["torque"] = part(mean, 3, 6);
      j["torque_stderr"] = part(err, 3, 6);
      j["torque_dof"] = part(dof, 3, 6);
      j["contacts"] = mean[6];
      j["contacts_stderr"] = err[6];
    }
    out.push_back(j);
  }
  return out;
}

}  // namespace bagnold
