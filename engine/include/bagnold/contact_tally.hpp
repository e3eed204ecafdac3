#pragma once
// What the force passes record when a measurement asked for it (and only then).
//
// contact_stress_sum = sum over contacts of r (x) F, F the force on particle i: for a pair
// r = x_i - x_j (nearest image), for a wall contact r = x_i - x_c with x_c the contact point on
// the wall's surface (walls/wall_contact.hpp). Divided by the volume it is the contact part of
// the momentum flux, positive in compression (Walton's eq. for p_ij; the wall is a body outside
// the particles whose branch vector is zero). Rows are r, columns are F, so with friction the
// tensor is not symmetric and both off-diagonal parts are kept.
// wall_loads[w]: the total force on wall w and its torque about the wall's reference point
// (walls/*.hpp), summed over its contacts; empty in scenes without walls.
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <vector>

#include "bagnold/vec.hpp"

namespace bagnold {

template <int D>
struct WallLoad {
  Vec<D> force = Vec<D>::Zero();      ///< on the wall (minus the sum of its contact forces on particles)
  AngVec<D> torque = AngVec<D>::Zero();  ///< on the wall, about its reference point
  std::size_t contacts = 0;

  void add(const WallLoad& o) {
    force += o.force;
    torque += o.torque;
    contacts += o.contacts;
  }
};

/// One contact as a depth profile sees it (measure/depth_profile.hpp): it acts over the segment
/// from y_i (a free particle's centre) to y_other (its free partner's centre, or the contact
/// point on a wall or a fixed particle: MercuryDPM's "Stress1"), with branch r = x_i - x_other
/// and f the force on i.
template <int D>
struct KeptContact {
  double y_i, y_other;
  Vec<D> r, f;
};

template <int D>
struct ContactTally {
  Eigen::Matrix<double, D, D> contact_stress_sum = Eigen::Matrix<double, D, D>::Zero();
  std::size_t contacts = 0;       ///< particle-particle contacts
  std::size_t wall_contacts = 0;
  double overlap_sum = 0.0;       ///< sum of overlaps over particle-particle contacts
  double overlap_max = 0.0;       ///< largest overlap, any contact
  double overlap_max_ratio = 0.0; ///< largest overlap / (r_i + r_j) (wall: / (2 r_i))
  std::size_t worst_i = 0;        ///< slots of the pair with the largest overlap ratio
  std::size_t worst_j = 0;        ///< (== worst_i for a wall contact)
  std::vector<WallLoad<D>> wall_loads;  ///< per wall (sized by the wall pass)
  bool keep_contacts = false;             ///< fill `contacts_kept` (a depth profile asked for them)
  std::vector<KeptContact<D>> contacts_kept;

  void merge(const ContactTally& o) {
    contact_stress_sum += o.contact_stress_sum;
    contacts += o.contacts;
    wall_contacts += o.wall_contacts;
    overlap_sum += o.overlap_sum;
    overlap_max = std::max(overlap_max, o.overlap_max);
    if (o.overlap_max_ratio > overlap_max_ratio) {
      overlap_max_ratio = o.overlap_max_ratio;
      worst_i = o.worst_i;
      worst_j = o.worst_j;
    }
    if (wall_loads.size() < o.wall_loads.size()) wall_loads.resize(o.wall_loads.size());
    for (std::size_t w = 0; w < o.wall_loads.size(); ++w) wall_loads[w].add(o.wall_loads[w]);
    contacts_kept.insert(contacts_kept.end(), o.contacts_kept.begin(), o.contacts_kept.end());
  }

  /// A particle-particle contact at the middle of its overlap (as the torques take it): x_i
  /// minus (r_i - overlap/2) along the unit normal n from j to i.
  void keep_pair(const Vec<D>& x_i, const Vec<D>& dr, double r_i, double overlap, bool i_fixed, bool j_fixed,
                 const Vec<D>& force_on_i) {
    if (!i_fixed && !j_fixed) {
      contacts_kept.push_back({x_i[1], x_i[1] - dr[1], dr, force_on_i});
      return;
    }
    const Vec<D> point = x_i - (r_i - 0.5 * overlap) / dr.norm() * dr;
    if (!i_fixed) {
      contacts_kept.push_back({x_i[1], point[1], x_i - point, force_on_i});
    } else {
      const Vec<D> x_j = x_i - dr;  // the image of j the pair uses
      contacts_kept.push_back({x_j[1], point[1], x_j - point, -force_on_i});
    }
  }

  void record_overlap(double overlap, double ratio, std::size_t i, std::size_t j) {
    overlap_max = std::max(overlap_max, overlap);
    if (ratio > overlap_max_ratio) {
      overlap_max_ratio = ratio;
      worst_i = i;
      worst_j = j;
    }
  }
};

}  // namespace bagnold
