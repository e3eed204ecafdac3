#include "bagnold/run/health_check.hpp"

#include "bagnold/parallel.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace bagnold {

const char* to_string(HealthStop s) {
  switch (s) {
    case HealthStop::non_finite: return "non_finite";
    case HealthStop::overlap: return "overlap";
    case HealthStop::energy: return "energy";
    case HealthStop::none: break;
  }
  return "none";
}

StateScan scan_state(const Particles<3>& p, const Box<3>& box, int threads) {
  // a block's partial scan; fastest_speed holds the squared speed until the end (-1: none)
  const auto block = [&](std::size_t lo, std::size_t hi) {
    StateScan s;
    s.fastest_speed = -1.0;
    for (std::size_t i = lo; i < hi; ++i) {
      if (!p.x[i].allFinite() || !p.v[i].allFinite() || !p.w[i].allFinite()) {
        s.finite = false;
        s.bad_slot = i;
        return s;
      }
      if (p.fixed[i]) continue;
      const double c2 = (p.v[i] - box.streaming_velocity(p.x[i])).squaredNorm();
      s.kinetic_energy += 0.5 * (p.mass[i] * c2 + p.inertia[i] * p.w[i].squaredNorm());
      if (c2 > s.fastest_speed) {
        s.fastest_speed = c2;
        s.fastest_slot = i;
      }
    }
    return s;
  };
  // blocks in slot order: the first non-finite slot and the first of equally fast ones win, as
  // in one pass
  const auto combine = [](const StateScan& a, const StateScan& b) {
    if (!a.finite) return a;
    if (!b.finite) return b;
    StateScan s = b.fastest_speed > a.fastest_speed ? b : a;
    s.kinetic_energy = a.kinetic_energy + b.kinetic_energy;
    return s;
  };
  StateScan s = reduce_blocks<StateScan>(p.size(), threads, block, combine);
  s.fastest_speed = std::sqrt(std::max(s.fastest_speed, 0.0));
  return s;
}

PairFacts pair_facts(const Particles<3>& p, const Box<3>& box, std::size_t i, std::size_t j) {
  PairFacts f;
  f.id_i = p.id[i];
  f.id_j = p.id[j];
  if (i == j) {  // against a wall (infinite mass and radius), or no partner
    f.m_eff = p.mass[i];
    f.r_eff = p.radius[i];
    f.relative_speed = (p.v[i] - box.streaming_velocity(p.x[i])).norm();
    return f;
  }
  const double inv = p.inv_mass[i] + p.inv_mass[j];
  f.m_eff = inv > 0.0 ? 1.0 / inv : p.mass[i];
  f.r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
  const PairImage<3> im = box.image(p.x[i] - p.x[j]);
  f.overlap_ratio = (p.radius[i] + p.radius[j] - im.dr.norm()) / (p.radius[i] + p.radius[j]);
  Vec3 dv = p.v[i] - p.v[j];
  dv[0] -= im.dvx;
  f.relative_speed = dv.norm();
  return f;
}

std::size_t closest_partner(const Particles<3>& p, const Box<3>& box, const NeighbourList<3>& nl,
                            std::size_t i) {
  std::size_t best = i;
  double best_gap = std::numeric_limits<double>::infinity();
  auto consider = [&](std::size_t j) {
    const double gap = box.image(p.x[i] - p.x[j]).dr.norm() - p.radius[i] - p.radius[j];
    if (std::isfinite(gap) && gap < best_gap) {
      best_gap = gap;
      best = j;
    }
  };
  // A half list: i's partners are its own row and every earlier row that names it.
  for (std::size_t a = 0; a + 1 < nl.row_start.size(); ++a) {
    for (auto k = nl.row_start[a]; k < nl.row_start[a + 1]; ++k) {
      if (a == i) consider(nl.partner[k]);
      else if (nl.partner[k] == i) consider(a);
    }
  }
  return best;
}

std::string HealthMonitor::probable_cause(const PairFacts& f) const {
  const double run_ratio = lim_.dt / lim_.contact_time;
  const double pair_ratio = lim_.dt / f.contact_time;
  const bool pair_known = std::isfinite(pair_ratio);
  const double ratio = pair_known ? std::max(run_ratio, pair_ratio) : run_ratio;
  if (ratio > 0.2) {
    return fmt::format(
        "time step dt = {:.4g} is too large for the stiffness: dt/t_c = {:.3g} (t_c = {:.4g}{}); a "
        "collision needs at least 5 steps (the default is 50): raise run.steps_per_collision or lower run.dt",
        lim_.dt, ratio, pair_known && pair_ratio >= run_ratio ? f.contact_time : lim_.contact_time,
        pair_known && pair_ratio >= run_ratio
            ? fmt::format(" for this pair at its relative speed {:.4g}", f.relative_speed)
            : std::string(" for the stiffest pair of the scene"));
  }
  if (std::isfinite(f.overlap_ratio) && f.overlap_ratio > lim_.warn_overlap) {
    return fmt::format(
        "particles too soft for this shear rate / impact speed: overlap/(r_i + r_j) = {:.3g} while the "
        "time step is resolved (dt/t_c = {:.3g}); raise the stiffness (contact.k_star, contact.stiffness "
        "or contact.youngs_modulus): a collision's overlap scales as v sqrt(m_eff / k)",
        f.overlap_ratio, ratio);
  }
  return fmt::format(
      "neither the time step (dt/t_c = {:.3g}, resolved) nor this pair's overlap ({:.3g} of the radius "
      "sum) explains it: look for unphysical input (walls driven into particles, gravity, a contact law "
      "outside its range)",
      ratio, f.overlap_ratio);
}

HealthVerdict HealthMonitor::non_finite(std::int64_t step, const PairFacts& f) const {
  HealthVerdict v{HealthStop::non_finite, step, f.id_i, f.id_j, {}};
  v.message = fmt::format(
      "non-finite position or velocity at step {} for particle id {} ({}); probable cause: {}", step,
      f.id_i, f.id_j == f.id_i ? std::string("no finite neighbour") : fmt::format("closest neighbour id {}", f.id_j),
      probable_cause(f));
  return v;
}

HealthVerdict HealthMonitor::overlap(std::int64_t step, const PairFacts& f) const {
  HealthVerdict v{HealthStop::overlap, step, f.id_i, f.id_j, {}};
  v.message = fmt::format(
      "overlap of particles id {} and {} reached {:.4g} of their radius sum at step {} (limit "
      "run.max_overlap = {:g}); probable cause: {}",
      f.id_i, f.id_j == f.id_i ? std::string("a wall") : fmt::format("id {}", f.id_j), f.overlap_ratio,
      step, lim_.max_overlap, probable_cause(f));
  return v;
}

HealthVerdict HealthMonitor::energy(std::int64_t step, const StateScan& scan, std::int64_t fastest_id,
                                    const PairFacts& f) const {
  HealthVerdict v{HealthStop::energy, step, f.id_i, f.id_j, {}};
  std::string pair;
  if (f.id_i == fastest_id && f.id_j == f.id_i) {
    pair = "it has no neighbour";
  } else if (f.id_i == fastest_id || f.id_j == fastest_id) {
    pair = fmt::format("pair id {} and id {} (overlap {:.3g} of the radius sum)", f.id_i, f.id_j, f.overlap_ratio);
  } else {
    pair = fmt::format("deepest contact: particles id {} and {} (overlap {:.3g} of the radius sum)", f.id_i,
                       f.id_j == f.id_i ? std::string("a wall") : fmt::format("id {}", f.id_j), f.overlap_ratio);
  }
  v.message = fmt::format(
      "kinetic energy exploded at step {}: E = {:.4g} is {:.3g} x its minimum {:.4g} at t = {:.6g} (window "
      "{:g} time units) and {:.3g} x the most the drive can supply ({:.4g}); fastest particle id {} "
      "(fluctuation speed {:.4g}), {}; probable cause: {}",
      step, growth_to_, growth_to_ / growth_from_, growth_from_, growth_since_, lim_.energy_window,
      growth_to_ / floor_, floor_, fastest_id, scan.fastest_speed, pair, probable_cause(f));
  return v;
}

void HealthMonitor::note_overlap(std::int64_t step, double ratio, std::int64_t id_i, std::int64_t id_j) {
  ++checks_;
  if (ratio > max_ratio_) {
    max_ratio_ = ratio;
    max_step_ = step;
    max_id_i_ = id_i;
    max_id_j_ = id_j;
  }
  if (ratio > lim_.warn_overlap) {
    ++warned_checks_;
    if (first_warn_step_ < 0) {
      first_warn_step_ = step;
      new_warning_ = true;
    }
  }
}

std::string HealthMonitor::overlap_warning() const {
  if (warned_checks_ == 0) return {};
  return fmt::format(
      "overlap above run.warn_overlap = {:g} of the radius sum at {} of {} checks (first at step {}); "
      "largest {:.4g} (particles id {} and {}, step {}): results carry an overlap error of that order",
      lim_.warn_overlap, warned_checks_, checks_, first_warn_step_, max_ratio_, max_id_i_,
      max_id_j_ == max_id_i_ ? std::string("a wall") : fmt::format("id {}", max_id_j_), max_step_);
}

void HealthMonitor::start_window(double e, const ContactTally<3>& tally, const Particles<3>& p) {
  started_ = true;
  double stored = 0.0;
  if (tally.contacts > 0 && p.size() > 0) {
    const double r_min = *std::min_element(p.radius.begin(), p.radius.end());
    const double min_distance = 2.0 * r_min * (1.0 - std::min(tally.overlap_max_ratio, 0.5));
    stored = tally.overlap_max * std::max(0.0, tally.contact_stress_sum.trace()) / min_distance;
  }
  floor_ = std::max({initial_energy_, lim_.drive_energy, e, stored});
}

bool HealthMonitor::energy_exploded(double time, double e) {
  // Running minimum over the window: keep (time, E) with E increasing from the front.
  while (!window_.empty() && window_.back().second >= e) window_.pop_back();
  window_.emplace_back(time, e);
  while (window_.front().first < time - lim_.energy_window) window_.pop_front();
  const auto [since, e_min] = window_.front();
  if (e > lim_.energy_growth * e_min && e > lim_.energy_growth * floor_) {
    growth_from_ = e_min;
    growth_to_ = e;
    growth_since_ = since;
    return true;
  }
  return false;
}

}  // namespace bagnold
