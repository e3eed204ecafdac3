#include "bagnold/init/random_placement.hpp"

#include <random>

namespace bagnold {

namespace {

/// Attempts per sphere before a region counts as full: far above what a loose region needs
/// (RSA slows down only near its jamming limit).
constexpr int kAttemptsPerSphere = 2000;

bool clear_of(const PlacedSpheres& placed, const Box<3>& box, const Vec3& x, double r) {
  for (std::size_t k = 0; k < placed.x.size(); ++k) {
    const double reach = r + placed.radius[k];
    if (box.image(x - placed.x[k]).r2 < reach * reach) return false;
  }
  return true;
}

template <class Draw>
bool add_spheres(PlacedSpheres& placed, const Box<3>& box, std::int64_t count, double radius, Draw draw,
                 const PlacementRule& allowed) {
  for (std::int64_t n = 0; n < count; ++n) {
    bool done = false;
    for (int attempt = 0; attempt < kAttemptsPerSphere && !done; ++attempt) {
      const Vec3 x = draw();
      if ((!allowed || allowed(x, radius)) && clear_of(placed, box, x, radius)) {
        placed.x.push_back(x);
        placed.radius.push_back(radius);
        done = true;
      }
    }
    if (!done) return false;
  }
  return true;
}

/// A uniform coordinate along axis d: the whole period if periodic, else clear of its sides by r.
double along(const Box<3>& box, int d, double r, double u01) {
  const double margin = box.periodic(d) ? 0.0 : r;
  return box.lo()[d] + margin + u01 * (box.length()[d] - 2.0 * margin);
}

}  // namespace

bool random_monolayer(PlacedSpheres& placed, const Box<3>& box, std::int64_t count, double radius, double y_c,
                      std::uint64_t seed, const PlacementRule& allowed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return add_spheres(placed, box, count, radius, [&] {
    const double x = along(box, 0, radius, u(rng));
    return Vec3(x, y_c, along(box, 2, radius, u(rng)));
  }, allowed);
}

bool random_fill(PlacedSpheres& placed, const Box<3>& box, std::int64_t count, double radius, double y_lo,
                 double y_hi, std::uint64_t seed, const PlacementRule& allowed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return add_spheres(placed, box, count, radius, [&] {
    const double x = along(box, 0, radius, u(rng));
    const double y = y_lo + u(rng) * (y_hi - y_lo);
    return Vec3(x, y, along(box, 2, radius, u(rng)));
  }, allowed);
}

}  // namespace bagnold
