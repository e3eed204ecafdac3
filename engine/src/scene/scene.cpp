#include "bagnold/scene/scene.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "bagnold/scene/strict_table.hpp"

namespace bagnold {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void apply_override(toml::table& root, const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw SceneError(fmt::format("--set `{}`: expected key.path=value", spec));
  }
  const auto trim = [](std::string t) {
    const auto b = t.find_first_not_of(" \t"), e = t.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
  };
  const std::string path = trim(spec.substr(0, eq));
  const std::string value = trim(spec.substr(eq + 1));
  if (path.find('[') != std::string::npos) {
    throw SceneError(fmt::format("--set `{}`: entries of arrays of tables ([[particles.list]], [[wall]], "
                                 "[[particles.species]]) cannot be set one by one; edit the scene file",
                                 spec));
  }
  toml::table* t = &root;
  std::size_t start = 0;
  for (;;) {
    const auto dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw SceneError(fmt::format("--set `{}`: empty key component", spec));
    if (dot == std::string::npos) {
      toml::table parsed;
      try {
        parsed = toml::parse("v = " + value);
      } catch (const toml::parse_error&) {
        parsed = toml::table{{"v", value}};  // a bare word is a string
      }
      t->insert_or_assign(part, *parsed.get("v"));
      return;
    }
    auto* next = t->get(part);
    if (!next) {
      t->insert(part, toml::table{});
      next = t->get(part);
    }
    if (!next->is_table()) throw SceneError(fmt::format("--set `{}`: `{}` is not a table", spec, part));
    t = next->as_table();
    start = dot + 1;
  }
}

}  // namespace

std::int64_t SceneConfig::total_count() const {
  if (explicit_particles()) {
    std::int64_t n = static_cast<std::int64_t>(particle_list.size()) + (base ? base->count : 0);
    for (const auto& f : fills) n += f.count;
    return n;
  }
  std::int64_t n = 0;
  for (const auto& s : species) n += s.count;
  return n;
}

double SceneConfig::reference_diameter() const {
  double sum = 0.0;
  if (explicit_particles()) {
    // the free particles' number mean: a generated base is a boundary, not part of the flow
    double n = 0.0;
    for (const auto& p : particle_list) sum += p.diameter;
    for (const auto& f : fills) sum += static_cast<double>(f.count) * f.diameter;
    n = static_cast<double>(particle_list.size());
    for (const auto& f : fills) n += static_cast<double>(f.count);
    return sum / n;
  }
  for (const auto& s : species) sum += s.count * s.diameter;
  return sum / static_cast<double>(total_count());
}

double SceneConfig::reference_density() const {
  if (!explicit_particles()) return species.front().density;
  return particle_list.empty() ? fills.front().density : particle_list.front().density;
}

std::vector<std::array<double, 2>> SceneConfig::particle_kinds() const {
  std::vector<std::array<double, 2>> kinds;
  auto add = [&](double d, double rho) {
    for (const auto& k : kinds) {
      if (k[0] == d && k[1] == rho) return;
    }
    kinds.push_back({d, rho});
  };
  if (explicit_particles()) {
    for (const auto& p : particle_list) add(p.diameter, p.density);
    for (const auto& f : fills) add(f.diameter, f.density);
    if (base) add(base->diameter, base->density);
  } else {
    for (const auto& s : species) add(s.diameter, s.density);
  }
  return kinds;
}

namespace {

std::array<double, 3> vec3(StrictTable& t, const std::string& key, std::optional<std::array<double, 3>> fallback) {
  std::optional<std::vector<double>> fb;
  if (fallback) fb = std::vector<double>(fallback->begin(), fallback->end());
  const auto v = t.numbers(key, 3, fb);
  for (double x : v) {
    if (!std::isfinite(x)) throw SceneError(fmt::format("scene key `{}`: values must be finite", t.name(key)));
  }
  return {v[0], v[1], v[2]};
}

// [[particles.list]] entries and the explicit box, walls and gravity.
void parse_explicit(SceneConfig& c, StrictTable& parts, StrictTable& box, StrictTable& top) {
  for (auto& t : parts.tables("list")) {
    ParticleSpec p;
    p.position = vec3(t, "position", std::nullopt);
    p.velocity = vec3(t, "velocity", std::array<double, 3>{});
    p.angular_velocity = vec3(t, "angular_velocity", std::array<double, 3>{});
    p.diameter = t.number_in("diameter", 0.0, kInf, std::nullopt, true, true);
    p.density = t.number_in("density", 0.0, kInf, std::nullopt, true, true);
    p.fixed = t.boolean("fixed", false);
    t.reject_unknown();
    c.particle_list.push_back(p);
  }
  c.box_lo = vec3(box, "lo", std::nullopt);
  c.box_length = vec3(box, "length", std::nullopt);
  if (parts.has("base")) {
    StrictTable t = parts.table("base");
    BaseSpec b;
    b.count = t.integer_in("count", 1, 10'000'000);
    b.diameter = t.number_in("diameter", 0.0, kInf, std::nullopt, true, true);
    b.density = t.number_in("density", 0.0, kInf, std::nullopt, true, true);
    b.y = t.number("y", c.box_lo[1] + 0.5 * b.diameter);
    if (!std::isfinite(b.y)) throw SceneError(fmt::format("scene key `{}`: must be finite", t.name("y")));
    t.reject_unknown();
    c.base = b;
  }
  for (auto& t : parts.tables("fill")) {
    FillSpec f;
    f.count = t.integer_in("count", 1, 10'000'000);
    f.diameter = t.number_in("diameter", 0.0, kInf, std::nullopt, true, true);
    f.density = t.number_in("density", 0.0, kInf, std::nullopt, true, true);
    const double top = c.box_lo[1] + c.box_length[1] - 0.5 * f.diameter;
    const double floor = c.base ? c.base->y + 0.5 * (c.base->diameter + f.diameter) : c.box_lo[1] + 0.5 * f.diameter;
    f.y_from = t.number("from", floor);
    f.y_to = t.number("to", top);
    if (!(std::isfinite(f.y_from) && std::isfinite(f.y_to) && f.y_from <= f.y_to)) {
      throw SceneError(fmt::format("scene keys `{}` = {} and `{}` = {}: need from <= to, both finite", t.name("from"),
                                   f.y_from, t.name("to"), f.y_to));
    }
    t.reject_unknown();
    c.fills.push_back(f);
  }
  if (c.particle_list.empty() && c.fills.empty()) {
    throw SceneError("scene key `particles.list`: boundary = \"explicit\" needs at least one [[particles.list]] entry "
                     "or [[particles.fill]] table (free particles)");
  }
  for (int d = 0; d < 3; ++d) {
    if (!(c.box_length[d] > 0.0)) {
      throw SceneError(fmt::format("scene key `box.length` = [{}, {}, {}]: every side must be positive",
                                   c.box_length[0], c.box_length[1], c.box_length[2]));
    }
  }
  const auto per = box.booleans("periodic", 3, std::vector<bool>{false, false, false});
  for (int d = 0; d < 3; ++d) c.periodic[d] = per[d];
  StrictTable body = top.table("body", false);
  c.gravity = vec3(body, "gravity", std::array<double, 3>{});
  body.reject_unknown();
}

// [[wall]] entries, after [contact]: which material keys a wall may give depends on the laws.
void parse_walls(SceneConfig& c, StrictTable& top) {
  const ContactSpec& k = c.contact;
  double r_max = 0.0;
  for (const auto& p : c.particle_list) r_max = std::max(r_max, 0.5 * p.diameter);
  for (const auto& f : c.fills) r_max = std::max(r_max, 0.5 * f.diameter);
  if (c.base) r_max = std::max(r_max, 0.5 * c.base->diameter);
  for (auto& w : top.tables("wall")) {
    WallSpec ws;
    ws.shape = w.choice("shape", {"plane", "cylinder"}, "plane");
    if (ws.shape == "plane") {
      ws.point = vec3(w, "point", std::nullopt);
      ws.normal = vec3(w, "normal", std::nullopt);
      // scaled by its largest component first, so that [0, 1e300, 0] or [0, 1e-320, 0] normalise too
      const double big = std::max({std::abs(ws.normal[0]), std::abs(ws.normal[1]), std::abs(ws.normal[2])});
      if (!(big > 0.0)) throw SceneError(fmt::format("scene key `{}`: the normal must not be zero", w.name("normal")));
      for (double& x : ws.normal) x /= big;
      const double len = std::sqrt(ws.normal[0] * ws.normal[0] + ws.normal[1] * ws.normal[1] + ws.normal[2] * ws.normal[2]);
      for (double& x : ws.normal) x /= len;
    } else {
      ws.centre = vec3(w, "centre", std::nullopt);
      ws.radius = w.number_in("radius", 0.0, kInf, std::nullopt, true, true);
      ws.spin = w.number("spin", 0.0);
      for (int d = 0; d < 2; ++d) {
        // only the nearest image of the cylinder is tested (walls/cylinder_wall.hpp)
        if (c.periodic[d] && !(ws.radius + r_max < 0.5 * c.box_length[d])) {
          throw SceneError(fmt::format(
              "scene key `{}` = {:g}: with the largest particle radius {:g} it must be below half the periodic "
              "box side {} = {:g}",
              w.name("radius"), ws.radius, r_max, "xy"[d], c.box_length[d]));
        }
      }
    }
    ws.velocity = vec3(w, "velocity", std::array<double, 3>{});
    // the wall's material: each key it gives replaces the particles' [contact] value for its contacts
    const auto refuse = [&](const char* key, const std::string& why) {
      if (w.has(key)) throw SceneError(fmt::format("scene key `{}`: {}", w.name(key), why));
    };
    if (w.has("restitution")) ws.restitution = w.number_in("restitution", 0.0, 1.0, std::nullopt, true, false);
    if (k.tangential == "none") {
      refuse("friction", "the particles are smooth (contact.tangential = \"none\"), so walls have no friction");
    }
    if (w.has("friction")) ws.friction = w.number_in("friction", 0.0, kInf, std::nullopt);
    if (k.normal == "hertz") {
      refuse("stiffness", "with contact.normal = \"hertz\" a wall gives `youngs_modulus`, `poisson_ratio` or `rigid`");
      ws.rigid = w.boolean("rigid", false);
      if (ws.rigid) {
        refuse("youngs_modulus", "a rigid wall has no Young's modulus (rigid = true)");
        refuse("poisson_ratio", "a rigid wall has no Poisson ratio (rigid = true)");
      }
      if (w.has("youngs_modulus")) ws.youngs_modulus = w.number_in("youngs_modulus", 0.0, kInf, std::nullopt, true, true);
      if (w.has("poisson_ratio")) ws.poisson_ratio = w.number_in("poisson_ratio", -1.0, 0.5, std::nullopt, true, true);
    } else {
      for (const char* key : {"youngs_modulus", "poisson_ratio", "rigid"}) {
        refuse(key, fmt::format("only with contact.normal = \"hertz\" (a {} wall gives `stiffness`)", k.normal));
      }
      if (w.has("stiffness")) ws.stiffness = w.number_in("stiffness", 0.0, kInf, std::nullopt, true, true);
    }
    w.reject_unknown();
    c.walls.push_back(ws);
  }
}

}  // namespace

SceneConfig parse_scene(const std::string& toml_text, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(toml_text);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << "scene file is not valid TOML: " << e.description() << " (line " << e.source().begin.line
      << ", column " << e.source().begin.column << ")";
    throw SceneError(s.str());
  }
  for (const auto& o : overrides) apply_override(root, o);

  SceneConfig c;
  std::ostringstream resolved;
  resolved << root;
  c.resolved_toml = resolved.str();

  StrictTable top(&root, "");

  StrictTable scene = top.table("scene", false);
  c.name = scene.string("name", "");
  c.dimension = static_cast<int>(scene.integer_in("dimension", 3, 3, 3));
  c.seed = static_cast<std::uint64_t>(scene.integer_in("seed", 0, std::numeric_limits<std::int64_t>::max(), 1));
  scene.reject_unknown();

  StrictTable parts = top.table("particles");
  StrictTable box = top.table("box");
  c.boundary = box.choice("boundary", {"lees_edwards", "periodic", "explicit"}, "lees_edwards");
  auto species = c.explicit_particles() ? std::vector<StrictTable>{} : parts.tables("species");
  if (c.explicit_particles()) {
    parse_explicit(c, parts, box, top);
  } else if (species.empty()) {
    SpeciesSpec s;
    s.count = parts.integer_in("count", 1, 10'000'000);
    s.diameter = parts.number_in("diameter", 0.0, kInf, std::nullopt, true, true);
    s.density = parts.number_in("density", 0.0, kInf, std::nullopt, true, true);
    c.species.push_back(s);
  } else {
    for (auto& t : species) {
      SpeciesSpec s;
      s.count = t.integer_in("count", 1, 10'000'000);
      s.diameter = t.number_in("diameter", 0.0, kInf, std::nullopt, true, true);
      s.density = t.number_in("density", 0.0, kInf, std::nullopt, true, true);
      t.reject_unknown();
      c.species.push_back(s);
    }
    for (const auto& s : c.species) {
      if (s.density != c.species.front().density) {
        throw SceneError(fmt::format(
            "scene key `particles.species` densities {} and {}: all species must share one density "
            "(the non-dimensional stresses are scaled by it)",
            c.species.front().density, s.density));
      }
    }
  }
  if (!c.explicit_particles()) {
    // The random packer's reach (init/packing.hpp), not random close packing (~0.64): measured
    // over 64-4000 spheres and 4 seeds each, 0.61 packs every time, 0.62 in 15 of 16, 0.63 rarely.
    c.solids_fraction = parts.number_in("solids_fraction", 0.0, 0.62, std::nullopt, true, false);
    c.velocity_fluctuation = parts.number_in("velocity_fluctuation", 0.0, kInf, 0.5);
    c.order = parts.choice("order", {"auto", "packing", "layers"}, "auto");
  }
  if (c.explicit_particles()) {
    const std::string needs =
        "box.boundary = \"explicit\" takes its particles from [[particles.list]], [particles.base] and [[particles.fill]]";
    parts.reject_unknown({{"count", needs}, {"diameter", needs}, {"density", needs}, {"species", needs},
                          {"solids_fraction", needs}, {"velocity_fluctuation", needs}, {"order", needs}});
  } else {
    const std::string per_species = "with [[particles.species]] each species gives its own count, diameter and density";
    const std::string needs_explicit = fmt::format("needs box.boundary = \"explicit\" (here \"{}\")", c.boundary);
    parts.reject_unknown({{"count", per_species}, {"diameter", per_species}, {"density", per_species},
                          {"list", needs_explicit}, {"base", needs_explicit}, {"fill", needs_explicit}});
  }

  const auto aspect = c.explicit_particles() ? std::vector<double>{1.0, 1.0, 1.0}
                                             : box.numbers("aspect", 3, std::vector<double>{1.0, 1.0, 1.0});
  for (int d = 0; d < 3; ++d) {
    if (!(aspect[d] > 0.0) || !std::isfinite(aspect[d])) {
      throw SceneError(fmt::format("scene key `box.aspect` = [{}, {}, {}]: every side must be positive and finite",
                                   aspect[0], aspect[1], aspect[2]));
    }
    c.aspect[d] = aspect[d];
  }
  if (c.sheared()) {
    c.shear_rate = box.number_in("shear_rate", 0.0, kInf, 1.0, true, true);
  }
  {
    const std::string here = fmt::format(" (here \"{}\")", c.boundary);
    const std::string explicit_box = "needs box.boundary = \"explicit\"" + here +
                                     "; a generated packing sizes its box from particles.solids_fraction and box.aspect";
    box.reject_unknown({{"shear_rate", "needs box.boundary = \"lees_edwards\"" + here},
                        {"lo", explicit_box},
                        {"length", explicit_box},
                        {"periodic", explicit_box},
                        {"aspect", "an explicit box is given by box.lo and box.length"}});
  }

  const double d = c.reference_diameter();
  const double rho = c.reference_density();

  StrictTable ct = top.table("contact");
  ContactSpec& k = c.contact;
  k.normal = ct.choice("normal", {"linear", "walton_braun", "hertz"}, "linear");
  k.restitution = ct.number_in("restitution", 0.0, 1.0, std::nullopt, true, false);
  if (k.normal == "hertz") {
    k.youngs_modulus = ct.number_in("youngs_modulus", 0.0, kInf, std::nullopt, true, true);
    k.poisson_ratio = ct.number_in("poisson_ratio", -1.0, 0.5, 0.3, true, true);
    k.limit_damping = ct.boolean("limit_damping", false);
  } else {
    if (ct.has("k_star") == ct.has("stiffness")) {
      throw SceneError(fmt::format(
          "scene table [contact]: give exactly one of `k_star` (k / (rho_p d^3 gamma_dot^2)) or "
          "`stiffness` (k, force/length) for the {} law",
          k.normal));
    }
    if (ct.has("k_star")) {
      if (!c.sheared()) {
        throw SceneError("scene key `contact.k_star`: needs a shear rate (box.boundary = \"lees_edwards\"); "
                         "use `contact.stiffness` for unsheared scenes");
      }
      k.stiffness = ct.number_in("k_star", 0.0, kInf, std::nullopt, true, true) * rho * d * d * d *
                    c.shear_rate * c.shear_rate;
    } else {
      k.stiffness = ct.number_in("stiffness", 0.0, kInf, std::nullopt, true, true);
    }
    if (k.normal == "linear") k.limit_damping = ct.boolean("limit_damping", false);
    if (k.normal == "walton_braun") {
      // With a reference speed, e falls with impact speed (K2 = K1 + S F_max) and equals
      // `restitution` for a head-on impact at that speed; without, e is constant.
      k.wb_reference_speed = ct.number_in("reference_speed", 0.0, kInf, 0.0);
    }
  }
  k.tangential = ct.choice("tangential", {"none", "spring", "mindlin_deresiewicz"}, "none");
  if (k.tangential == "spring") {
    k.friction = ct.number_in("friction", 0.0, kInf, std::nullopt);
    // with hertz the spring's stiffness is Mindlin's 8 G* a (laws_from_scene.cpp), not a ratio
    if (k.normal != "hertz") {
      k.tangential_stiffness_ratio = ct.number_in("tangential_stiffness_ratio", 0.0, kInf, 2.0 / 7.0, true, false);
    }
  }
  if (k.tangential == "mindlin_deresiewicz") {
    // Its stiffness 8 G* a (contact/mindlin_deresiewicz.hpp) needs the Hertz contact radius and
    // the shear modulus from (E, nu): it exists only with the Hertz normal law.
    if (k.normal != "hertz") {
      throw SceneError(fmt::format(
          "scene key `contact.tangential` = \"mindlin_deresiewicz\": needs `contact.normal` = \"hertz\" "
          "(got \"{}\"); with this normal law use \"none\" or \"spring\"",
          k.normal));
    }
    k.friction = ct.number_in("friction", 0.0, kInf, std::nullopt);
  }
  {
    const std::string normal_here = fmt::format(" (here \"{}\")", k.normal);
    const std::string hertz_stiffness =
        "the hertz law takes its stiffness from contact.youngs_modulus and contact.poisson_ratio";
    ct.reject_unknown({{"friction", fmt::format("needs contact.tangential = \"spring\" or \"mindlin_deresiewicz\" "
                                                "(here \"{}\": smooth spheres)", k.tangential)},
                       {"tangential_stiffness_ratio",
                        k.normal == "hertz"
                            ? std::string("with contact.normal = \"hertz\" the tangential spring's stiffness is "
                                          "Mindlin's 8 G* a, from youngs_modulus and poisson_ratio")
                            : fmt::format("needs contact.tangential = \"spring\" (here \"{}\")", k.tangential)},
                       {"k_star", hertz_stiffness},
                       {"stiffness", hertz_stiffness},
                       {"youngs_modulus", "needs contact.normal = \"hertz\"" + normal_here},
                       {"poisson_ratio", "needs contact.normal = \"hertz\"" + normal_here},
                       {"reference_speed", "needs contact.normal = \"walton_braun\"" + normal_here},
                       {"limit_damping", "only the linear and hertz laws have a dashpot to limit" + normal_here}});
  }
  if (c.explicit_particles()) parse_walls(c, top);

  StrictTable run = top.table("run");
  if (c.sheared()) {
    c.strain = run.number_in("strain", 0.0, kInf, std::nullopt, true, true);
  } else {
    c.time = run.number_in("time", 0.0, kInf, std::nullopt, true, true);
  }
  // Stability studies need time steps beyond the safe range; nothing else should ask for them.
  c.allow_unsafe_dt = run.boolean("allow_unsafe_dt", false);
  c.steps_per_collision = run.number_in("steps_per_collision", c.allow_unsafe_dt ? 1.0 : 5.0, 1e6, 50.0);
  if (run.has("dt")) {
    if (run.has("steps_per_collision")) {
      throw SceneError("scene keys `run.dt` and `run.steps_per_collision`: give one of them (dt = t_c / "
                       "steps_per_collision), not both");
    }
    c.dt = run.number_in("dt", 0.0, kInf, std::nullopt, true, true);
  }
  c.skin = run.number_in("skin", 0.0, 1.0, 0.1, true, false);
  c.max_overlap = run.number_in("max_overlap", 0.0, 0.5, 0.1, true, false);
  c.warn_overlap = run.number_in("warn_overlap", 0.0, 0.5, 0.02, true, false);
  if (c.warn_overlap > c.max_overlap) {
    throw SceneError(fmt::format("scene key `run.warn_overlap` = {:g}: above run.max_overlap = {:g}, so it could never "
                                 "warn (a run stops at max_overlap)",
                                 c.warn_overlap, c.max_overlap));
  }
  c.check_every = run.integer_in("check_every", 1, 1'000'000'000, 20);
  c.checkpoint_every = run.integer_in("checkpoint_every", 0, std::numeric_limits<std::int64_t>::max(), 0);
  run.reject_unknown({{"time", "a sheared scene gives its length as run.strain"},
                      {"strain", "needs a shear rate (box.boundary = \"lees_edwards\"); this scene gives run.time"}});

  StrictTable meas = top.table("measure", false);
  c.sample_every = meas.integer_in("every", 1, 1'000'000'000, 20);
  c.transient = meas.number_in(c.sheared() ? "transient_strain" : "transient_time", 0.0, kInf, 0.0);
  if (meas.has("profile")) {
    // profiles along y need a base at the bottom of y: the explicit box with y open (contacts
    // across a periodic y face would leave the grid)
    if (!c.explicit_particles() || c.periodic[1]) {
      throw SceneError("scene table [measure.profile]: depth profiles need box.boundary = \"explicit\" with y not "
                       "periodic (box.periodic = [.., false, ..]): y is the depth, normal to a base");
    }
    StrictTable prof = meas.table("profile", false);
    ProfileSpec& ps = c.profile;
    ps.enabled = true;
    ps.width = prof.number_in("width", 0.0, kInf, 0.2, true, true);
    ps.cutoff = prof.number_in("cutoff", ps.width, kInf, 5.0 * ps.width, false, true);
    ps.spacing = prof.number_in("spacing", 0.0, kInf, 0.25 * ps.width, true, true);
    ps.batches = prof.integer_in("batches", 2, 1000, 20);
    prof.reject_unknown();
  }
  meas.reject_unknown({{"transient_time", "a sheared scene gives its transient as measure.transient_strain"},
                       {"transient_strain", "needs a shear rate (box.boundary = \"lees_edwards\"); this scene "
                                            "gives measure.transient_time"}});
  const double length = c.sheared() ? c.strain : c.time;
  if (c.transient >= length) {
    throw SceneError(fmt::format("scene key `measure.{}` = {}: must be less than the run length {}",
                                 c.sheared() ? "transient_strain" : "transient_time", c.transient, length));
  }

  const std::string walls_need = fmt::format(
      "walls and gravity need box.boundary = \"explicit\" for now (here \"{}\": a generated packing fills a "
      "fully periodic box)", c.boundary);
  top.reject_unknown({{"wall", walls_need}, {"body", walls_need}});
  return c;
}

SceneConfig load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw SceneError(fmt::format("cannot open scene file `{}`", path));
  std::stringstream s;
  s << in.rdbuf();
  return parse_scene(s.str(), overrides);
}

}  // namespace bagnold
