#include "depth_profiles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bagnold {

namespace {

// The box's y extent and a cutoff beyond each end: a sphere sunk into a sparse base spreads its
// mass below the box's bottom, and all of it must land on the grid (mass is conserved exactly).
DepthGrid grid_over(const Box<3>& box, double spacing, double cutoff) {
  const double lo = box.lo()[1] - cutoff, hi = box.lo()[1] + box.length()[1] + cutoff;
  const auto n = static_cast<std::size_t>(std::ceil((hi - lo) / spacing));
  return {lo + 0.5 * spacing, spacing, n};
}

// One quantity of a (time-summed) profile, bin by bin.
using Quantity = double (*)(const DepthProfile&, std::size_t);

struct Named {
  const char* name;
  const char* units;
  Quantity get;
};

double total(const DepthProfile& p, std::size_t k, int a, int b) {
  return p.kinetic_stress[k](a, b) + p.contact_stress[k](a, b);
}

// x flow, y normal to the base (the depth), z across; stresses are momentum flux, positive in
// compression, component (a, b) = r_a f_b as the bulk tally's p_ab (ARCHITECTURE.md)
constexpr Named kQuantities[] = {
    {"nu", "1", [](const DepthProfile& p, std::size_t k) { return p.nu[k]; }},
    {"rho", "mass/length^3", [](const DepthProfile& p, std::size_t k) { return p.rho[k]; }},
    {"u_x", "length/time", [](const DepthProfile& p, std::size_t k) { return p.velocity[k][0]; }},
    {"u_y", "length/time", [](const DepthProfile& p, std::size_t k) { return p.velocity[k][1]; }},
    {"u_z", "length/time", [](const DepthProfile& p, std::size_t k) { return p.velocity[k][2]; }},
    {"T", "length^2/time^2", [](const DepthProfile& p, std::size_t k) { return p.temperature[k]; }},
    {"sigma_xx", "mass/(length time^2)", [](const DepthProfile& p, std::size_t k) { return total(p, k, 0, 0); }},
    {"sigma_yy", "mass/(length time^2)", [](const DepthProfile& p, std::size_t k) { return total(p, k, 1, 1); }},
    {"sigma_zz", "mass/(length time^2)", [](const DepthProfile& p, std::size_t k) { return total(p, k, 2, 2); }},
    {"sigma_xy", "mass/(length time^2)", [](const DepthProfile& p, std::size_t k) { return total(p, k, 0, 1); }},
    {"sigma_yx", "mass/(length time^2)", [](const DepthProfile& p, std::size_t k) { return total(p, k, 1, 0); }},
    {"sigma_yy_contact", "mass/(length time^2)",
     [](const DepthProfile& p, std::size_t k) { return p.contact_stress[k](1, 1); }},
    {"sigma_yx_contact", "mass/(length time^2)",
     [](const DepthProfile& p, std::size_t k) { return p.contact_stress[k](1, 0); }},
};

}  // namespace

DepthProfiles::DepthProfiles(const SceneConfig& sc, const Box<3>& box, std::int64_t steady_samples)
    : grid_(grid_over(box, sc.profile.spacing * sc.reference_diameter(), sc.profile.cutoff * sc.reference_diameter())),
      kernel_(sc.profile.width * sc.reference_diameter(), sc.profile.cutoff * sc.reference_diameter()),
      area_(box.length()[0] * box.length()[2]),
      expected_(std::max<std::int64_t>(1, steady_samples)) {
  const std::int64_t b = std::clamp<std::int64_t>(sc.profile.batches, 1, expected_);
  batches_.assign(static_cast<std::size_t>(b), DepthProfileAccumulator(grid_, kernel_));
  batch_samples_.assign(static_cast<std::size_t>(b), 0);
}

void DepthProfiles::add(const Particles<3>& p, const ContactTally<3>& tally, double time) {
  // consecutive samples fill the batches in turn, equal shares of the expected count
  const auto b = static_cast<std::size_t>(
      std::min<std::int64_t>(static_cast<std::int64_t>(batches_.size()) - 1,
                             samples_ * static_cast<std::int64_t>(batches_.size()) / expected_));
  DepthProfileAccumulator& acc = batches_[b];
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    const double r = p.radius[i];
    acc.add_particle(p.x[i][1], p.mass[i], 4.0 / 3.0 * std::numbers::pi * r * r * r, p.v[i]);
  }
  for (const auto& c : tally.contacts_kept) acc.add_contact(c.y_i, c.y_other, c.r, c.f);
  ++batch_samples_[b];
  if (samples_ == 0) first_ = time;
  last_ = time;
  ++samples_;
}

std::vector<DepthProfiles::Field> DepthProfiles::fields() const {
  DepthProfileAccumulator all(grid_, kernel_);
  std::vector<DepthProfile> per_batch;
  std::int64_t used = 0;
  for (std::size_t b = 0; b < batches_.size(); ++b) {
    if (batch_samples_[b] == 0) continue;
    all.add(batches_[b]);
    per_batch.push_back(batches_[b].finish(area_ * static_cast<double>(batch_samples_[b])));
    used += batch_samples_[b];
  }
  const DepthProfile mean = all.finish(area_ * static_cast<double>(std::max<std::int64_t>(1, used)));
  const double nb = static_cast<double>(per_batch.size());
  std::vector<Field> out;
  for (const Named& q : kQuantities) {
    Field f{q.name, q.units, std::vector<double>(grid_.n), std::vector<double>(grid_.n, 0.0)};
    for (std::size_t k = 0; k < grid_.n; ++k) {
      f.value[k] = q.get(mean, k);
      if (per_batch.size() < 2) continue;
      double m = 0.0, s2 = 0.0;
      for (const auto& pb : per_batch) m += q.get(pb, k);
      m /= nb;
      for (const auto& pb : per_batch) s2 += (q.get(pb, k) - m) * (q.get(pb, k) - m);
      f.error[k] = std::sqrt(s2 / (nb - 1.0) / nb);
    }
    out.push_back(std::move(f));
  }
  return out;
}

void DepthProfiles::write(H5File& h5) const {
  if (samples_ == 0) return;
  std::vector<double> y(grid_.n);
  for (std::size_t k = 0; k < grid_.n; ++k) y[k] = grid_.y(k);
  const double dof = static_cast<double>(std::count_if(batch_samples_.begin(), batch_samples_.end(),
                                                       [](std::int64_t n) { return n > 0; })) - 1.0;
  const double window[2] = {first_, last_};
  for (const Field& f : fields()) {
    const std::string g = "/profiles/" + f.name;
    h5.write_dataset(g + "/y", y, {grid_.n});
    h5.write_dataset(g + "/value", f.value, {grid_.n});
    if (dof >= 1.0) {
      h5.write_dataset(g + "/stderr", f.error, {grid_.n});
      h5.write_double_attribute(g, "dof", dof);
    }
    h5.write_string_attribute(g, "coordinate", "y");
    h5.write_string_attribute(g, "coordinate_units", "scene length");
    h5.write_string_attribute(g, "units", f.units);
    h5.write_double_attribute(g, "kernel_width", kernel_.width());
    h5.write_double_attribute(g, "kernel_cutoff", kernel_.cutoff());
    h5.write_doubles_attribute(g, "window", window);
  }
}

nlohmann::json DepthProfiles::summary() const {
  nlohmann::json names = nlohmann::json::array();
  for (const Named& q : kQuantities) names.push_back(q.name);
  return {{"names", names},          {"bins", grid_.n},      {"spacing", grid_.dy},
          {"kernel_width", kernel_.width()}, {"kernel_cutoff", kernel_.cutoff()},
          {"samples", samples_},     {"batches", batches_.size()}, {"window", {first_, last_}}};
}

}  // namespace bagnold
