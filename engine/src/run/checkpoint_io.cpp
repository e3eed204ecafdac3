#include "checkpoint_io.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "bagnold/io/h5_file.hpp"

namespace bagnold {

namespace {

std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int d = 0; d < 3; ++d) out[3 * i + d] = v[i][d];
  return out;
}

std::vector<Vec3> unflatten(const std::vector<double>& a) {
  std::vector<Vec3> out(a.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
  return out;
}

template <class T>
std::vector<std::int64_t> to_int64(const std::vector<T>& v) {
  return std::vector<std::int64_t>(v.begin(), v.end());
}

}  // namespace

void write_checkpoint_group(H5File& h5, const std::string& group, const RunCheckpoint& cp) {
  const std::string g = group == "/" ? std::string() : group;
  const std::string attrs = g.empty() ? std::string("/") : g;
  const Particles<3>& p = cp.state.particles;
  const hsize_t n = p.size();
  h5.write_string_attribute(attrs, "scene_toml", cp.scene_toml);
  h5.write_double_attribute(attrs, "time", cp.state.time);
  h5.write_double_attribute(attrs, "step", static_cast<double>(cp.state.step));
  h5.write_double_attribute(attrs, "offset_unwrapped", cp.state.offset_unwrapped);
  h5.write_double_attribute(attrs, "history_doubles", static_cast<double>(cp.state.history_doubles));
  const RunCounters& c = cp.counters;
  h5.write_double_attribute(attrs, "run_threads", c.threads);
  h5.write_double_attribute(attrs, "neighbour_builds", static_cast<double>(c.neighbour_builds));
  h5.write_double_attribute(attrs, "neighbour_prunes", static_cast<double>(c.neighbour_prunes));
  h5.write_double_attribute(attrs, "health_checks", static_cast<double>(c.health.checks));
  h5.write_double_attribute(attrs, "health_warned_checks", static_cast<double>(c.health.warned_checks));
  h5.write_double_attribute(attrs, "health_max_ratio", c.health.max_ratio);
  h5.write_double_attribute(attrs, "health_max_step", static_cast<double>(c.health.max_step));
  h5.write_double_attribute(attrs, "health_max_id_i", static_cast<double>(c.health.max_id_i));
  h5.write_double_attribute(attrs, "health_max_id_j", static_cast<double>(c.health.max_id_j));
  h5.write_double_attribute(attrs, "health_first_warn_step", static_cast<double>(c.health.first_warn_step));
  h5.write_dataset(g + "/particles/x", flatten(p.x), {n, 3});
  h5.write_dataset(g + "/particles/v", flatten(p.v), {n, 3});
  h5.write_dataset(g + "/particles/w", flatten(p.w), {n, 3});
  h5.write_dataset(g + "/particles/f", flatten(p.f), {n, 3});
  h5.write_dataset(g + "/particles/tau", flatten(p.tau), {n, 3});
  h5.write_dataset(g + "/particles/radius", p.radius, {n});
  h5.write_dataset(g + "/particles/mass", p.mass, {n});
  h5.write_dataset(g + "/particles/id", p.id, {n});
  h5.write_dataset(g + "/particles/species", to_int64(p.species), {n});
  h5.write_dataset(g + "/particles/fixed", to_int64(p.fixed), {n});
  h5.write_dataset(g + "/history/pair_i", to_int64(cp.state.pair_i), {cp.state.pair_i.size()});
  h5.write_dataset(g + "/history/pair_j", to_int64(cp.state.pair_j), {cp.state.pair_j.size()});
  h5.write_dataset(g + "/history/pair", cp.state.pair_history, {cp.state.pair_history.size()});
  // wall contacts: sparse, entry k is wall wall_index[k] and slot wall_slot[k], history_doubles
  // values each in /history/wall (the layout before the wall pass was dense: walls x particles)
  h5.write_dataset(g + "/history/wall_index", to_int64(cp.state.wall_index), {cp.state.wall_index.size()});
  h5.write_dataset(g + "/history/wall_slot", to_int64(cp.state.wall_slot), {cp.state.wall_slot.size()});
  h5.write_dataset(g + "/history/wall", cp.state.wall_history, {cp.state.wall_history.size()});
  h5.write_dataset(g + "/wall_samples", cp.wall_samples, {cp.wall_samples.size()});
  std::vector<double> rows;
  rows.reserve(cp.samples.size() * kSampleColumns.size());
  for (const auto& s : cp.samples) rows.insert(rows.end(), s.values.begin(), s.values.end());
  h5.write_dataset(g + "/samples", rows, {cp.samples.size(), kSampleColumns.size()});
}

void write_run_checkpoint(const std::string& path, const RunCheckpoint& cp) {
  const std::string tmp = path + ".tmp";
  {
    H5File h5 = H5File::create(tmp);
    write_checkpoint_group(h5, "/", cp);
    h5.flush();
  }
  std::filesystem::rename(tmp, path);
}

RunCheckpoint read_run_checkpoint(const std::string& path, const std::string& group) {
  if (!std::filesystem::exists(path)) {
    throw std::runtime_error("checkpoint file `" + path + "` does not exist");
  }
  H5File h5 = H5File::open_read(path);
  const std::string g = group == "/" ? std::string() : group;
  const std::string attrs = g.empty() ? std::string("/") : g;
  if (!h5.exists(attrs) || !h5.exists(g + "/particles/x")) {
    throw std::runtime_error("`" + path + "` holds no checkpoint at `" + attrs + "`");
  }
  RunCheckpoint cp;
  cp.scene_toml = h5.read_string_attribute(attrs, "scene_toml");
  cp.state.time = h5.read_double_attribute(attrs, "time");
  // counts are stored as doubles: range-checked before the conversion (out of range it is undefined)
  const auto count = [&](const char* name) {
    const double d = h5.read_double_attribute(attrs, name);
    if (!(d >= -1.0 && d < 9007199254740992.0)) {
      throw std::runtime_error("`" + path + "`: attribute " + name + " = " + std::to_string(d) + " is out of range");
    }
    return static_cast<std::int64_t>(d);
  };
  cp.state.step = count("step");
  cp.state.offset_unwrapped = h5.read_double_attribute(attrs, "offset_unwrapped");
  cp.state.history_doubles = static_cast<std::size_t>(h5.read_double_attribute(attrs, "history_doubles"));
  RunCounters& c = cp.counters;
  c.threads = static_cast<int>(count("run_threads"));
  c.neighbour_builds = count("neighbour_builds");
  c.neighbour_prunes = count("neighbour_prunes");
  c.health = {count("health_checks"),  count("health_warned_checks"), h5.read_double_attribute(attrs, "health_max_ratio"),
              count("health_max_step"), count("health_max_id_i"),     count("health_max_id_j"),
              count("health_first_warn_step")};
  const auto x = unflatten(h5.read_doubles(g + "/particles/x"));
  const auto v = unflatten(h5.read_doubles(g + "/particles/v"));
  const auto w = unflatten(h5.read_doubles(g + "/particles/w"));
  const auto f = unflatten(h5.read_doubles(g + "/particles/f"));
  const auto tau = unflatten(h5.read_doubles(g + "/particles/tau"));
  const auto radius = h5.read_doubles(g + "/particles/radius");
  const auto mass = h5.read_doubles(g + "/particles/mass");
  const auto id = h5.read_int64(g + "/particles/id");
  const auto species = h5.read_int64(g + "/particles/species");
  const auto fixed = h5.read_int64(g + "/particles/fixed");
  // A file that is not what this engine wrote is refused, not read past its end.
  const std::size_t n = x.size();
  if (v.size() != n || w.size() != n || f.size() != n || tau.size() != n || radius.size() != n || mass.size() != n ||
      id.size() != n || species.size() != n || fixed.size() != n) {
    throw std::runtime_error("`" + path + "`: the particle datasets have different lengths");
  }
  if (cp.state.step < 0 || cp.counters.threads < 1) {
    throw std::runtime_error("`" + path + "`: a negative step or fewer than one thread");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!x[i].allFinite() || !v[i].allFinite() || !w[i].allFinite() || !std::isfinite(radius[i]) ||
        !std::isfinite(mass[i])) {
      throw std::runtime_error("`" + path + "`: a non-finite particle state (slot " + std::to_string(i) + ")");
    }
  }
  Particles<3>& p = cp.state.particles;
  for (std::size_t i = 0; i < x.size(); ++i) {
    p.add(x[i], v[i], radius[i], mass[i], static_cast<std::int32_t>(species[i]), fixed[i] != 0);
    p.w[i] = w[i];
    p.f[i] = f[i];
    p.tau[i] = tau[i];
    p.id[i] = id[i];
  }
  for (auto k : h5.read_int64(g + "/history/pair_i")) cp.state.pair_i.push_back(static_cast<std::uint32_t>(k));
  for (auto k : h5.read_int64(g + "/history/pair_j")) cp.state.pair_j.push_back(static_cast<std::uint32_t>(k));
  cp.state.pair_history = h5.read_doubles(g + "/history/pair");
  if (!h5.exists(g + "/history/wall_slot")) {
    throw std::runtime_error("checkpoint `" + path + "` was written by an engine with the dense wall history layout");
  }
  for (auto k : h5.read_int64(g + "/history/wall_index")) cp.state.wall_index.push_back(static_cast<std::uint32_t>(k));
  for (auto k : h5.read_int64(g + "/history/wall_slot")) cp.state.wall_slot.push_back(static_cast<std::uint32_t>(k));
  cp.state.wall_history = h5.read_doubles(g + "/history/wall");
  cp.wall_samples = h5.read_doubles(g + "/wall_samples");
  std::vector<hsize_t> dims;
  const auto rows = h5.read_doubles(g + "/samples", &dims);
  if (dims.size() != 2 || dims[1] != kSampleColumns.size()) {
    throw std::runtime_error("checkpoint `" + path + "` was written by an engine with other sample columns");
  }
  cp.samples.resize(dims[0]);
  for (std::size_t r = 0; r < dims[0]; ++r)
    for (std::size_t c = 0; c < dims[1]; ++c) cp.samples[r].values[c] = rows[r * dims[1] + c];
  return cp;
}

}  // namespace bagnold
