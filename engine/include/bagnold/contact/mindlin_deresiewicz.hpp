#pragma once
// Micro-slip tangential law of the Mindlin-Deresiewicz type: the tangential stiffness of a Hertz
// contact falls from the no-slip value 8 G* a as the annulus of slip spreads inward, and reaches 0
// at gross sliding, |ft| = mu fn. Partner of HertzNormal (G* from effective_shear_modulus).
//
// Which variant. The incremental force law with a stiffness-reduction factor theta,
//   dft = -8 G* a theta vt dt,                         a = sqrt(R* delta) (contact radius),
//   first loading (no reversal yet):  theta^3 = 1 - |ft| / (mu fn),
//   after a reversal at force ft*:    theta^3 = 1 - |ft - ft*| / (2 mu fn),
// i.e. Mindlin & Deresiewicz (1953, J. Appl. Mech. 20, 327) at constant normal load, in the
// incremental form Thornton (1991, J. Appl. Mech. 58, 149) and Thornton & Yin (1991, Powder
// Technol. 65, 153) use for DEM, simplified as in the comparisons of Di Renzo & Di Maio (2004,
// Chem. Eng. Sci. 59, 525) and Thornton, Cummins & Cleary (2011, Powder Technol. 210, 189). These
// papers were not re-read for this file (the library search found none of them); the formulas are
// checked instead by their consequences, in tests/cpp/test_mindlin_deresiewicz.cpp: at constant fn
// the first loading integrates to Mindlin's curve ft = mu fn [1 - (1 - 2 k xi / (3 mu fn))^(3/2)]
// (k = 8 G* a; full slip at xi = 3 mu fn / (2 k)), and the branch after a reversal, that curve
// doubled in both axes (Masing's rule), closes a loop whose dissipated energy equals the
// Mindlin-Deresiewicz value (K. L. Johnson, Contact Mechanics, 1985, sec. 7.4), both to ~1e-4. So
// a loading-unloading cycle dissipates energy with no viscous damping.
// Simplifications, stated because other codes differ here:
//  - one turning point only: a new reversal replaces ft* (no nested-loop memory). A branch that
//    reaches |ft - ft*| = 2 mu fn has rejoined the limit surface; Coulomb truncation (below) then
//    returns the law to the first-loading rule, as does any sliding.
//  - the normal-load increment terms of Thornton (1991) (+- mu (1 - theta) dfn) are omitted; a
//    change of fn enters through theta (which uses the current fn) and through the next rule.
//  - when the contact radius shrinks (normal unloading), ft and ft* are scaled by a / a_prev: the
//    force a Mindlin contact carries at fixed tangential displacement is proportional to a. This
//    is the rule of LAMMPS pair granular `mindlin_rescale/force` (after Agnolin & Roux 2007, PRE
//    76, 061302); without it the tangential force outlives the shrinking contact.
//  - reversal is detected per step from the sign of (ft - ft*) . (-vt) (first loading: ft .
//    (-vt)), and theta uses magnitudes of the vector forces (the usual vector extension; a
//    direction change of less than 90 degrees counts as continued loading).
//
// One call, with n, vt, dt, delta from ContactKinematics and fn from the normal law:
//  (e) fn <= 0 or delta <= 0: no normal load, no friction: ft = 0, history reset.
//  (a) rotate ft and ft* into the current tangent plane keeping their lengths, as
//      TangentialSpring does for xi (tangential_spring.hpp, step a; Luding 2008).
//  (b) if a < a_prev: ft *= a / a_prev, ft* *= a / a_prev.
//  (c) reversal test, theta from the branch in force, ft += -8 G* a theta vt dt; where theta = 0
//      (on the limit surface) the step uses 8 G* a, so that after (d) the sliding force turns with
//      the slip direction.
//  (d) Coulomb: if |ft| > mu fn, ft := mu fn ft / |ft| and the law returns to first loading.
//  (f) damping (default off): the returned force is ft - gamma_t vt, gamma_t = 2 sqrt(5/6) zeta_t
//      sqrt(8 G* a m*) (the EDEM form of MindlinTangentialSpring, at the no-slip stiffness),
//      truncated again to mu fn; the stored elastic ft is not changed by damping.
//
// History: ft (elastic tangential force on i, 3 components for every D), ft*, a_prev and a flag
// (1 after a reversal). Value-initialised (all 0) = a fresh contact on first loading.
// Units: G* force/area, a length, ft force. Signs: kinematics.hpp (ft is the force on i; j gets
// -ft).
// Walls (wall_forces.hpp): a sphere-wall contact uses the wall's own mu ([[wall]] `friction`) and
// G* from the sphere's and the wall's materials (`youngs_modulus`, `poisson_ratio` or `rigid`, as
// for HertzNormal); each key not given is the particles' value (src/run/laws_from_scene.hpp).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bagnold/contact/kinematics.hpp"
#include "bagnold/contact/material.hpp"
#include "bagnold/contact/tangential_spring.hpp"

namespace bagnold {

struct MicroSlipHistory {
  Vec<3> ft = Vec<3>::Zero();    ///< elastic tangential force on i
  Vec<3> turn = Vec<3>::Zero();  ///< ft at the last reversal (used when reversed != 0)
  double a_prev = 0.0;           ///< contact radius at the previous step
  double reversed = 0.0;         ///< 0 on first loading, 1 on a branch after a reversal

  static constexpr std::size_t kDoubles = 8;
  void save(double* out) const {
    for (int k = 0; k < 3; ++k) out[k] = ft[k];
    for (int k = 0; k < 3; ++k) out[3 + k] = turn[k];
    out[6] = a_prev;
    out[7] = reversed;
  }
  void load(const double* in) {
    ft = Vec<3>(in[0], in[1], in[2]);
    turn = Vec<3>(in[3], in[4], in[5]);
    a_prev = in[6];
    reversed = in[7];
  }
  bool operator==(const MicroSlipHistory& o) const {
    return ft == o.ft && turn == o.turn && a_prev == o.a_prev && reversed == o.reversed;
  }
};

struct MindlinDeresiewiczTangential {
  static constexpr bool kHasTorque = true;
  using History = MicroSlipHistory;

  double g_star = 0.0;         ///< effective shear modulus G* [force/area]
  double mu = 0.0;             ///< Coulomb friction coefficient
  double damping_ratio = 0.0;  ///< zeta_t (step f); 0: dissipation by micro-slip and sliding only

  /// G* from the two materials' (E, nu); pass ElasticMaterial::rigid() for a wall.
  static MindlinDeresiewiczTangential from_materials(const ElasticMaterial& a,
                                                     const ElasticMaterial& b, double mu,
                                                     double damping_ratio = 0.0) {
    MindlinDeresiewiczTangential law{effective_shear_modulus(a, b), mu, damping_ratio};
    law.validate();
    return law;
  }

  void validate() const { detail::validate_mindlin(g_star, mu, damping_ratio); }

  /// No-slip stiffness 8 G* a, the initial slope of every branch.
  double no_slip_stiffness(double r_eff, double overlap) const {
    return detail::mindlin_no_slip_stiffness(g_star, r_eff, overlap);
  }

  template <int D>
  Vec<D> force(const ContactKinematics<D>& c, double fn, History& h) const {
    const double limit = mu * fn;
    if (!(fn > 0.0) || !(c.overlap > 0.0) || !(limit > 0.0)) {
      h = History{};
      return Vec<D>::Zero();
    }
    auto ft = h.ft.template head<D>();
    auto turn = h.turn.template head<D>();
    to_tangent_plane(ft, c.n);
    to_tangent_plane(turn, c.n);

    const double a = std::sqrt(c.r_eff * c.overlap);
    if (a < h.a_prev) {
      ft *= a / h.a_prev;
      turn *= a / h.a_prev;
    }
    h.a_prev = a;

    const Vec<D> increment = -c.vt * c.dt;  // direction in which ft moves at full stiffness
    if (h.reversed == 0.0) {
      if (ft.dot(increment) < 0.0) {
        turn = ft;
        h.reversed = 1.0;
      }
    } else if ((ft - turn).dot(increment) < 0.0) {
      turn = ft;
    }
    const double used = h.reversed == 0.0 ? ft.norm() / limit : (ft - turn).norm() / (2.0 * limit);
    const double theta = std::cbrt(std::max(0.0, 1.0 - used));
    const double k0 = 8.0 * g_star * a;
    // theta = 0: on the limit surface. The full-stiffness step, truncated below, lets the sliding
    // force follow a slip that changes direction (with theta = 0 it could not turn).
    ft += (theta > 0.0 ? k0 * theta : k0) * increment;

    const double magnitude = ft.norm();
    if (magnitude > limit) {
      ft *= limit / magnitude;
      h.reversed = 0.0;
      h.turn.setZero();
    }
    if (damping_ratio == 0.0) return ft;
    const double gamma_t = 2.0 * std::sqrt(5.0 / 6.0) * damping_ratio * std::sqrt(k0 * c.m_eff);
    Vec<D> total = ft - gamma_t * c.vt;
    const double total_magnitude = total.norm();
    if (total_magnitude > limit) total *= limit / total_magnitude;
    return total;
  }

 private:
  // Project out the normal component and restore the length (rigid rotation of the contact).
  template <class V, int D>
  static void to_tangent_plane(V&& v, const Vec<D>& n) {
    const double length = v.norm();
    v -= v.dot(n) * n;
    const double projected = v.norm();
    if (projected > 0.0) v *= length / projected;
  }
};

}  // namespace bagnold
