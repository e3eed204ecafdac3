#include "bagnold/scene/strict_table.hpp"

#include <fmt/core.h>

#include <cmath>
#include <sstream>

namespace bagnold {

std::string describe(const toml::node& node) {
  std::ostringstream s;
  if (node.is_string()) {
    s << '"' << node.as_string()->get() << '"';
  } else if (auto* t = node.as_table()) {
    s << "a table";
    (void)t;
  } else if (auto* a = node.as_array()) {
    s << *a;
  } else if (auto* f = node.as_floating_point()) {
    // the shortest form that reads back the same (0.3, not 0.29999999999999999), still a float
    std::string text = fmt::format("{}", f->get());
    if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
    s << text;
  } else {
    node.visit([&](auto&& v) { s << v; });
  }
  return s.str();
}

StrictTable::StrictTable(const toml::table* table, std::string path)
    : table_(table), path_(std::move(path)) {}

std::string StrictTable::name(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool StrictTable::has(const std::string& key) const { return table_ && table_->contains(key); }

const toml::node* StrictTable::get(const std::string& key) {
  used_.insert(key);
  return table_ ? table_->get(key) : nullptr;
}

void StrictTable::fail(const std::string& key, const std::string& value,
                       const std::string& allowed) const {
  throw SceneError(fmt::format("scene key `{}` = {}: {}", name(key), value, allowed));
}

StrictTable StrictTable::table(const std::string& key, bool required) {
  const toml::node* n = get(key);
  if (!n) {
    if (required) throw SceneError(fmt::format("scene table [{}] is missing (required)", name(key)));
    return StrictTable(nullptr, name(key));
  }
  if (!n->is_table()) fail(key, describe(*n), "must be a table");
  return StrictTable(n->as_table(), name(key));
}

double StrictTable::number(const std::string& key, std::optional<double> fallback) {
  const toml::node* n = get(key);
  if (!n) {
    if (fallback) return *fallback;
    throw SceneError(fmt::format("scene key `{}` is missing (required number)", name(key)));
  }
  if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) return *v;
  fail(key, describe(*n), "must be a number");
}

double StrictTable::number_in(const std::string& key, double lo, double hi,
                              std::optional<double> fallback, bool lo_open, bool hi_open) {
  const double v = number(key, fallback);
  // No scene quantity is infinite: an unbounded range means "any finite value".
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    fail(key, fmt::format("{}", v),
         fmt::format("must be {}in {}{}, {}{}", std::isfinite(hi) ? "" : "a finite number ", lo_open ? "(" : "[", lo, hi,
                     hi_open || !std::isfinite(hi) ? ")" : "]"));
  }
  return v;
}

std::int64_t StrictTable::integer_in(const std::string& key, std::int64_t lo, std::int64_t hi,
                                     std::optional<std::int64_t> fallback) {
  const toml::node* n = get(key);
  std::int64_t v;
  if (!n) {
    if (!fallback) throw SceneError(fmt::format("scene key `{}` is missing (required integer)", name(key)));
    v = *fallback;
  } else if (n->is_integer()) {
    v = n->as_integer()->get();
  } else {
    fail(key, describe(*n), fmt::format("must be an integer in [{}, {}]", lo, hi));
  }
  if (v < lo || v > hi) fail(key, fmt::format("{}", v), fmt::format("must be an integer in [{}, {}]", lo, hi));
  return v;
}

bool StrictTable::boolean(const std::string& key, std::optional<bool> fallback) {
  const toml::node* n = get(key);
  if (!n) {
    if (fallback) return *fallback;
    throw SceneError(fmt::format("scene key `{}` is missing (required true/false)", name(key)));
  }
  if (!n->is_boolean()) fail(key, describe(*n), "must be true or false");
  return n->as_boolean()->get();
}

std::string StrictTable::string(const std::string& key, std::optional<std::string> fallback) {
  const toml::node* n = get(key);
  if (!n) {
    if (fallback) return *fallback;
    throw SceneError(fmt::format("scene key `{}` is missing (required string)", name(key)));
  }
  if (!n->is_string()) fail(key, describe(*n), "must be a string");
  return n->as_string()->get();
}

std::string StrictTable::choice(const std::string& key, const std::vector<std::string>& allowed,
                                std::optional<std::string> fallback) {
  const std::string v = string(key, fallback);
  for (const auto& a : allowed) {
    if (a == v) return v;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
  fail(key, '"' + v + '"', "must be one of " + list);
}

std::vector<double> StrictTable::numbers(const std::string& key, std::size_t count,
                                         std::optional<std::vector<double>> fallback) {
  const toml::node* n = get(key);
  if (!n) {
    if (fallback) return *fallback;
    throw SceneError(fmt::format("scene key `{}` is missing (required array of {} numbers)", name(key), count));
  }
  const toml::array* a = n->as_array();
  if (!a || a->size() != count) fail(key, describe(*n), fmt::format("must be an array of {} numbers", count));
  std::vector<double> out;
  for (const auto& el : *a) {
    auto v = el.value<double>();
    if (!v || !(el.is_floating_point() || el.is_integer())) {
      fail(key, describe(*n), fmt::format("must be an array of {} numbers", count));
    }
    out.push_back(*v);
  }
  return out;
}

std::vector<bool> StrictTable::booleans(const std::string& key, std::size_t count,
                                        std::optional<std::vector<bool>> fallback) {
  const toml::node* n = get(key);
  if (!n) {
    if (fallback) return *fallback;
    throw SceneError(fmt::format("scene key `{}` is missing (required array of {} true/false)", name(key), count));
  }
  const toml::array* a = n->as_array();
  if (!a || a->size() != count) fail(key, describe(*n), fmt::format("must be an array of {} true/false", count));
  std::vector<bool> out;
  for (const auto& el : *a) {
    if (!el.is_boolean()) fail(key, describe(*n), fmt::format("must be an array of {} true/false", count));
    out.push_back(el.as_boolean()->get());
  }
  return out;
}

std::vector<StrictTable> StrictTable::tables(const std::string& key) {
  const toml::node* n = get(key);
  std::vector<StrictTable> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  // an empty array is an array of no tables: the caller says whether it needs entries
  if (!a || (!a->empty() && !a->is_array_of_tables())) fail(key, describe(*n), "must be an array of tables ([[...]])");
  for (std::size_t k = 0; k < a->size(); ++k) {
    out.emplace_back(a->get(k)->as_table(), fmt::format("{}[{}]", name(key), k));
  }
  return out;
}

void StrictTable::reject_unknown(const std::vector<std::pair<std::string, std::string>>& misplaced) const {
  if (!table_) return;
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (used_.count(key)) continue;
    for (const auto& [known, needs] : misplaced) {
      if (known == key) {
        throw SceneError(fmt::format("scene key `{}` = {}: not used in this scene: {}", name(key), describe(v), needs));
      }
    }
    throw SceneError(fmt::format("scene key `{}` = {}: unknown key (check the spelling; "
                                 "every key: engine/docs/scene_reference.md)",
                                 name(key), describe(v)));
  }
}

}  // namespace bagnold
