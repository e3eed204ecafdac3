#include "run_plan.hpp"

#include <fmt/core.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <variant>

#include "bagnold/run/shear_observables.hpp"
#include "bagnold/scene/strict_table.hpp"
#include "bagnold/walls/wall_shape.hpp"

namespace bagnold {

namespace {

/// Memory per particle of a run: measured 1.37e3 B (slope of the maximum RSS against N, dense
/// frictional cells: reports/performance/README.md, "Memory"), rounded up. Used only to refuse
/// counts that cannot fit, never to size anything.
constexpr double kBytesPerParticle = 1400.0;

/// The largest step count: steps are counted in int64 and compared with step times in double,
/// which is exact up to 2^53.
constexpr double kMaxSteps = 9007199254740992.0;  // 2^53

double memory_available() {
  const double pages = static_cast<double>(sysconf(_SC_PHYS_PAGES));
  const double page = static_cast<double>(sysconf(_SC_PAGE_SIZE));
  double bytes = pages > 0 && page > 0 ? pages * page : std::numeric_limits<double>::infinity();
  rlimit lim{};
  if (getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    bytes = std::min(bytes, static_cast<double>(lim.rlim_cur));
  }
  return bytes;
}

std::string length_key(const SceneConfig& sc) { return sc.sheared() ? "run.strain" : "run.time"; }
double length_value(const SceneConfig& sc) { return sc.sheared() ? sc.strain : sc.time; }

bool positive_finite(double x) { return std::isfinite(x) && x > 0.0; }

}  // namespace

void check_particle_memory(const SceneConfig& sc) {
  const double need = kBytesPerParticle * static_cast<double>(sc.total_count());
  const double have = memory_available();
  if (need > have) {
    throw SceneError(fmt::format("scene key `particles.count` (total {}): needs about {:.3g} GB, more than the "
                                 "{:.3g} GB this process can have",
                                 sc.total_count(), need / 1e9, have / 1e9));
  }
}

RunPlan make_run_plan(const SceneConfig& sc, const InitialState& st, const Laws& laws, int threads) {
  RunPlan plan;
  const double t_c = laws.contact_time;
  if (!positive_finite(t_c)) {
    throw SceneError(fmt::format(
        "scene table [contact]: the contact time t_c = {:g} of the stiffest pair is not a positive finite number "
        "(it follows from the stiffness ({}), the particles' diameters and densities{}): some of them are too "
        "extreme for double precision",
        t_c, sc.contact.normal == "hertz" ? "contact.youngs_modulus" : "contact.stiffness or contact.k_star",
        sc.sheared() ? " and box.shear_rate" : ""));
  }
  plan.dt = sc.dt ? *sc.dt : t_c / sc.steps_per_collision;
  if (plan.dt > t_c / 5.0 && !sc.allow_unsafe_dt) {
    throw SceneError(fmt::format(
        "scene key `run.dt` = {:g}: larger than t_c/5 = {:g} (t_c = {:g} for the stiffest pair): a "
        "collision would be resolved by fewer than 5 steps",
        plan.dt, t_c / 5.0, t_c));
  }
  if (plan.dt > t_c) {
    throw SceneError(fmt::format(
        "scene key `run.dt` = {:g}: larger than t_c = {:g} (the stiffest pair), refused even with "
        "run.allow_unsafe_dt: a collision would fall between two steps",
        plan.dt, t_c));
  }
  // A nearly plastic contact lasts long (the linear law's t_c grows as |ln e|, Walton-Braun's
  // unloading stiffness as 1/e^2) while its stiffest spring still oscillates fast: the step must
  // resolve that spring's half period pi / omega with 5 steps too (omega dt <= 0.63, inside the
  // damped explicit scheme's stability bound 2 (sqrt(1 + zeta^2) - zeta) >= 0.83 for zeta <= 1).
  const auto stiffest = [](const NormalLaw& normal) {
    return std::visit(
        [](const auto& law) {
          using L = std::decay_t<decltype(law)>;
          if constexpr (std::is_same_v<L, LinearSpringDashpot>) return law.k();
          if constexpr (std::is_same_v<L, WaltonBraun>) return law.k2;
          return 0.0;  // Hertz, and Walton-Braun with a speed-dependent unloading: t_c covers them
        },
        normal);
  };
  double m_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < st.particles.size(); ++i) m_min = std::min(m_min, st.particles.mass[i]);
  // pairs: m_eff of the two lightest; a wall is a partner of infinite mass (m_eff = m)
  const auto check_swing = [&](double k, double m_eff, const std::string& key, double e) {
    if (!(k > 0.0)) return;
    const double half_period = std::acos(-1.0) * std::sqrt(m_eff / k);
    if (plan.dt > half_period / (sc.allow_unsafe_dt ? 1.0 : 5.0)) {
      throw SceneError(fmt::format(
          "scene key `{}` = {:g}: so inelastic that a contact lasts long while its stiffest spring (k = {:g}) swings "
          "in {:g}; dt = {:g} would not resolve the swing and the integration goes unstable: raise the restitution "
          "or give run.dt",
          key, e, k, half_period, plan.dt));
    }
  };
  check_swing(stiffest(laws.normal), 0.5 * m_min, "contact.restitution", sc.contact.restitution);
  for (std::size_t w = 0; w < laws.walls.size(); ++w) {
    const double e_w = sc.walls[w].restitution ? *sc.walls[w].restitution : sc.contact.restitution;
    check_swing(stiffest(laws.walls[w].normal), m_min,
                sc.walls[w].restitution ? fmt::format("wall[{}].restitution", w) : std::string("contact.restitution"), e_w);
  }
  if (sc.contact.tangential == "spring" && sc.contact.normal != "hertz") {
    // A sphere's sticking contact oscillates with the reduced mass 2/7 m_eff (rotation included),
    // so its period is that of the normal spring times 1/sqrt(3.5 kt/kn): equal at the usual
    // kt/kn = 2/7. The time step must resolve it as it resolves t_c.
    const double ratio = sc.contact.tangential_stiffness_ratio;
    const double t_t = t_c / std::sqrt(3.5 * ratio);
    if (plan.dt > t_t / (sc.allow_unsafe_dt ? 1.0 : 5.0)) {
      throw SceneError(fmt::format("scene key `contact.tangential_stiffness_ratio` = {:g}: the tangential spring's "
                                   "period, about t_c / sqrt(3.5 kt/kn) = {:g}, is resolved by fewer than {} steps of "
                                   "dt = {:g}",
                                   ratio, t_t, sc.allow_unsafe_dt ? 1 : 5, plan.dt));
    }
  }
  if (plan.dt > t_c / 5.0) {
    plan.warnings.push_back(fmt::format("run.allow_unsafe_dt: dt/t_c = {:.3g} is above the safe 1/5 (stability "
                                        "studies only; results are not trustworthy)",
                                        plan.dt / t_c));
  }
  if (!positive_finite(plan.dt)) {
    throw SceneError(fmt::format("scene key `run.dt`: the time step {:g} is not a positive finite number", plan.dt));
  }

  plan.run_time = sc.sheared() ? sc.strain / sc.shear_rate : sc.time;
  // A run covers at least the time asked for: the step count is rounded up (1e-9 forgives the
  // rounding of a length given as a whole number of steps).
  const double steps = plan.run_time / plan.dt;
  if (!(steps > 1e-9)) {
    throw SceneError(fmt::format("scene key `{}` = {:g}: a billionth of a time step or less (dt = {:g}, run time "
                                 "{:g}): the run would take no step",
                                 length_key(sc), length_value(sc), plan.dt, plan.run_time));
  }
  if (!(steps <= kMaxSteps)) {
    throw SceneError(fmt::format("scene key `{}` = {:g}: {:.3g} steps of dt = {:g}, more than the 2^53 a run can "
                                 "count exactly",
                                 length_key(sc), length_value(sc), steps, plan.dt));
  }
  plan.total_steps = static_cast<std::int64_t>(std::ceil(steps - 1e-9));

  // Samples fall on steps k * every; the steady state keeps those at or after the transient.
  const std::int64_t every = sc.sample_every;
  const std::int64_t samples = plan.total_steps / every;
  const double step_axis = plan.dt * (sc.sheared() ? sc.shear_rate : 1.0);  // strain or time per step
  const double first_kept = std::max(1.0, std::ceil(sc.transient / (static_cast<double>(every) * step_axis) - 1e-9));
  plan.steady_samples = std::max<std::int64_t>(0, samples - static_cast<std::int64_t>(std::min(first_kept, 9e18)) + 1);
  if (plan.steady_samples < 2) {
    // A short run (a look at the initial state, a time-step study, a run the health check is
    // meant to stop) is still a run: it is told, in the summary and on stderr, that it has no
    // steady values, and why.
    plan.warnings.push_back(fmt::format(
        "the summary's steady table is empty: the run's {} steps give {} samples (measure.every = {}), {} of "
        "them after the transient (measure.{} = {:g}), and steady values need at least 2",
        plan.total_steps, samples, every, plan.steady_samples, sc.sheared() ? "transient_strain" : "transient_time",
        sc.transient));
  }
  if (sc.checkpoint_every > plan.total_steps) {
    plan.warnings.push_back(fmt::format("run.checkpoint_every = {} is more than the run's {} steps: no checkpoint "
                                        "will be written",
                                        sc.checkpoint_every, plan.total_steps));
  }
  const double sample_bytes = static_cast<double>(samples + 1) * sizeof(ShearSample);
  const double particle_bytes = kBytesPerParticle * static_cast<double>(st.particles.size());
  if (sample_bytes + particle_bytes > memory_available()) {
    throw SceneError(fmt::format("scene key `measure.every` = {}: {} samples of the run (`{}` = {:g}) need {:.3g} GB "
                                 "in memory, more than this process can have; sample less often",
                                 every, samples, length_key(sc), length_value(sc), sample_bytes / 1e9));
  }

  const auto& p = st.particles;
  double kinetic = 0.0, fastest = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!positive_finite(p.mass[i])) {
      throw SceneError(fmt::format("particle id {}: mass {:g} is not a positive finite number (from its diameter "
                                   "and density)",
                                   p.id[i], p.mass[i]));
    }
    kinetic += 0.5 * p.mass[i] * p.v[i].squaredNorm();
    fastest = std::max(fastest, p.v[i].norm());
  }
  if (!std::isfinite(kinetic) || !std::isfinite(fastest * plan.dt)) {
    throw SceneError(fmt::format("the initial kinetic energy ({:g}) is not finite: {}", kinetic,
                                 sc.explicit_particles() ? "a particle's `velocity` in [[particles.list]] is too large"
                                                         : "`particles.velocity_fluctuation` is too large"));
  }
  for (int d = 0; d < 3; ++d) {
    if (!positive_finite(st.box.length()[d])) {
      throw SceneError(fmt::format("the box side {} = {:g} is not a positive finite number (from {})", "xyz"[d],
                                   st.box.length()[d],
                                   sc.explicit_particles() ? "box.length" : "the particles' diameters, count and "
                                                                            "particles.solids_fraction"));
    }
  }
  // the neighbour list's own limit (neighbour_list.hpp), named by the keys that set it (generated
  // boxes are checked before packing: initial_state.cpp)
  const double r_max = p.size() ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
  const double cutoff = 2.0 * r_max + sc.skin * sc.reference_diameter();
  for (int d = 0; d < 3; ++d) {
    if (st.box.periodic(d) && !(cutoff < 0.5 * st.box.length()[d])) {
      throw SceneError(fmt::format(
          "the periodic box side {} = {:g} is less than twice the neighbour cutoff {:g} (largest diameter + "
          "run.skin): {}",
          "xyz"[d], st.box.length()[d], cutoff,
          "lengthen box.length or make the axis non-periodic"));
    }
  }
  if (static_cast<std::size_t>(threads) > std::max<std::size_t>(1, p.size())) {
    throw SceneError(fmt::format("--threads {}: more threads than the scene's {} particles", threads, p.size()));
  }
  return plan;
}

void check_explicit_state(const SceneConfig& sc, const InitialState& st) {
  const auto& p = st.particles;
  const Box<3>& box = st.box;
  const std::size_t listed = sc.particle_list.size();
  const auto entry = [listed](std::size_t i) {
    return i < listed ? fmt::format("particles.list[{}]", i)
                      : fmt::format("particles (generated, id {}: [particles.base] or [[particles.fill]])", i);
  };
  if (std::all_of(p.fixed.begin(), p.fixed.end(), [](auto f) { return f != 0; })) {
    throw SceneError("scene key `particles.list`: every particle is fixed, so nothing would move; give at least one "
                     "entry without `fixed = true`");
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int d = 0; d < 3; ++d) {
      const double u = p.x[i][d] - box.lo()[d];
      if (!box.periodic(d) && !(u >= 0.0 && u < box.length()[d])) {
        throw SceneError(fmt::format("scene key `{}.position` = [{}, {}, {}]: outside the box along {} ([{:g}, {:g}), "
                                     "not periodic)",
                                     entry(i), p.x[i][0], p.x[i][1], p.x[i][2], "xyz"[d], box.lo()[d],
                                     box.lo()[d] + box.length()[d]));
      }
    }
    if (p.fixed[i]) continue;
    for (std::size_t w = 0; w < st.walls.size(); ++w) {
      WallContact<3> c{};
      const bool touching =
          std::visit([&](const auto& shape) { return touch(shape, p.x[i], p.radius[i], box, c); }, st.walls[w]);
      if (!touching) continue;
      const double gap = p.radius[i] - c.overlap;  // centre to the wall's surface, along n
      if (gap < 0.0) {
        throw SceneError(fmt::format("scene key `{}.position`: the centre lies behind wall[{}] ({:g} inside its surface; "
                                     "a plane's normal points into the region particles may occupy)",
                                     entry(i), w, -gap));
      }
      const double ratio = c.overlap / (2.0 * p.radius[i]);  // as the health check rates a wall contact
      if (ratio > sc.max_overlap) {
        throw SceneError(fmt::format("scene key `{}.position`: overlaps wall[{}] by {:.4g} of its diameter, above "
                                     "run.max_overlap = {:g}",
                                     entry(i), w, ratio, sc.max_overlap));
      }
    }
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.fixed[i] && p.fixed[j]) continue;
      const PairImage<3> img = box.image(p.x[i] - p.x[j]);
      const double reach = p.radius[i] + p.radius[j];
      if (img.r2 >= reach * reach) continue;
      const double dist = std::sqrt(img.r2);
      if (dist <= 1e-12 * reach) {
        throw SceneError(fmt::format("scene keys `{}` and `{}`: the two centres coincide; no contact normal exists",
                                     entry(i), entry(j)));
      }
      const double ratio = (reach - dist) / reach;
      if (ratio > sc.max_overlap) {
        throw SceneError(fmt::format("scene keys `{}` and `{}`: overlap by {:.4g} of their radius sum at the start, "
                                     "above run.max_overlap = {:g} (they would fly apart at once)",
                                     entry(i), entry(j), ratio, sc.max_overlap));
      }
    }
  }
}

}  // namespace bagnold
