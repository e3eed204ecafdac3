#pragma once
// One sample of the momentum flux and the fluctuation energy of a (sheared) periodic cell.
//
// Walton's stress tensor (his eq. for p_ij), positive in compression:
//   p = (1/V) sum_i m_i C_i C_i  +  (1/V) sum_contacts r_ij F_ij,     C_i = v_i - u(x_i)
// where u = gamma_dot (y - y_c) x_hat is the imposed streaming velocity (Lees-Edwards), r_ij the
// nearest-image separation x_i - x_j and F_ij the force on i. Both parts are kept; the contact
// part keeps its antisymmetric piece (non-zero with friction). Temperatures are per unit mass:
// T_ab = sum m C_a C_b / sum m; the rotational one uses the spin fluctuation w - <w>.
//
// A sample is scaled to non-dimensional form by the caller's scales (rho_p d^2 gamma_dot^2 for
// stress, (d gamma_dot)^2 for temperature); unsheared runs use 1 (dimensional).
#include <array>
#include <string_view>

#include "bagnold/box.hpp"
#include "bagnold/contact_tally.hpp"
#include "bagnold/parallel.hpp"
#include "bagnold/particles.hpp"

namespace bagnold {

/// Columns of one sample, in the order of `ShearSample::row()` (also the HDF5 time series names).
inline constexpr std::array<std::string_view, 31> kSampleColumns = {
    "strain",
    "p_xx", "p_yy", "p_zz", "p_xy", "p_yx", "p_xz", "p_zx", "p_yz", "p_zy",  // total
    "pk_xx", "pk_yy", "pk_zz", "pk_xy", "pk_xz", "pk_yz",                    // kinetic (symmetric)
    "T_xx", "T_yy", "T_zz", "T_xy",
    "T_rot",
    "contacts_per_particle", "mean_overlap_over_d", "max_overlap_over_d",
    "ke_translational", "ke_rotational",
    "momentum_x", "momentum_y", "momentum_z",
    "lees_edwards_offset", "time"};

struct ShearScales {
  double stress = 1.0;       ///< rho_p d^2 gamma_dot^2 (or 1)
  double temperature = 1.0;  ///< (d gamma_dot)^2 (or 1)
  double diameter = 1.0;     ///< d
  double strain_rate = 0.0;  ///< gamma_dot (strain = gamma_dot * time)
};

struct ShearSample {
  std::array<double, kSampleColumns.size()> values{};

  /// Measure the state after a step whose contact loop filled `tally`; the passes over the
  /// particles on `threads` threads (one: exactly the serial sums).
  static ShearSample measure(const Particles<3>& p, const Box<3>& box, const ContactTally<3>& tally,
                             double time, const ShearScales& s, int threads = 1) {
    struct Sums {
      Mat3 kin = Mat3::Zero();
      double mass = 0.0;
      Vec3 momentum = Vec3::Zero();
      Vec3 spin_sum = Vec3::Zero();
      double inertia_sum = 0.0;
      std::size_t free = 0;
    };
    const Sums sums = reduce_blocks<Sums>(
        p.size(), threads,
        [&](std::size_t lo, std::size_t hi) {
          Sums a;
          for (std::size_t i = lo; i < hi; ++i) {
            if (p.fixed[i]) continue;
            const Vec3 c = p.v[i] - box.streaming_velocity(p.x[i]);
            a.kin += p.mass[i] * c * c.transpose();
            a.mass += p.mass[i];
            a.momentum += p.mass[i] * c;
            a.spin_sum += p.inertia[i] * p.w[i];
            a.inertia_sum += p.inertia[i];
            ++a.free;
          }
          return a;
        },
        [](Sums a, const Sums& b) {
          a.kin += b.kin;
          a.mass += b.mass;
          a.momentum += b.momentum;
          a.spin_sum += b.spin_sum;
          a.inertia_sum += b.inertia_sum;
          a.free += b.free;
          return a;
        });
    const Mat3& kin = sums.kin;
    const double mass = sums.mass;
    const Vec3& momentum = sums.momentum;
    const std::size_t free = sums.free;
    const Vec3 mean_spin = sums.inertia_sum > 0 ? Vec3(sums.spin_sum / sums.inertia_sum) : Vec3::Zero();
    using Pair = std::array<double, 2>;  // sum I |w - <w>|^2, sum I |w|^2 / 2
    const Pair spin = reduce_blocks<Pair>(
        p.size(), threads,
        [&](std::size_t lo, std::size_t hi) {
          Pair a{0.0, 0.0};
          for (std::size_t i = lo; i < hi; ++i) {
            if (p.fixed[i]) continue;
            a[0] += p.inertia[i] * (p.w[i] - mean_spin).squaredNorm();
            a[1] += 0.5 * p.inertia[i] * p.w[i].squaredNorm();
          }
          return a;
        },
        [](const Pair& a, const Pair& b) { return Pair{a[0] + b[0], a[1] + b[1]}; });
    const double rot = spin[0], ke_rot = spin[1];
    const double V = box.volume();
    const Mat3 pk = kin / V / s.stress;
    const Mat3 pt = (kin + tally.contact_stress_sum) / V / s.stress;
    const Mat3 T = kin / mass / s.temperature;

    SampleParts parts;
    parts.strain = s.strain_rate * time;
    parts.total = pt;
    parts.kinetic = pk;
    parts.temperature = T;
    parts.t_rot = rot / (3.0 * mass) / s.temperature;
    parts.contacts_per_particle = free ? 2.0 * tally.contacts / static_cast<double>(free) : 0.0;
    parts.mean_overlap_over_d = tally.contacts ? tally.overlap_sum / tally.contacts / s.diameter : 0.0;
    parts.max_overlap_over_d = tally.overlap_max / s.diameter;
    parts.ke_translational = 0.5 * kin.trace();
    parts.ke_rotational = ke_rot;
    parts.momentum = momentum;
    parts.lees_edwards_offset = box.offset();
    parts.time = time;
    return from_parts(parts);
  }

  /// What one sample holds, already in the scales of ShearScales (tensors non-dimensional).
  struct SampleParts {
    double strain = 0.0;
    Mat3 total = Mat3::Zero(), kinetic = Mat3::Zero(), temperature = Mat3::Zero();
    double t_rot = 0.0, contacts_per_particle = 0.0, mean_overlap_over_d = 0.0, max_overlap_over_d = 0.0;
    double ke_translational = 0.0, ke_rotational = 0.0;
    Vec3 momentum = Vec3::Zero();
    double lees_edwards_offset = 0.0, time = 0.0;
  };

  /// The one place that lays the columns out in kSampleColumns' order (every engine samples
  /// through it: the soft engine's measure(), the event-driven engine's sample()).
  static ShearSample from_parts(const SampleParts& q) {
    ShearSample out;
    auto& v = out.values;
    std::size_t k = 0;
    const Mat3& pt = q.total;
    const Mat3& pk = q.kinetic;
    const Mat3& T = q.temperature;
    v[k++] = q.strain;
    v[k++] = pt(0, 0); v[k++] = pt(1, 1); v[k++] = pt(2, 2);
    v[k++] = pt(0, 1); v[k++] = pt(1, 0); v[k++] = pt(0, 2); v[k++] = pt(2, 0);
    v[k++] = pt(1, 2); v[k++] = pt(2, 1);
    v[k++] = pk(0, 0); v[k++] = pk(1, 1); v[k++] = pk(2, 2);
    v[k++] = pk(0, 1); v[k++] = pk(0, 2); v[k++] = pk(1, 2);
    v[k++] = T(0, 0); v[k++] = T(1, 1); v[k++] = T(2, 2); v[k++] = T(0, 1);
    v[k++] = q.t_rot;
    v[k++] = q.contacts_per_particle;
    v[k++] = q.mean_overlap_over_d;
    v[k++] = q.max_overlap_over_d;
    v[k++] = q.ke_translational;
    v[k++] = q.ke_rotational;
    v[k++] = q.momentum[0]; v[k++] = q.momentum[1]; v[k++] = q.momentum[2];
    v[k++] = q.lees_edwards_offset;
    v[k++] = q.time;
    return out;
  }

  double get(std::string_view name) const {
    for (std::size_t k = 0; k < kSampleColumns.size(); ++k) {
      if (kSampleColumns[k] == name) return values[k];
    }
    return std::numeric_limits<double>::quiet_NaN();
  }
};

/// Index of a column by name (compile-time friendly lookup for the statistics code).
constexpr std::size_t column_index(std::string_view name) {
  for (std::size_t k = 0; k < kSampleColumns.size(); ++k) {
    if (kSampleColumns[k] == name) return k;
  }
  return kSampleColumns.size();
}

}  // namespace bagnold
