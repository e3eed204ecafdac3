#pragma once
// One isolated collision driven through the full engine (Simulation: neighbour list, contact loop,
// velocity Verlet), recorded step by step. Shared by test_chung_ooi.cpp and test_rolling.cpp.
//
// A scene holds exactly one contact: particle 0 against particle 1, or particle 0 against wall 0.
// After every step the recorder stores the time, the geometric overlap (negative = gap) and the
// normal contact force on particle 0. p.f holds contact forces only (gravity is added in the
// kick), so with one contact p.f[0] is that contact's force.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "bagnold/simulation.hpp"

namespace bagnold::test {

inline double sphere_mass(double density, double radius) {
  return density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

/// Per-step record of the one contact of a scene.
struct ContactRecord {
  std::vector<double> t;        ///< time at the end of the step
  std::vector<double> overlap;  ///< delta; negative is a gap
  std::vector<double> fn;       ///< normal force on particle 0 (positive = repulsive)

  double max_overlap() const {
    double m = 0.0;
    for (double d : overlap) m = std::max(m, d);
    return m;
  }
  double max_force() const {
    double m = 0.0;
    for (double f : fn) m = std::max(m, f);
    return m;
  }
};

/// Overlap and normal direction (from the partner to particle 0) of the scene's one contact.
template <int D, class N, class T>
std::pair<double, Vec<D>> contact_geometry(const Simulation<D, N, T>& sim) {
  const auto& p = sim.particles();
  const auto& walls = sim.wall_forces().walls();
  if (!walls.empty()) {
    const PlaneWall<D>& w = std::get<PlaneWall<D>>(walls.front().shape);
    return {p.radius[0] - (p.x[0] - w.point).dot(w.normal), w.normal};
  }
  const Vec<D> dr = sim.box().image(p.x[0] - p.x[1]).dr;
  const double dist = dr.norm();
  return {p.radius[0] + p.radius[1] - dist, dr / dist};
}

/// Step until the bodies have touched and separated again (overlap < 0 after contact), then
/// `after` more steps. Fails the test (and throws) if the contact does not end in max_steps.
template <class Sim>
ContactRecord collide(Sim& sim, long max_steps, int after = 2) {
  ContactRecord r;
  bool touched = false;
  for (long s = 0; s < max_steps; ++s) {
    sim.step();
    const auto [delta, n] = contact_geometry(sim);
    r.t.push_back(sim.time());
    r.overlap.push_back(delta);
    r.fn.push_back(sim.particles().f[0].dot(n));
    touched = touched || delta > 0.0;
    if (touched && delta < 0.0) {
      for (int k = 0; k < after; ++k) sim.step();
      sim.check_finite();
      return r;
    }
  }
  ADD_FAILURE() << "contact did not end within " << max_steps << " steps";
  throw std::runtime_error("contact did not end");
}

/// Start and end of the contact, from the first and last recorded steps with fn != 0: each end
/// is placed at the zero crossing of the overlap between that step and its neighbour outside the
/// contact, by linear interpolation of delta(t). The overlap is the right quantity to interpolate
/// because it is smooth (C1) across the start and end of a contact, where the Hertz force
/// (~ delta^(3/2)) is not; for an elastic Hertz contact fn != 0 exactly while delta > 0, so these
/// are the times at which the force switches on and off. The error is O(dt^2 |delta''| / |delta'|),
/// negligible here.
struct ContactTimes {
  double start = 0.0, end = 0.0;
  double duration() const { return end - start; }
};

inline ContactTimes contact_times(const ContactRecord& r) {
  std::size_t first = r.fn.size(), last = 0;
  for (std::size_t k = 0; k < r.fn.size(); ++k) {
    if (r.fn[k] != 0.0) {
      first = std::min(first, k);
      last = k;
    }
  }
  if (first == r.fn.size() || first == 0 || last + 1 >= r.fn.size())
    throw std::runtime_error("contact_times: the record must start and end outside the contact");
  auto crossing = [&](std::size_t a, std::size_t b) {
    const double da = r.overlap[a], db = r.overlap[b];
    return r.t[a] + (r.t[b] - r.t[a]) * da / (da - db);
  };
  return {crossing(first - 1, first), crossing(last, last + 1)};
}

}  // namespace bagnold::test
