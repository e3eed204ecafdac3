#include "bagnold/init/packing.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "bagnold/neighbour_list.hpp"
#include "bagnold/particles.hpp"

namespace bagnold {

namespace {

// The pair list of the packer, rebuilt only when it may miss a touching pair: it lists pairs
// within reach + skin at its build, and a pair's gap can have shrunk since by at most twice the
// largest displacement plus twice the largest radius growth. Rebuilding every sweep (as before)
// was 80 % of the start-up of a large run (6x faster at N = 1000, 5x at 10 000). The list is a
// superset of the touching pairs in the same row order; packings differ from the rebuild-every-
// sweep version only by rounding (1e-13: pairs touching by ~1e-16, which a list cut exactly at
// contact could drop, are now kept).
class PackingPairs {
 public:
  explicit PackingPairs(std::size_t n, double skin) : nl_(skin), moved_(n, Vec3::Zero()) {}

  const NeighbourList<3>& current(const Particles<3>& p, const Box<3>& box) {
    const double grown = p.max_radius() - radius_at_build_;
    if (!built_ || 2.0 * std::sqrt(max_moved2_) + 2.0 * grown > nl_.skin()) {
      nl_.build(p, box);
      built_ = true;
      radius_at_build_ = p.max_radius();
      std::fill(moved_.begin(), moved_.end(), Vec3::Zero());
      max_moved2_ = 0.0;
    }
    return nl_;
  }

  void moved(std::size_t i, const Vec3& dx) {
    moved_[i] += dx;
    max_moved2_ = std::max(max_moved2_, moved_[i].squaredNorm());
  }

 private:
  NeighbourList<3> nl_;
  std::vector<Vec3> moved_;
  double max_moved2_ = 0.0;
  double radius_at_build_ = 0.0;
  bool built_ = false;
};

// One Jacobi sweep: returns the largest relative overlap found; pushes only if it exceeds `tol`,
// so a returned value <= tol describes the configuration as it is left.
double push_apart(Particles<3>& p, const Box<3>& box, PackingPairs& pairs, std::vector<Vec3>& dx,
                  double tol) {
  const NeighbourList<3>& nl = pairs.current(p, box);
  std::fill(dx.begin(), dx.end(), Vec3::Zero());
  double worst = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (auto k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
      const std::size_t j = nl.partner[k];
      const Vec3 dr = box.image(p.x[i] - p.x[j]).dr;
      const double reach = p.radius[i] + p.radius[j];
      const double dist = dr.norm();
      if (dist >= reach) continue;
      worst = std::max(worst, (reach - dist) / reach);
      // Slightly over-correct (factor 0.55 each instead of 0.5) so neighbours do not re-touch.
      const Vec3 n = dist > 0.0 ? Vec3(dr / dist) : Vec3::UnitX();
      const Vec3 push = 0.55 * (reach - dist) * n;
      dx[i] += push;
      dx[j] -= push;
    }
  }
  if (worst <= tol) return worst;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] += dx[i];
    box.wrap(p.x[i], p.v[i]);
    pairs.moved(i, dx[i]);
  }
  return worst;
}

}  // namespace

double max_relative_overlap(const std::vector<Vec3>& x, const std::vector<double>& radii, const Box<3>& box) {
  double worst = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double reach = radii[i] + radii[j];
      const double dist = box.image(x[i] - x[j]).dr.norm();
      if (dist < reach) worst = std::max(worst, (reach - dist) / reach);
    }
  }
  return worst;
}

std::vector<Vec3> random_packing(const std::vector<double>& radii, const Box<3>& box,
                                 std::uint64_t seed, const PackingOptions& options) {
  const std::size_t n = radii.size();
  double solid = 0.0;
  for (double r : radii) solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double nu = solid / box.volume();
  if (nu >= 0.64) {
    throw std::runtime_error(fmt::format(
        "solids fraction {:.4f} is at or above random close packing (0.64): no random packing", nu));
  }

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles<3> p;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 x;
    for (int d = 0; d < 3; ++d) x[d] = box.lo()[d] + u(rng) * box.length()[d];
    p.add(x, Vec3::Zero(), radii[i], 1.0);
  }
  // Start at a scale where the packing is dilute (nu_0 = 0.05), grow by at most 2 % in radius a
  // stage; a stage starts only when the previous one is overlap-free to within 10x tolerance.
  double scale = std::min(1.0, std::cbrt(0.05 / nu));
  double r_max = 0.0;
  for (double r : radii) r_max = std::max(r_max, r);
  PackingPairs pairs(n, 0.3 * r_max);
  std::vector<Vec3> dx(n);
  int sweeps = 0;
  for (;;) {
    for (std::size_t i = 0; i < n; ++i) p.radius[i] = scale * radii[i];
    const bool final_stage = scale >= 1.0;
    const double stage_tol = final_stage ? options.tolerance : 10.0 * options.tolerance;
    double worst = 1.0;
    while (worst > stage_tol) {
      if (++sweeps > options.max_sweeps) {
        throw std::runtime_error(fmt::format(
            "could not pack {} particles at solids fraction {:.4f}: overlaps remain after {} sweeps "
            "(reached radius scale {:.4f})",
            n, nu, options.max_sweeps, scale));
      }
      worst = push_apart(p, box, pairs, dx, stage_tol);
    }
    if (final_stage) break;
    scale = std::min(1.0, scale * 1.02);
  }
  return p.x;
}

}  // namespace bagnold
