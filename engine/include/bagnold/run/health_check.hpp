#pragma once
// Blow-up detection for `bagnold run`: a check of the state every `run.check_every` steps (and on
// every sampling and checkpoint step) that stops the run at once, naming the step, the particle
// pair and the probable cause, when
//   1. any position, velocity or angular velocity is not finite;
//   2. an overlap exceeds run.max_overlap of the pair's radius sum (default 0.1; overlaps above
//      run.warn_overlap, default 0.02, are only reported). Why these defaults: the soft-sphere
//      corrections to rigid-sphere results (excluded volume, contact duration over free time)
//      scale with overlap/d, so 2 % keeps them of the order of a run's statistical error (1-3 %
//      for S, P); at 10 % a dense contact network is compressed so far that nu = 0.5 behaves as
//      (1/0.9)^3 0.5 = 0.69, beyond random close packing, and Hertz's small-strain assumption
//      (delta << R) is gone: results no longer describe hard grains, whatever the integrator.
//   3. the kinetic energy explodes: E(t) > G E_min(window) and E(t) > G E_floor, with G = 100.
//
// The energy rule. E is the fluctuation kinetic energy (translational relative to the streaming
// flow u = gamma_dot (y - y_c) x_hat, plus rotational) of the free particles. E_min(window) is its
// smallest value at the checks of the last window: one strain unit (1 / gamma_dot) when sheared,
// else 100 t_c. E_floor is the larger of the initial E and the energy the drive can supply at
// once: (1/2) M (gamma_dot L_y)^2 (every particle at the full streaming-velocity difference
// across the cell), + M |g| L_max (a fall through the whole box), + (1/2) M v_wall_max^2, and of
// a bound on the elastic energy stored in the overlaps at the first check (sum F_n delta <=
// delta_max sum F_n |r_ij| / min |r_ij|, from the contact tally; for laws whose loading force
// grows with the overlap), so particles released from overlapping positions do not trigger it.
// Why a healthy run cannot trigger it: it needs both conditions. (a) alone is not enough: from
// rest, shear heating is collisional and fast; an elastic (e = 1) cell started with zero
// fluctuation grows E by x235 (nu = 0.05), x1000 (0.5), x11000 (0.6) within its first strain unit
// (measured, N = 64, k* = 1e5; tests/python/test_stability.py). (b) E > 100 E_floor means an rms
// fluctuation speed above ~10 gamma_dot L_y; while (a) holds in those cold starts (strain < 1.01)
// E stays below 0.1 % / 0.7 % / 8.5 % of 100 E_floor, and at most 27 % of it later. Later an elastic
// cell heats without bound, but as T ~ t^2 (viscous heating with eta ~ sqrt(T)), whose growth
// over one strain unit tends to 1 by the time E is that large; a dissipative one saturates. The
// kinetic part of the heating alone is bounded, -<C_x C_y> gamma_dot <= (3/2) T gamma_dot
// (Cauchy-Schwarz), i.e. a factor e per strain unit. A numerical instability (dt too large, a
// diverging overlap) instead multiplies E per collision: both conditions within a few collision
// times (e.g. dt = t_c/1.7 in an elastic gas: x125 in 160 steps).
//
// Cost: per check, one pass over the particles (finiteness, E, fastest particle), one copy of
// the state (the last good state, kept for the output) and the contact tally of that step (on
// sampling steps it is there anyway); O(N) like a step. Measured (user CPU, N = 2000, nu = 0.3,
// smooth linear, 19624 steps, 3 runs each): 47 us per check against 152 us per step, i.e. 0.31
// step; 1.6 % at the default check_every = 20 (less when the checks fall on sampling steps). A
// pair is looked up in the neighbour list (O(pairs)) only when a stop message is written.
//
// The state is read only through the Simulation's public accessors.
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <utility>

#include "bagnold/box.hpp"
#include "bagnold/contact_tally.hpp"
#include "bagnold/neighbour_list.hpp"
#include "bagnold/particles.hpp"

namespace bagnold {

enum class HealthStop { none, non_finite, overlap, energy };

/// "non_finite", "overlap", "energy" (or "none").
const char* to_string(HealthStop s);

struct HealthLimits {
  double max_overlap = 0.1;      ///< overlap / (r_i + r_j) that stops the run
  double warn_overlap = 0.02;    ///< overlap / (r_i + r_j) that is reported
  double energy_growth = 100.0;  ///< G of the energy rule
  double energy_window = 0.0;    ///< time span of the energy rule
  double drive_energy = 0.0;     ///< energy the drive can supply at once (see top comment)
  double dt = 0.0;
  double contact_time = 0.0;     ///< the run's t_c (stiffest pair at the characteristic speed)
  double impact_speed = 0.0;     ///< the speed that t_c was computed at
};

/// One pass over the particles: the first non-finite one, the fluctuation kinetic energy and the
/// fastest particle (fluctuation speed); on `threads` threads (one: the serial pass exactly).
struct StateScan {
  bool finite = true;
  std::size_t bad_slot = 0;
  double kinetic_energy = 0.0;
  std::size_t fastest_slot = 0;
  double fastest_speed = 0.0;
};
StateScan scan_state(const Particles<3>& p, const Box<3>& box, int threads = 1);

/// Geometry of a pair (j == i: i against a wall) for the messages.
struct PairFacts {
  std::int64_t id_i = -1, id_j = -1;
  double m_eff = 0.0, r_eff = 0.0;
  double overlap_ratio = std::numeric_limits<double>::quiet_NaN();  ///< overlap / (r_i + r_j)
  double relative_speed = std::numeric_limits<double>::quiet_NaN();
  double contact_time = std::numeric_limits<double>::quiet_NaN();   ///< t_c of this pair
};
PairFacts pair_facts(const Particles<3>& p, const Box<3>& box, std::size_t i, std::size_t j);

/// The neighbour-list partner of slot i with the smallest finite gap (i itself if none).
std::size_t closest_partner(const Particles<3>& p, const Box<3>& box, const NeighbourList<3>& nl,
                            std::size_t i);

struct HealthVerdict {
  HealthStop stop = HealthStop::none;
  std::int64_t step = 0;
  std::int64_t id_i = -1, id_j = -1;
  std::string message;
  bool ok() const { return stop == HealthStop::none; }
};

/// What a HealthMonitor has counted: written into checkpoints, so that a restarted run's summary
/// counts the whole run, not only its resumed part.
struct HealthCounts {
  std::int64_t checks = 0, warned_checks = 0;
  double max_ratio = 0.0;
  std::int64_t max_step = 0, max_id_i = -1, max_id_j = -1, first_warn_step = -1;
};

class HealthMonitor {
 public:
  explicit HealthMonitor(HealthLimits limits) : lim_(limits) {}

  /// The fluctuation kinetic energy of the initial state (part of the energy floor).
  void set_initial_energy(double e) { initial_energy_ = e; }

  /// Check the state after a step whose contact loop filled `tally`.
  template <class Sim>
  HealthVerdict check(const Sim& sim, const ContactTally<3>& tally) {
    const auto& p = sim.particles();
    const auto tc = [&](PairFacts f) {
      f.contact_time = sim.forces().normal_law().contact_time(
          f.m_eff, f.r_eff, std::max(f.relative_speed, lim_.impact_speed));
      return f;
    };
    const StateScan scan = scan_state(p, sim.box(), sim.threads());
    if (!scan.finite) {
      const std::size_t j = closest_partner(p, sim.box(), sim.neighbours(), scan.bad_slot);
      return non_finite(sim.steps(), tc(pair_facts(p, sim.box(), scan.bad_slot, j)));
    }
    if (tally.overlap_max_ratio > lim_.max_overlap) {
      PairFacts f = tc(pair_facts(p, sim.box(), tally.worst_i, tally.worst_j));
      f.overlap_ratio = tally.overlap_max_ratio;  // also right for a wall contact
      return overlap(sim.steps(), f);
    }
    if (!started_) start_window(scan.kinetic_energy, tally, p);
    note_overlap(sim.steps(), tally.overlap_max_ratio,
                 tally.overlap_max_ratio > lim_.warn_overlap ? p.id[tally.worst_i] : -1,
                 tally.overlap_max_ratio > lim_.warn_overlap ? p.id[tally.worst_j] : -1);
    if (energy_exploded(sim.time(), scan.kinetic_energy)) {
      // The deepest contact is where the energy is being made; without contacts, the fastest
      // particle and its nearest neighbour.
      if (tally.contacts + tally.wall_contacts > 0) {
        PairFacts f = tc(pair_facts(p, sim.box(), tally.worst_i, tally.worst_j));
        f.overlap_ratio = tally.overlap_max_ratio;
        return energy(sim.steps(), scan, p.id[scan.fastest_slot], f);
      }
      const std::size_t j = closest_partner(p, sim.box(), sim.neighbours(), scan.fastest_slot);
      return energy(sim.steps(), scan, p.id[scan.fastest_slot], tc(pair_facts(p, sim.box(), scan.fastest_slot, j)));
    }
    return {};
  }

  /// True once after the first check whose overlap exceeded warn_overlap (for one stderr line).
  bool take_new_warning() { return std::exchange(new_warning_, false); }
  /// The overlap warning for the summary ("" if warn_overlap was never exceeded).
  std::string overlap_warning() const;
  double largest_overlap_ratio() const { return max_ratio_; }
  std::int64_t checks() const { return checks_; }
  std::int64_t checks_above_warning() const { return warned_checks_; }
  double energy_floor() const { return floor_; }
  HealthCounts counts() const {
    return {checks_, warned_checks_, max_ratio_, max_step_, max_id_i_, max_id_j_, first_warn_step_};
  }
  /// Continue counting from a checkpoint's counts (the one-time stderr warning stays said).
  void resume(const HealthCounts& c) {
    checks_ = c.checks;
    warned_checks_ = c.warned_checks;
    max_ratio_ = c.max_ratio;
    max_step_ = c.max_step;
    max_id_i_ = c.max_id_i;
    max_id_j_ = c.max_id_j;
    first_warn_step_ = c.first_warn_step;
  }

 private:
  HealthVerdict non_finite(std::int64_t step, const PairFacts& f) const;
  HealthVerdict overlap(std::int64_t step, const PairFacts& f) const;
  HealthVerdict energy(std::int64_t step, const StateScan& scan, std::int64_t fastest_id,
                       const PairFacts& f) const;
  std::string probable_cause(const PairFacts& f) const;
  void note_overlap(std::int64_t step, double ratio, std::int64_t id_i, std::int64_t id_j);
  bool energy_exploded(double time, double e);
  void start_window(double e, const ContactTally<3>& tally, const Particles<3>& p);

  HealthLimits lim_;
  bool started_ = false;
  double initial_energy_ = 0.0;
  double floor_ = 0.0;
  std::deque<std::pair<double, double>> window_;  ///< (time, E), E increasing: a running minimum
  double growth_from_ = 0.0, growth_to_ = 0.0, growth_since_ = 0.0;
  std::int64_t checks_ = 0, warned_checks_ = 0;
  double max_ratio_ = 0.0;
  std::int64_t max_step_ = 0, max_id_i_ = -1, max_id_j_ = -1, first_warn_step_ = -1;
  bool new_warning_ = false;
};

}  // namespace bagnold
