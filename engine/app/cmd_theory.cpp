// `bagnold theory`: kinetic-theory predictions for homogeneous steady simple shear, the curves the
// reproduction suite scores simulations against (REFERENCES.md sec. 1).
//
//   bagnold theory MODEL --e E [--g0 carnahan-starling|lun-savage] [--nu-max 0.64] [--nu SPEC]
//                  [--format csv|json]
//
// Every option is taken as text and parsed here, so that all bad input, including a missing or
// malformed value, leaves with kBadInput and a message naming the option, the value and what is
// allowed (CLI11's own errors would carry its exit codes >= 100).
#include <array>
#include <charconv>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/core.h>

#include "bagnold/theory/dilute_shear.hpp"
#include "bagnold/theory/garzo_dufty1999.hpp"
#include "bagnold/theory/lun1984.hpp"
#include "bagnold/theory/nu_spec.hpp"
#include "bagnold/theory/radial_distribution.hpp"
#include "commands.hpp"

namespace bagnold::cli {
namespace {

constexpr std::array<std::string_view, 3> kModels = {"lun1984", "gd1999", "dilute"};
constexpr std::array<std::string_view, 2> kFormats = {"csv", "json"};

/// Each option collects every value it is given, in any number of occurrences, so that a
/// repeated or empty option is reported here (exit kBadInput) instead of by CLI11.
struct RawOption {
  std::vector<std::string> values;
  CLI::Option* option = nullptr;
};

struct TheoryArgs {
  RawOption model, e, g0, nu_max, nu, format;
};

[[noreturn]] void bad_input(std::string_view option, std::string_view message) {
  throw CLI::ParseError(fmt::format("bagnold theory: {}: {}", option, message), kBadInput);
}

template <std::size_t N>
std::string list(const std::array<std::string_view, N>& names) {
  std::string out;
  for (auto n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

/// The single value of an option, or nullopt if absent; empty or given more than once is bad input.
/// (CLI11 counts values, not occurrences, so `--nu 0.3 0.4` and `--nu 0.3 --nu 0.4` read alike.)
std::optional<std::string> single(const RawOption& o, std::string_view option) {
  if (o.option->count() == 0 && o.values.empty()) return std::nullopt;
  if (o.values.size() > 1) {
    std::string all;
    for (const auto& v : o.values) all += (all.empty() ? "" : " ") + v;
    bad_input(option, fmt::format("got {} values '{}'; allowed one value, given once{}", o.values.size(), all,
                                  option == "--nu" ? " (a list of nu is one value: a,b,c)" : ""));
  }
  if (o.values.empty() || o.values.front().empty()) bad_input(option, "needs a value");
  return o.values.front();
}

double parse_double(const std::string& text, std::string_view option, std::string_view allowed) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    bad_input(option, fmt::format("'{}' is not a number; allowed {}", text, allowed));
  }
  return v;
}

template <class F>
auto as_option(std::string_view option, F&& f) {
  try {
    return f();
  } catch (const std::invalid_argument& x) {
    bad_input(option, x.what());
  } catch (const std::domain_error& x) {
    bad_input(option, x.what());
  }
}

// Shortest text that reads back to the same double.
std::string num(double v) { return fmt::format("{}", v); }

void print_rows(std::string_view model, double e, const theory::RadialDistribution& g0,
                const std::vector<theory::ShearState>& rows, bool json) {
  if (json) {
    fmt::print("{{\"model\":\"{}\",\"e\":{},\"g0\":\"{}\",\"nu_max\":{},\"rows\":[", model, num(e), g0.name(),
               g0.has_nu_max() ? num(g0.nu_limit()) : "null");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      fmt::print("{}{{\"nu\":{},\"T_star\":{},\"S\":{},\"P\":{},\"S_over_P\":{}}}", i ? "," : "", num(r.nu),
                 num(r.T_star), num(r.S), num(r.P), num(r.S_over_P));
    }
    fmt::print("]}}\n");
    return;
  }
  fmt::print("nu,T_star,S,P,S_over_P\n");
  for (const auto& r : rows) {
    fmt::print("{},{},{},{},{}\n", num(r.nu), num(r.T_star), num(r.S), num(r.P), num(r.S_over_P));
  }
}

void run_theory(const TheoryArgs& a, const CLI::App& cmd) {
  for (const auto& extra : cmd.remaining()) {
    bad_input(extra, fmt::format("unknown option or extra argument; allowed: MODEL ({}) and --e, --g0, "
                                 "--nu-max, --nu, --format",
                                 list(kModels)));
  }
  if (a.model.values.size() > 1) {
    std::string all;
    for (const auto& v : a.model.values) all += (all.empty() ? "" : " ") + v;
    bad_input("MODEL", fmt::format("{} positional arguments '{}'; allowed one of {}", a.model.values.size(), all,
                                   list(kModels)));
  }
  const auto model = single(a.model, "MODEL");
  if (!model) bad_input("MODEL", fmt::format("missing; allowed {}", list(kModels)));
  bool known = false;
  for (auto m : kModels) known = known || *model == m;
  if (!known) bad_input("MODEL", fmt::format("'{}' is not a theory; allowed {}", *model, list(kModels)));

  const auto e_text = single(a.e, "--e");
  if (!e_text) bad_input("--e", "missing; the restitution coefficient is required (0 < e <= 1)");
  const double e = parse_double(*e_text, "--e", "0 < e <= 1");
  as_option("--e", [&] { theory::require_restitution(e); });

  const auto format = single(a.format, "--format").value_or("csv");
  if (format != kFormats[0] && format != kFormats[1]) {
    bad_input("--format", fmt::format("'{}' is not a format; allowed {}", format, list(kFormats)));
  }
  const bool json = format == "json";

  const auto g0_text = single(a.g0, "--g0");
  const auto nu_max_text = single(a.nu_max, "--nu-max");
  const auto nu_text = single(a.nu, "--nu");

  if (*model == "dilute") {
    // The nu -> 0 limit has no nu and no g0: refuse them rather than ignore them silently.
    if (nu_text) bad_input("--nu", fmt::format("'{}' given, but model dilute is the nu -> 0 limit and takes no --nu", *nu_text));
    if (g0_text) bad_input("--g0", fmt::format("'{}' given, but model dilute (nu -> 0, g0 = 1) takes no --g0", *g0_text));
    if (nu_max_text) bad_input("--nu-max", fmt::format("'{}' given, but model dilute takes no --nu-max", *nu_max_text));
    const auto d = theory::dilute_simple_shear(e);
    if (json) {
      fmt::print("{{\"model\":\"dilute\",\"e\":{},\"N1_over_p\":{},\"S_over_P\":{}}}\n", num(e), num(d.N1_over_p),
                 num(d.S_over_P));
    } else {
      fmt::print("e,N1_over_p,S_over_P\n{},{},{}\n", num(e), num(d.N1_over_p), num(d.S_over_P));
    }
    return;
  }

  const std::string g0_name = g0_text.value_or(std::string(theory::kG0Names[0]));
  auto g0 = as_option("--g0", [&] { return theory::RadialDistribution::from_name(g0_name); });
  if (nu_max_text) {
    if (!g0.has_nu_max()) {
      bad_input("--nu-max", fmt::format("'{}' given, but only --g0 lun-savage has a nu_max (g0 is {})",
                                        *nu_max_text, g0_name));
    }
    const double nu_max = parse_double(*nu_max_text, "--nu-max", "0 < nu_max <= 0.7405");
    g0 = as_option("--nu-max", [&] { return theory::RadialDistribution::from_name(g0_name, nu_max); });
  }

  if (!nu_text) bad_input("--nu", fmt::format("missing; model {} needs --nu a:b:step or a comma list", *model));
  const auto nus = as_option("--nu", [&] { return theory::parse_nu_spec(*nu_text); });
  for (double nu : nus) as_option("--nu", [&] { g0.require_in_domain(nu); });

  std::vector<theory::ShearState> rows;
  rows.reserve(nus.size());
  for (double nu : nus) {
    // Only e can still be at fault here (e = 1, or a GD99 viscosity that is not positive).
    rows.push_back(as_option("--e", [&] {
      return *model == "lun1984" ? theory::lun1984_simple_shear(e, nu, g0) : theory::gd1999_simple_shear(e, nu, g0);
    }));
    // T* grows as 1/nu^2: at very small nu it overflows a double (and inf is not JSON)
    const auto& r = rows.back();
    if (!std::isfinite(r.T_star) || !std::isfinite(r.S) || !std::isfinite(r.P) || !std::isfinite(r.S_over_P)) {
      bad_input("--nu", fmt::format("nu = {:g} is too small: T*, S or P overflow a double there; the nu -> 0 limit "
                                    "is model dilute",
                                    nu));
    }
  }
  print_rows(*model, e, g0, rows, json);
}

}  // namespace

void register_theory(CLI::App& app) {
  auto args = std::make_shared<TheoryArgs>();
  auto* cmd = app.add_subcommand("theory", "Kinetic-theory T*, S, P of steady simple shear (lun1984, gd1999, dilute)");
  cmd->allow_extras();
  const auto add = [cmd](const char* name, const char* type, RawOption& o, const char* help) {
    o.option = cmd->add_option(name, o.values, help)
                   ->expected(0, CLI::detail::expected_max_vector_size)
                   ->type_name(type);
  };
  add("model", "MODEL", args->model, "lun1984 | gd1999 | dilute");
  add("--e", "E", args->e, "normal restitution, 0 < e <= 1 (e < 1 for lun1984, gd1999)");
  add("--g0", "NAME", args->g0, "radial distribution: carnahan-starling (default) | lun-savage");
  add("--nu-max", "NU_MAX", args->nu_max, "packing limit of lun-savage (default 0.64)");
  add("--nu", "SPEC", args->nu, "solids fractions: a:b:step or a comma list (not for dilute)");
  add("--format", "FORMAT", args->format, "csv (default) | json");
  cmd->callback([args, cmd] { run_theory(*args, *cmd); });
}

}  // namespace bagnold::cli
