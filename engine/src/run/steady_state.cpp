#include "bagnold/run/steady_state.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "bagnold/stats/block_average.hpp"

namespace bagnold {

namespace {

using Getter = std::function<double(const ShearSample&)>;

Getter col(std::string_view name) {
  const std::size_t k = column_index(name);
  return [k](const ShearSample& s) { return s.values[k]; };
}

SteadyValue from_block(const BlockEstimate& b) {
  return {b.mean, b.std_error, b.block_size, b.n_blocks, b.plateau, b.dof};
}

}  // namespace

SteadyState steady_state(std::span<const ShearSample> samples, const std::string& axis, double transient) {
  SteadyState out;
  std::vector<double> t(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) t[i] = samples[i].get(axis);
  out.first_kept = first_index_after(t, transient);
  const auto kept = samples.subspan(out.first_kept);
  out.n_kept = kept.size();
  if (kept.size() < 2) return out;

  auto series = [&](const Getter& g) {
    std::vector<double> x(kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i) x[i] = g(kept[i]);
    return x;
  };
  auto linear = [&](const std::string& name, const Getter& g) {
    const auto x = series(g);
    out.values[name] = from_block(block_average(x));
  };
  auto ratio = [&](const std::string& name, const Getter& num, const Getter& den) {
    const auto a = series(num), b = series(den);
    double ma = 0, mb = 0;
    for (std::size_t i = 0; i < a.size(); ++i) { ma += a[i]; mb += b[i]; }
    ma /= a.size();
    mb /= b.size();
    if (mb == 0.0) return;
    const double r = ma / mb;
    std::vector<double> z(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) z[i] = a[i] - r * b[i];
    const BlockEstimate bz = block_average(z);
    out.values[name] = {r, bz.std_error / std::abs(mb), bz.block_size, bz.n_blocks, bz.plateau, bz.dof};
  };

  const Getter pxy = col("p_xy"), pkxy = col("pk_xy");
  const Getter S = [pxy](const ShearSample& s) { return -pxy(s); };
  const Getter P = [](const ShearSample& s) { return (s.get("p_xx") + s.get("p_yy") + s.get("p_zz")) / 3.0; };
  const Getter Pk = [](const ShearSample& s) { return (s.get("pk_xx") + s.get("pk_yy") + s.get("pk_zz")) / 3.0; };
  const Getter Sk = [pkxy](const ShearSample& s) { return -pkxy(s); };
  const Getter Sc = [pxy, pkxy](const ShearSample& s) { return -(pxy(s) - pkxy(s)); };
  const Getter Pc = [P, Pk](const ShearSample& s) { return P(s) - Pk(s); };
  const Getter T = [](const ShearSample& s) { return (s.get("T_xx") + s.get("T_yy") + s.get("T_zz")) / 3.0; };

  linear("S", S);
  linear("P", P);
  linear("T_star", T);
  linear("S_kinetic", Sk);
  linear("S_contact", Sc);
  linear("P_kinetic", Pk);
  linear("P_contact", Pc);
  for (const char* c : {"p_xx", "p_yy", "p_zz", "p_xy", "p_yx", "p_xz", "p_zx", "p_yz", "p_zy",
                        "T_xx", "T_yy", "T_zz", "T_xy", "contacts_per_particle", "mean_overlap_over_d"}) {
    linear(c, col(c));
  }
  linear("T_rot_star", col("T_rot"));
  linear("S_asymmetry", [](const ShearSample& s) { return s.get("p_xy") - s.get("p_yx"); });
  ratio("N1_over_p", [](const ShearSample& s) { return s.get("p_xx") - s.get("p_yy"); }, P);
  ratio("N2_over_p", [](const ShearSample& s) { return s.get("p_yy") - s.get("p_zz"); }, P);
  ratio("S_over_P", S, P);
  ratio("Txx_over_Tyy", col("T_xx"), col("T_yy"));
  ratio("kinetic_fraction_S", Sk, S);
  ratio("kinetic_fraction_P", Pk, P);

  double worst = 0.0;
  for (const auto& s : kept) worst = std::max(worst, s.get("max_overlap_over_d"));
  out.values["max_overlap_over_d"] = {worst, 0.0, 0, 0, true, 0.0};
  return out;
}

}  // namespace bagnold
