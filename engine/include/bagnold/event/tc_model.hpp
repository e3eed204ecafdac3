#pragma once
// The collapse guard of the event-driven engine: the TC model of Luding & McNamara (1998),
// "How to handle the inelastic collapse of a dissipative hard-sphere gas with the TC model",
// Granular Matter 1, 113-128.
//
// Rigid inelastic spheres can collide infinitely often in a finite time (inelastic collapse:
// McNamara & Young 1992; a row of three spheres already collapses for e below ~0.17, a dense
// 3-D gas at e = 0.5 within a few collisions per particle). The event-driven engine then stalls:
// time stops advancing while the collision count runs away. Real grains never collide faster
// than their contact lasts, so the model makes a collision elastic (e = 1) when either partner
// had its previous collision less than t_c ago; t_c plays the part of a contact duration.
// Parameter: t_c (engine time units), 0 turns the guard off. Luding & McNamara's criterion: t_c
// well below the mean time between collisions, so that only the collapsing chains notice (their
// t_c/t_E ~ 1e-5..1e-2 leave dilute and moderately dense statistics unchanged).
namespace bagnold::event {

struct TcModel {
  double t_c = 0.0;  ///< a collision within t_c of either partner's previous one is elastic

  /// The restitution to use for a collision at time t of two particles whose previous
  /// collisions were at last_i and last_j (-infinity if none).
  double restitution(double e, double t, double last_i, double last_j) const {
    return (t - last_i < t_c || t - last_j < t_c) ? 1.0 : e;
  }
};

}  // namespace bagnold::event
