#include "initial_state.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <numbers>
#include <random>

#include "bagnold/init/packing.hpp"
#include "bagnold/init/random_placement.hpp"
#include "bagnold/scene/strict_table.hpp"

namespace bagnold {

namespace {

Vec3 to_vec(const std::array<double, 3>& a) { return Vec3(a[0], a[1], a[2]); }

/// The mass of a sphere, refused as bad input (naming `key`) if double precision cannot hold it.
double sphere_mass(double diameter, double density, const std::string& key) {
  const double m = density * std::numbers::pi / 6.0 * diameter * diameter * diameter;
  if (!std::isfinite(m) || !(m > 0.0) || !std::isfinite(diameter * diameter)) {
    throw SceneError(fmt::format("scene keys `{0}.diameter` = {1:g} and `{0}.density` = {2:g}: the mass rho pi d^3 / 6 "
                                 "= {3:g} is not a positive finite double; choose units that keep them moderate",
                                 key, diameter, density, m));
  }
  return m;
}

// [particles.base] and [[particles.fill]], in that order after the listed particles, each clear of
// everything before it (init/random_placement.hpp); seeded streams of scene.seed, one per table.
void add_generated(const SceneConfig& sc, InitialState& st) {
  PlacedSpheres placed;
  for (std::size_t i = 0; i < st.particles.size(); ++i) {
    placed.x.push_back(st.particles.x[i]);
    placed.radius.push_back(st.particles.radius[i]);
  }
  // free spheres start clear of every wall (a wall's touch() reports any overlap); fixed base
  // spheres never meet walls (the wall pass skips them), so they may sit on or in a floor
  const PlacementRule clear_of_walls = [&](const Vec3& x, double r) {
    for (const auto& w : st.walls) {
      WallContact<3> c{};
      if (std::visit([&](const auto& shape) { return touch(shape, x, r, st.box, c); }, w)) return false;
    }
    return true;
  };
  const auto add = [&](std::size_t from, double diameter, double density, bool fixed, const std::string& key) {
    const double m = sphere_mass(diameter, density, key);
    for (std::size_t k = from; k < placed.x.size(); ++k) st.particles.add(placed.x[k], Vec3::Zero(), 0.5 * diameter, m, 0, fixed);
  };
  if (sc.base) {
    const std::size_t from = placed.x.size();
    if (!random_monolayer(placed, st.box, sc.base->count, 0.5 * sc.base->diameter, sc.base->y, sc.seed ^ 0xba5eULL)) {
      throw SceneError(fmt::format("scene key `particles.base.count` = {}: only {} fixed spheres of diameter {:g} fit "
                                   "at random in the base plane (random sequential addition jams near an area "
                                   "fraction of 0.547); lower the count or widen the box",
                                   sc.base->count, placed.x.size() - from, sc.base->diameter));
    }
    add(from, sc.base->diameter, sc.base->density, true, "particles.base");
  }
  for (std::size_t f = 0; f < sc.fills.size(); ++f) {
    const FillSpec& fs = sc.fills[f];
    const std::size_t from = placed.x.size();
    if (!random_fill(placed, st.box, fs.count, 0.5 * fs.diameter, fs.y_from, fs.y_to, sc.seed + 0x9e37ULL * (f + 1),
                     clear_of_walls)) {
      throw SceneError(fmt::format("scene key `particles.fill[{}].count` = {}: only {} spheres found room with centres in "
                                   "[{:g}, {:g}] (`from`, `to`); lower the count or raise `to` (and the box)",
                                   f, fs.count, placed.x.size() - from, fs.y_from, fs.y_to));
    }
    add(from, fs.diameter, fs.density, false, fmt::format("particles.fill[{}]", f));
  }
}

InitialState explicit_state(const SceneConfig& sc) {
  InitialState st;
  st.box = Box<3>(to_vec(sc.box_lo), to_vec(sc.box_length), sc.periodic);
  for (std::size_t k = 0; k < sc.particle_list.size(); ++k) {
    const auto& ps = sc.particle_list[k];
    const double m = sphere_mass(ps.diameter, ps.density, fmt::format("particles.list[{}]", k));
    const std::size_t i = st.particles.add(to_vec(ps.position), to_vec(ps.velocity), 0.5 * ps.diameter, m, 0, ps.fixed);
    st.particles.w[i] = to_vec(ps.angular_velocity);
  }
  for (const auto& w : sc.walls) {
    if (w.shape == "cylinder") {
      st.walls.push_back(CylinderWall<3>{to_vec(w.centre), w.radius, to_vec(w.velocity), w.spin});
    } else {
      st.walls.push_back(PlaneWall<3>{to_vec(w.point), to_vec(w.normal), to_vec(w.velocity)});
    }
  }
  add_generated(sc, st);
  st.gravity = to_vec(sc.gravity);
  return st;
}

// particles.order = "layers": slots sorted by y layer (one largest diameter thick), then z layer,
// then x. With threads the particle passes and the force reduction split the slots into
// contiguous blocks, and the pair loop the pairs (rows in slot order): in random slot order every
// thread reads and writes the whole particle arrays, in layer order a block is a y slab and
// touches its neighbours only. The y order survives shear (particles move across y only by
// diffusion); the x order does not. Measured (10 000 spheres, nu 0.5, mu 0.5, strain 0.6,
// 2 threads over 1): 1.0-1.2x in packing order, 1.4x in layer order (reports/performance); 2 threads,
// 1000 spheres, packing -> layers: 0.096 -> 0.088 s (nu 0.3 smooth), 0.168 -> 0.143 s (nu 0.5
// mu 0.5; PROFILE.md, session 6). "auto" (the default) therefore takes layers on more than one
// thread and keeps the packer's order on one, where it mattered little where measured (1000
// spheres, nu 0.3: 0.126 vs 0.120 s) and keeps every 1-thread result as it was.
void order_by_layers(const Box<3>& box, double width, std::vector<Vec3>& x, std::vector<double>& radii,
                     std::vector<std::int32_t>& species) {
  const auto layer = [&](const Vec3& p, int d) { return static_cast<long>(std::floor((p[d] - box.lo()[d]) / width)); };
  std::vector<std::size_t> idx(x.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    const auto ka = std::make_tuple(layer(x[a], 1), layer(x[a], 2), x[a][0], a);
    const auto kb = std::make_tuple(layer(x[b], 1), layer(x[b], 2), x[b][0], b);
    return ka < kb;
  });
  std::vector<Vec3> xs(x.size());
  std::vector<double> rs(x.size());
  std::vector<std::int32_t> ss(x.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    xs[k] = x[idx[k]];
    rs[k] = radii[idx[k]];
    ss[k] = species[idx[k]];
  }
  x.swap(xs);
  radii.swap(rs);
  species.swap(ss);
}

}  // namespace

std::string resolved_order(const SceneConfig& sc, int threads) {
  if (sc.order != "auto") return sc.order;
  return threads > 1 ? "layers" : "packing";
}

InitialState make_initial_state(const SceneConfig& sc, int threads) {
  if (sc.explicit_particles()) return explicit_state(sc);
  std::vector<double> radii;
  std::vector<std::int32_t> species;
  double solid = 0.0;
  for (std::size_t s = 0; s < sc.species.size(); ++s) {
    sphere_mass(sc.species[s].diameter, sc.species[s].density,
                sc.species.size() == 1 ? std::string("particles") : fmt::format("particles.species[{}]", s));
    for (std::int64_t k = 0; k < sc.species[s].count; ++k) {
      const double r = 0.5 * sc.species[s].diameter;
      radii.push_back(r);
      species.push_back(static_cast<std::int32_t>(s));
      solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    }
  }
  const double volume = solid / sc.solids_fraction;
  const double a = std::cbrt(volume / (sc.aspect[0] * sc.aspect[1] * sc.aspect[2]));
  const Vec3 length(a * sc.aspect[0], a * sc.aspect[1], a * sc.aspect[2]);
  if (!(length.minCoeff() > 0.0) || !std::isfinite(length.prod())) {
    throw SceneError(fmt::format("scene keys `particles.diameter` and `box.aspect`: the box sides [{:g}, {:g}, {:g}] "
                                 "are not positive finite doubles; choose units that keep them moderate",
                                 length[0], length[1], length[2]));
  }
  // The neighbour list needs every periodic side above two cutoffs (neighbour_list.hpp); a box
  // below that cannot be packed either, so say so before trying.
  const double cutoff = 2.0 * *std::max_element(radii.begin(), radii.end()) + sc.skin * sc.reference_diameter();
  for (int dim = 0; dim < 3; ++dim) {
    if (!(cutoff < 0.5 * length[dim])) {
      throw SceneError(fmt::format(
          "scene keys `particles.count` and `box.aspect`: the box side {} = {:g} is less than twice the neighbour "
          "cutoff {:g} (largest diameter + run.skin): use more particles or a less elongated box.aspect",
          "xyz"[dim], length[dim], cutoff));
    }
  }
  InitialState st;
  st.box = Box<3>(-0.5 * length, length, {true, true, true});
  if (sc.sheared()) st.box.set_shear_rate(sc.shear_rate);

  std::vector<Vec3> x;
  try {
    x = random_packing(radii, st.box, sc.seed);
  } catch (const std::exception& e) {
    throw SceneError(fmt::format("scene key `particles.solids_fraction` = {}: {}; the random packer reaches 0.61 "
                                 "for every size and seed tried and 0.62 for most (tests/python/test_stability.py): "
                                 "lower it or try another scene.seed",
                                 sc.solids_fraction, e.what()));
  }

  if (resolved_order(sc, threads) == "layers") order_by_layers(st.box, 2.0 * *std::max_element(radii.begin(), radii.end()), x, radii, species);

  std::mt19937_64 rng(sc.seed ^ 0x9e3779b97f4a7c15ULL);  // a stream distinct from the packing's
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double d = sc.reference_diameter();
  const double sigma = sc.velocity_fluctuation * (sc.sheared() ? sc.shear_rate * d : 1.0) / std::sqrt(3.0);
  std::vector<Vec3> c(radii.size());
  Vec3 momentum = Vec3::Zero();
  double mass_total = 0.0;
  std::vector<double> mass(radii.size());
  for (std::size_t i = 0; i < radii.size(); ++i) {
    const double diam = 2.0 * radii[i];
    mass[i] = sc.species[species[i]].density * std::numbers::pi / 6.0 * diam * diam * diam;
    c[i] = Vec3(gauss(rng), gauss(rng), gauss(rng)) * sigma;
    momentum += mass[i] * c[i];
    mass_total += mass[i];
  }
  for (std::size_t i = 0; i < radii.size(); ++i) {
    const Vec3 ci = c[i] - momentum / mass_total;
    st.particles.add(x[i], st.box.streaming_velocity(x[i]) + ci, radii[i], mass[i], species[i]);
  }
  return st;
}

}  // namespace bagnold
