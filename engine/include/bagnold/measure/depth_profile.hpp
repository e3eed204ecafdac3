#pragma once
// Coarse-grained depth profiles of one snapshot (Goldhirsch 2010; Weinhart et al. 2012): fields
// on a grid in y (normal to a base), averaged over x and z, from the particles and the contacts
// of one state, with the kernel of gaussian_kernel.hpp. A := L_x L_z is the base area.
//
//   rho(y)      = sum_i m_i phi(y - y_i) / A                 mass density
//   nu(y)       = sum_i V_i phi(y - y_i) / A                 solids fraction (V_i the volume)
//   j(y)        = sum_i m_i v_i phi(y - y_i) / A             momentum density; V = j / rho
//   sigma_k(y)  = sum_i m_i v_i v_i phi(y - y_i) / A - rho V V
//                                                             kinetic stress about the LOCAL mean
//                                                             velocity V(y) (not a streaming profile)
//   sigma_c(y)  = sum_contacts r (x) f  segment(y_i, y_other, y) / A
//                                                             contact stress, each contact's share
//                                                             spread along the line it acts over
//   T(y)        = tr(sigma_k) / (3 rho)                      granular temperature
//
// Conventions as in the engine's bulk stress (ARCHITECTURE.md): momentum flux, positive in
// compression; for a pair r = x_i - x_j (through the periodic image used) and f the force on i;
// for a wall contact r = x_i - x_contact and f the wall's force on i, spread from the centre to
// the contact point (MercuryDPM's "Stress1", the choice of Weinhart et al. 2012). The component
// order is (r_a f_b), as p_ab of the bulk tally. The grid holds cell averages (gaussian_kernel.hpp
// says why), so each density's cells times dy sum to its bulk total per base area exactly:
// int rho dy = M / A, int sigma_c dy = sum r (x) f / A (the bulk virial times the height).
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "bagnold/measure/gaussian_kernel.hpp"

namespace bagnold {

/// Cells centred on y_k = y0 + k dy, k = 0 .. n-1, each dy wide.
struct DepthGrid {
  double y0 = 0.0;
  double dy = 1.0;
  std::size_t n = 0;
  double y(std::size_t k) const { return y0 + static_cast<double>(k) * dy; }
  double lo(std::size_t k) const { return y(k) - 0.5 * dy; }
  double hi(std::size_t k) const { return y(k) + 0.5 * dy; }
};

/// One snapshot's fields on the grid (see the top comment).
struct DepthProfile {
  std::vector<double> rho, nu, temperature;
  std::vector<Eigen::Vector3d> velocity;
  std::vector<Eigen::Matrix3d> kinetic_stress, contact_stress;
};

class DepthProfileAccumulator {
 public:
  DepthProfileAccumulator(DepthGrid grid, GaussianKernel1D kernel)
      : grid_(grid), kernel_(kernel), mass_(grid.n, 0.0), volume_(grid.n, 0.0),
        momentum_(grid.n, Eigen::Vector3d::Zero()), mvv_(grid.n, Eigen::Matrix3d::Zero()),
        contact_(grid.n, Eigen::Matrix3d::Zero()) {}

  const DepthGrid& grid() const { return grid_; }
  const GaussianKernel1D& kernel() const { return kernel_; }

  void add_particle(double y, double mass, double volume, const Eigen::Vector3d& v) {
    const auto [lo, hi] = bins_near(y, y);
    const Eigen::Matrix3d vv = v * v.transpose();
    for (std::size_t k = lo; k < hi; ++k) {
      const double phi = kernel_.cell_weight(grid_.lo(k), grid_.hi(k), y);
      if (phi == 0.0) continue;
      mass_[k] += mass * phi;
      volume_[k] += volume * phi;
      momentum_[k] += (mass * phi) * v;
      mvv_[k] += (mass * phi) * vv;
    }
  }

  /// A contact acting over the segment from y_i (the particle's centre) to y_other (the
  /// partner's centre, or a wall's contact point): r = x_i - x_other, f the force on i.
  void add_contact(double y_i, double y_other, const Eigen::Vector3d& r, const Eigen::Vector3d& f) {
    const auto [lo, hi] = bins_near(std::min(y_i, y_other), std::max(y_i, y_other));
    const Eigen::Matrix3d rf = r * f.transpose();
    for (std::size_t k = lo; k < hi; ++k) {
      const double s = kernel_.cell_segment(grid_.lo(k), grid_.hi(k), y_i, y_other);
      if (s != 0.0) contact_[k] += s * rf;
    }
  }

  /// Add another accumulator's sums (same grid and kernel): snapshots summed for a time average.
  void add(const DepthProfileAccumulator& o) {
    for (std::size_t k = 0; k < grid_.n; ++k) {
      mass_[k] += o.mass_[k];
      volume_[k] += o.volume_[k];
      momentum_[k] += o.momentum_[k];
      mvv_[k] += o.mvv_[k];
      contact_[k] += o.contact_[k];
    }
  }

  /// The fields, per base area `area` (L_x L_z); for a time average of n snapshots summed into
  /// this accumulator, pass n L_x L_z (then u = <j>/<rho>, and the kinetic stress is about it).
  DepthProfile finish(double area) const {
    DepthProfile out;
    const std::size_t n = grid_.n;
    out.rho.resize(n);
    out.nu.resize(n);
    out.temperature.resize(n);
    out.velocity.resize(n);
    out.kinetic_stress.resize(n);
    out.contact_stress.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double rho = mass_[k] / area;
      const Eigen::Vector3d V = mass_[k] > 0.0 ? Eigen::Vector3d(momentum_[k] / mass_[k]) : Eigen::Vector3d::Zero();
      // sum m v v - M V V in one pass of the sums: the second moment about the local mean
      const Eigen::Matrix3d kin = (mvv_[k] - mass_[k] * (V * V.transpose())) / area;
      out.rho[k] = rho;
      out.nu[k] = volume_[k] / area;
      out.velocity[k] = V;
      out.kinetic_stress[k] = kin;
      out.contact_stress[k] = contact_[k] / area;
      out.temperature[k] = rho > 0.0 ? kin.trace() / (3.0 * rho) : 0.0;
    }
    return out;
  }

 private:
  /// Cell indices [lo, hi) of the cells reaching within the cutoff of [a, b].
  std::pair<std::size_t, std::size_t> bins_near(double a, double b) const {
    const double first = std::floor((a - kernel_.cutoff() - grid_.y0) / grid_.dy);
    const double last = std::ceil((b + kernel_.cutoff() - grid_.y0) / grid_.dy);
    const double n = static_cast<double>(grid_.n);
    const auto lo = static_cast<std::size_t>(std::clamp(first, 0.0, n));
    const auto hi = static_cast<std::size_t>(std::clamp(last + 1.0, 0.0, n));
    return {lo, std::max(lo, hi)};
  }

  DepthGrid grid_;
  GaussianKernel1D kernel_;
  std::vector<double> mass_, volume_;
  std::vector<Eigen::Vector3d> momentum_;
  std::vector<Eigen::Matrix3d> mvv_, contact_;
};

}  // namespace bagnold
