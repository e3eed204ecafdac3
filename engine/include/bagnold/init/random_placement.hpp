#pragma once
// Loose initial states for gravity flows, by random sequential addition: each new sphere is put
// at a uniformly random position in its region and kept only if it overlaps nothing placed so far
// (periodic sides through the Box's images); a region that cannot take its count within the
// attempt budget is an error, never a silent shortfall.
//
//   random_monolayer: fixed spheres of one radius with centres on the plane y = y_c, placed in x
//                     and z until `count` are in (a rough base: Silbert et al. 2001; Weinhart et al.
//                     2012 use a random layer of fixed spheres);
//   random_fill:      `count` spheres with centres in y_lo <= y <= y_hi, clear of everything
//                     already there (the base, earlier fills, listed particles).
//
// The jamming limit of random sequential addition of disks is an area fraction of 0.547 (Feder
// 1980), so a monolayer's count is best chosen below ~0.5 of the base area over pi r^2; the 3-D
// limit is a solids fraction of 0.385 (Cooper 1988), well above a loose filling's.
#include <cstdint>
#include <functional>
#include <vector>

#include "bagnold/box.hpp"
#include "bagnold/vec.hpp"

namespace bagnold {

struct PlacedSpheres {
  std::vector<Vec3> x;
  std::vector<double> radius;
};

/// Whether a sphere (centre, radius) may go there besides not overlapping the placed ones (e.g.
/// clear of the walls); empty: anywhere.
using PlacementRule = std::function<bool(const Vec3&, double)>;

/// Adds `count` spheres of `radius` with centres at height y_c to `placed`; false if the attempts
/// ran out (the placed ones stay, for the message).
bool random_monolayer(PlacedSpheres& placed, const Box<3>& box, std::int64_t count, double radius, double y_c,
                      std::uint64_t seed, const PlacementRule& allowed = {});

/// Adds `count` spheres of `radius` with centres in [y_lo, y_hi] to `placed`; false if the
/// attempts ran out.
bool random_fill(PlacedSpheres& placed, const Box<3>& box, std::int64_t count, double radius, double y_lo,
                 double y_hi, std::uint64_t seed, const PlacementRule& allowed = {});

}  // namespace bagnold
