// The event-driven engine for rigid spheres (engine/include/bagnold/event/): two-sphere
// collisions (inside the box and across a Lees-Edwards face), an elastic gas against the
// Carnahan-Starling equation of state, Haff's cooling law, sheared steady state against Lun 1984
// and the soft engine, and the TC collapse guard.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "bagnold/event/event_driven_shear.hpp"
#include "bagnold/init/packing.hpp"
#include "bagnold/theory/lun1984.hpp"
#include "bagnold/theory/radial_distribution.hpp"

using namespace bagnold;
using namespace bagnold::event;

namespace {

constexpr double kPi = std::numbers::pi;

Box<3> cube(double L, double gamma_dot = 0.0, double offset = 0.0) {
  Box<3> box(Vec3::Zero(), Vec3::Constant(L), {true, true, true});
  box.set_shear_rate(gamma_dot);
  box.set_offset_unwrapped(offset);
  return box;
}

Particles<3> two(const Vec3& xi, const Vec3& vi, const Vec3& xj, const Vec3& vj, double mj = 1.0) {
  Particles<3> p;
  p.add(xi, vi, 0.5, 1.0);
  p.add(xj, vj, 0.5, mj);
  return p;
}

/// The smallest s >= 0 with |dr + dv s| = sigma, solved here independently of the engine.
double touch_time(const Vec3& dr, const Vec3& dv, double sigma) {
  const double a = dv.squaredNorm(), b = 2.0 * dr.dot(dv), c = dr.squaredNorm() - sigma * sigma;
  return (-b - std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
}

// ---- (a) two spheres --------------------------------------------------------------------------

// Head-on-ish pair inside the box, e = 1 and e = 0.7, unequal masses: the collision happens at
// the touching time, momentum is conserved, the normal relative velocity is reversed times e,
// the tangential one is unchanged.
TEST(EventDrivenTwoSpheres, CollisionTimeAndOutcomeInsideTheBox) {
  for (double e : {1.0, 0.7}) {
    const Vec3 xi(3.0, 5.0, 5.0), vi(1.0, 0.1, 0.0), xj(6.0, 5.5, 5.2), vj(-1.0, 0.0, -0.05);
    const double mj = 2.5;
    const double s = touch_time(xi - xj, vi - vj, 1.0);
    EventDrivenShear ed(two(xi, vi, xj, vj, mj), cube(10.0), {e, {}});
    ed.advance_to(s * (1.0 - 1e-9));
    EXPECT_EQ(ed.counts().collisions, 0u);
    ed.advance_to(s * (1.0 + 1e-9));
    ASSERT_EQ(ed.counts().collisions, 1u);
    EXPECT_NEAR(ed.last_collision_time(0), s, 1e-13);
    const Particles<3>& p = ed.particles();
    const Vec3 ri = xi + vi * s, rj = xj + vj * s;
    const Vec3 n = (ri - rj).normalized();
    const Vec3 g0 = vi - vj, g1 = p.v[0] - p.v[1];
    EXPECT_NEAR((ri - rj).norm(), 1.0, 1e-12);
    EXPECT_NEAR(g1.dot(n), -e * g0.dot(n), 1e-12);
    EXPECT_NEAR((g1 - g1.dot(n) * n - (g0 - g0.dot(n) * n)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((p.v[0] + mj * p.v[1] - (vi + mj * vj)).norm(), 0.0, 1e-12);
    const double m_eff = mj / (1.0 + mj);
    const double ke0 = 0.5 * (vi.squaredNorm() + mj * vj.squaredNorm());
    EXPECT_NEAR(ed.kinetic_energy(), ke0 - 0.5 * (1.0 - e * e) * m_eff * std::pow(g0.dot(n), 2), 1e-12);
    // no second collision: they separate
    ed.advance_to(5.0);
    EXPECT_EQ(ed.counts().collisions, 1u);
  }
}

// A pair that meets through the bottom Lees-Edwards face: j sits in the top half of the box, and
// its image one cell down (shifted by -offset, moving at -gammadot L_y relative to it) hits i.
// The collision comes at the time the image frame predicts (the offset grows while they approach,
// over several brick shifts and cell crossings), and the velocity changes are those of the same
// relative configuration placed in the middle of an unsheared box.
TEST(EventDrivenTwoSpheres, CollisionAcrossTheLeesEdwardsFace) {
  const double L = 6.0, gamma_dot = 0.5, offset = 2.2;
  const Vec3 dr0(0.3, 1.6, -0.1);                 // x_i - x_j' at t = 0 (not touching)
  const Vec3 vi(0.1, -0.3, 0.05), vj_image(-0.3, 0.5, 0.0);
  const Vec3 xi(1.0, 0.3, 3.0);
  const double e = 0.8;
  const double s = touch_time(dr0, vi - vj_image, 1.0);
  ASSERT_GT(s, 0.5);  // long enough for brick shifts (every w / (gammadot L) = 1/3) in between

  // j's primary: its image below is xi - dr0; the primary is L_y above and +offset in x, and
  // moves faster than the image by gammadot L_y; Box::wrap brings it into the box.
  Vec3 xj = xi - dr0, vj = vj_image;
  xj[1] += L;
  xj[0] += offset;
  vj[0] += gamma_dot * L;
  const Box<3> box = cube(L, gamma_dot, offset);
  box.wrap(xj, vj);
  ASSERT_GT(xj[1], 4.0);

  EventDrivenShear ed(two(xi, vi, xj, vj), box, {e, {}});
  ed.advance_to(s * (1.0 - 1e-9));
  EXPECT_EQ(ed.counts().collisions, 0u);
  ed.advance_to(s * (1.0 + 1e-9));
  ASSERT_EQ(ed.counts().collisions, 1u);
  EXPECT_GT(ed.counts().brick_shifts, 0u);
  EXPECT_NEAR(ed.last_collision_time(0), s, 1e-12);
  // velocity changes at the collision: a face crossing on the way changes v_x by -/+gammadot L_y
  // (up/down), so subtract those (counted from the straight paths up to the collision)
  const Particles<3>& p = ed.particles();
  const double ci = std::floor((xi[1] + vi[1] * s) / L), cj = std::floor((xj[1] + vj[1] * s) / L);
  EXPECT_EQ(ci, -1.0);  // i went through the bottom face before the collision
  const Vec3 dvi = p.v[0] - (vi - Vec3(ci * gamma_dot * L, 0, 0));
  const Vec3 dvj = p.v[1] - (vj - Vec3(cj * gamma_dot * L, 0, 0));

  // the same pair in the middle of an unsheared box
  const Vec3 xc(3.0, 3.0, 3.0);
  EventDrivenShear inside(two(xc + dr0, vi, xc, vj_image), cube(L), {e, {}});
  inside.advance_to(s * (1.0 + 1e-9));
  ASSERT_EQ(inside.counts().collisions, 1u);
  const Vec3 dvi_inside = inside.particles().v[0] - vi;
  EXPECT_NEAR((dvi - dvi_inside).norm(), 0.0, 1e-12);
  EXPECT_NEAR((dvj + dvi).norm(), 0.0, 1e-12);  // equal masses: momentum conserved
  EXPECT_GT(dvi.norm(), 0.1);
}

// ---- shared set-up for the many-sphere tests ---------------------------------------------------

struct Gas {
  Particles<3> p;
  Box<3> box;
};

/// N spheres of diameter 1 and mass pi/6 (rho_p = 1) at solids fraction nu in a cube, random
/// non-overlapping positions (packed at a 0.1 % larger diameter, so no pair touches), Gaussian
/// fluctuation velocities of variance T per component (mean removed) on top of u(y).
Gas make_gas(int n, double nu, double T, double gamma_dot, std::uint64_t seed) {
  const double L = std::cbrt(n * kPi / 6.0 / nu);
  Gas g{Particles<3>{}, cube(L, gamma_dot)};
  const std::vector<double> padded(static_cast<std::size_t>(n), 0.5 * 1.001);
  const std::vector<Vec3> x = random_packing(padded, g.box, seed);
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> normal(0.0, std::sqrt(T));
  std::vector<Vec3> c(static_cast<std::size_t>(n));
  Vec3 mean = Vec3::Zero();
  for (auto& ci : c) {
    ci = Vec3(normal(rng), normal(rng), normal(rng));
    mean += ci / n;
  }
  for (int i = 0; i < n; ++i) {
    g.p.add(x[i], c[i] - mean + g.box.streaming_velocity(x[i]), 0.5, kPi / 6.0);
  }
  return g;
}

/// Fluctuation temperature per unit mass, sum m C^2 / (3 sum m), at the engine's current time.
double temperature(EventDrivenShear& ed) {
  const Particles<3>& p = ed.particles();
  double s = 0.0, m = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    s += p.mass[i] * (p.v[i] - ed.box().streaming_velocity(p.x[i])).squaredNorm();
    m += p.mass[i];
  }
  return s / (3.0 * m);
}

struct MeanErr {
  double mean = 0.0, stderr_ = 0.0;
};
MeanErr mean_err(const std::vector<double>& v) {
  MeanErr r;
  for (double x : v) r.mean += x / v.size();
  double ss = 0.0;
  for (double x : v) ss += (x - r.mean) * (x - r.mean);
  r.stderr_ = std::sqrt(ss / (v.size() - 1) / v.size());
  return r;
}

// ---- (b) elastic gas ---------------------------------------------------------------------------

// Elastic spheres in a periodic box conserve kinetic energy to rounding (1e-16 per collision,
// a random walk: ~1e-14 after 1e5), and their virial pressure follows the equation of state.
// Reference: Carnahan & Starling (1969), J. Chem. Phys. 51, 635:
//   p / (n m T) = (1 + nu + nu^2 - nu^3) / (1 - nu)^3 = 1 + 4 nu g0,  g0 = (1 - nu/2)/(1 - nu)^3,
// measured as Z = tr p / tr p_kinetic (p from the collisional momentum flux, time-averaged).
// Tolerance: 4 standard errors of the mean over 10 windows of ~1e4 collisions each, plus 0.5 %
// for the reference itself (CS lies within 0.1 % of the hard-sphere simulation data at nu <= 0.3,
// Kolafa, Labik & Malijevsky 2004, PCCP 6, 2335) and the O(1/N) finite-size and fixed-momentum
// corrections of N = 500 (~0.2 %).
TEST(EventDrivenElasticGas, EnergyConservedAndCarnahanStarlingPressure) {
  for (double nu : {0.1, 0.2, 0.3}) {
    const int n = 500;
    Gas g = make_gas(n, nu, 1.0, 0.0, 7);
    EventDrivenShear ed(std::move(g.p), g.box, {1.0, {}});
    const double ke0 = ed.kinetic_energy();
    // Enskog collision rate per sphere at T = 1: 24 nu g0 sqrt(T/pi) / d; relax 20 per sphere
    const double g0 = (1.0 - 0.5 * nu) / std::pow(1.0 - nu, 3);
    const double omega = 24.0 * nu * g0 * std::sqrt(1.0 / kPi);
    double t = 40.0 / omega;
    ed.advance_to(t);
    const double window = 1e4 / (0.5 * n * omega);
    std::vector<double> Z;
    for (int k = 0; k < 10; ++k) {
      ed.begin_window();
      t += window;
      ed.advance_to(t);
      const StressWindow w = ed.end_window();
      Z.push_back(w.total().trace() / w.kinetic().trace());
    }
    const double rel_energy = std::abs(ed.kinetic_energy() / ke0 - 1.0);
    const Particles<3>& p = ed.particles();
    EXPECT_LT(max_relative_overlap(p.x, p.radius, ed.box()), 1e-9);
    const MeanErr z = mean_err(Z);
    const double z_cs = (1.0 + nu + nu * nu - nu * nu * nu) / std::pow(1.0 - nu, 3);
    std::printf("nu %.1f: %llu collisions, |dE/E| = %.2e, Z = %.4f +- %.4f, Carnahan-Starling %.4f\n", nu,
                static_cast<unsigned long long>(ed.counts().collisions), rel_energy, z.mean, z.stderr_, z_cs);
    EXPECT_GT(ed.counts().collisions, 100000u);
    EXPECT_LT(rel_energy, 1e-12);
    EXPECT_NEAR(z.mean, z_cs, 4.0 * z.stderr_ + 0.005 * z_cs);
    EXPECT_EQ(ed.counts().grazing, 0u);
  }
}

// ---- (c) homogeneous cooling -------------------------------------------------------------------

// Haff's law (Haff 1983, JFM 134, 401): a homogeneous gas of inelastic spheres cools as
//   T(t) = T0 / (1 + t/t0)^2,   t0 = 2 / zeta0,   zeta0 = (1 - e^2) omega0 / 3,
//   omega0 = 24 nu g0 sqrt(T0/pi) / d  (Enskog collision frequency, g0 Carnahan-Starling),
// the dilute cooling rate of Lun et al. 1984 (their Gamma = 12 (1 - e^2) rho_p g0 nu^2 T^3/2 /
// (sqrt(pi) d), divided by (3/2) rho_p nu T), or Brilliantov & Poeschel, Kinetic Theory of Granular
// Gases (2004), ch. 7, in the Maxwellian approximation. The cumulant a2 of the homogeneous cooling
// state (van Noije & Ernst 1998) corrects zeta by 3 a2/16 = -0.3 % at e = 0.9. Tolerance 3 % on
// T/T_Haff for t <= 3 t0 (T down to 1/16; ~45 collisions per sphere, before the clustering
// instability): ~2 % statistical scatter of T for N = 4000 (relative sd sqrt(2/(3N)) = 1.3 %
// plus the dissipation's own noise) and the a2 and Enskog corrections.
TEST(EventDrivenCooling, HaffLaw) {
  const int n = 4000;
  const double nu = 0.05, e = 0.9;
  Gas g = make_gas(n, nu, 1.0, 0.0, 11);
  EventDrivenShear ed(std::move(g.p), g.box, {1.0, {}});
  const double g0 = (1.0 - 0.5 * nu) / std::pow(1.0 - nu, 3);
  // elastic start: the random packing has g(d) = 1; 5 collisions per sphere build g0
  ed.advance_to(10.0 / (24.0 * nu * g0 * std::sqrt(1.0 / kPi)));
  ed.set_restitution(e);
  const double t_start = ed.time();
  const double T0 = temperature(ed);
  const double omega0 = 24.0 * nu * g0 * std::sqrt(T0 / kPi);
  const double t0 = 2.0 / ((1.0 - e * e) * omega0 / 3.0);
  double worst = 0.0;
  for (int k = 1; k <= 12; ++k) {
    const double t = 0.25 * k * t0;
    ed.advance_to(t_start + t);
    const double ratio = temperature(ed) / (T0 / std::pow(1.0 + t / t0, 2));
    worst = std::max(worst, std::abs(ratio - 1.0));
    if (k % 4 == 0) std::printf("t/t0 = %.2f: T/T_Haff = %.4f\n", t / t0, ratio);
    EXPECT_NEAR(ratio, 1.0, 0.03) << "t/t0 = " << t / t0;
  }
  std::printf("worst |T/T_Haff - 1| = %.4f over t <= 3 t0, %llu collisions\n", worst,
              static_cast<unsigned long long>(ed.counts().collisions));
}

// ---- (d) sheared steady state ------------------------------------------------------------------

// Steady simple shear at nu = 0.1, e = 0.8, N = 1000, gammadot = d = rho_p = 1, against
//  - the soft engine (linear spring-dashpot, k* = 1e5, 1000 spheres, strain 60 after 20):
//    reports/fig2_shear_sweep/points.csv, row "n1000[restitution=0.8,solids_fraction=0.1,
//    velocity_fluctuation=3.2]": T* = 2.985 +- 0.042, S = 0.1686 +- 0.0037 (dof 3). At k* = 1e5
//    the soft engine is at its rigid limit within its error at nu = 0.1 (reports/performance,
//    "Rigid limit": converged from k* = 1e4). Tolerance: t(0.975, dof 3) = 3.18 times the
//    combined standard error sqrt(se_ED^2 + se_soft^2);
//  - Lun et al. 1984 (Carnahan-Starling g0: T* = 3.360, S = 0.1957) within 20 %. The fig2
//    experiment scores Lun within 15 % only for e >= 0.9 (the paper's "nearly elastic"); at
//    e = 0.8 the paper says the deviation grows. The soft engine's row above is 11 % (T*) and
//    14 % (S) below Lun, GD99 (T* = 3.615, S = 0.2178) lies further above; 20 % = that recorded
//    deviation plus a few percent for statistics. Written after a first try at 15 % failed at
//    S/S_Lun = 0.844: the window is a documented fact about the theory here, not a prediction.
TEST(EventDrivenShear, SteadyStateAgainstLunAndTheSoftEngine) {
  const int n = 1000;
  const double nu = 0.1, e = 0.8;
  Gas g = make_gas(n, nu, 3.2 * 3.2 / 3.0, 1.0, 12345);
  EventDrivenShear ed(std::move(g.p), g.box, {e, {}});
  const double rho_p = 1.0, d = 1.0, gd = 1.0;
  const ShearScales scales{rho_p * d * d * gd * gd, d * d * gd * gd, d, gd};
  ed.advance_to(20.0);  // transient strain 20
  std::vector<double> Ts, Ss;
  const double window = 5.0;
  for (int k = 0; k < 24; ++k) {  // strain 120 in windows of 5
    ed.begin_window();
    ed.advance_to(ed.time() + window);
    const StressWindow w = ed.end_window();
    // the shear work balance: dE = -gammadot V tau p_xy - dissipated, exact but for rounding
    const double work = -gd * w.volume * w.duration * w.total()(0, 1);
    EXPECT_NEAR(w.fluct_energy_end - w.fluct_energy_begin, work - w.dissipated, 1e-9 * w.dissipated);
    const ShearSample s = ed.sample(w, scales);
    // no pair overlaps (all pairs, through Box's nearest image): no collision was missed
    const Particles<3>& p = ed.particles();
    EXPECT_LT(max_relative_overlap(p.x, p.radius, ed.box()), 1e-9);
    Ts.push_back((s.get("T_xx") + s.get("T_yy") + s.get("T_zz")) / 3.0);
    Ss.push_back(-s.get("p_xy"));
    EXPECT_NEAR(s.get("p_xy"), s.get("p_yx"), 1e-12);  // smooth spheres: symmetric
  }
  EXPECT_GT(ed.counts().brick_shifts, 1000u);
  EXPECT_EQ(ed.counts().off_contact, 0u);
  const MeanErr T = mean_err(Ts), S = mean_err(Ss);
  const auto lun = theory::lun1984_simple_shear(e, nu, theory::RadialDistribution{});
  std::printf("event-driven: T* = %.4f +- %.4f, S = %.4f +- %.4f (%llu collisions)\n", T.mean, T.stderr_, S.mean,
              S.stderr_, static_cast<unsigned long long>(ed.counts().collisions));
  std::printf("Lun 1984:     T* = %.4f, S = %.4f; soft engine k* = 1e5: T* = 2.985 +- 0.042, S = 0.1686 +- 0.0037\n",
              lun.T_star, lun.S);
  EXPECT_NEAR(T.mean, 2.985, 3.18 * std::hypot(T.stderr_, 0.042));
  EXPECT_NEAR(S.mean, 0.1686, 3.18 * std::hypot(S.stderr_, 0.0037));
  EXPECT_NEAR(T.mean / lun.T_star, 1.0, 0.20);
  EXPECT_NEAR(S.mean / lun.S, 1.0, 0.20);
}

// ---- (e) the TC guard --------------------------------------------------------------------------

// A dense inelastic scene (e = 0.5, nu = 0.4, unsheared, N = 2000) that collapses: 10 x 10 columns
// of 20 spheres along x, 1.05 d apart in y and z (so columns never touch), each column a dense 1-D
// gas (line fraction 0.84) squeezed towards its middle (v_x = -(x - L_x/2) plus unit Gaussian
// noise). Rows of inelastic spheres collapse (McNamara & Young 1992, Phys. Fluids A 4, 496: a row
// collides infinitely often in a finite time once it is longer than ~ 1/(1 - e) spheres): the
// engine's time stops while the collision count runs away. Measured while writing this test:
// a disordered 3-D gas at e = 0.5, nu = 0.4, N = 1000 did not collapse within 390 collisions per
// sphere (its energy goes into vortices), and columns of 10 piled up 3e5 collisions (30x the
// Enskog count) without stalling outright; columns of 20 stall. The run goes to 20 units of the
// 3-D Enskog mean free time at T = 1, with a cap of 100x the collisions that rate would need:
// without the guard the cap is hit at t/t_end = 0.16 (reported as a stall); with the TC model at
// t_c = 1e-3 of that time it gets there with 63k collisions (36 % of them made elastic: in a
// collapsing row most collisions come within t_c of the last).
TEST(EventDrivenTcGuard, CollapseStallsWithoutAndRunsWith) {
  const int per_side = 10, per_column = 20;
  const double spacing = 1.05, nu = 0.4;
  const int n = per_side * per_side * per_column;
  const double Lyz = per_side * spacing;
  const double Lx = n * kPi / 6.0 / nu / (Lyz * Lyz);
  const double g0 = (1.0 - 0.5 * nu) / std::pow(1.0 - nu, 3);
  const double omega0 = 24.0 * nu * g0 * std::sqrt(1.0 / kPi);
  const double t_end = 20.0 / omega0;
  const std::uint64_t cap = static_cast<std::uint64_t>(100.0 * 0.5 * n * omega0 * t_end);
  for (double t_c : {0.0, 1e-3 / omega0}) {
    Box<3> box(Vec3::Zero(), Vec3(Lx, Lyz, Lyz), {true, true, true});
    Particles<3> p;
    std::mt19937_64 rng(5);
    std::normal_distribution<double> normal(0.0, 1.0);
    const double gap = Lx / per_column - 1.0;
    for (int a = 0; a < per_side; ++a) {
      for (int b = 0; b < per_side; ++b) {
        double mean = 0.0;
        std::vector<double> vx(per_column);
        for (double& u : vx) { u = normal(rng); mean += u / per_column; }
        for (int k = 0; k < per_column; ++k) {
          const Vec3 x((k + 0.5) * (1.0 + gap), (a + 0.5) * spacing, (b + 0.5) * spacing);
          p.add(x, Vec3(vx[k] - mean - (x[0] - 0.5 * Lx), 0.0, 0.0), 0.5, kPi / 6.0);
        }
      }
    }
    EventDrivenShear ed(std::move(p), box, {0.5, TcModel{t_c}});
    const AdvanceResult r = ed.advance_to(t_end, cap);
    std::printf("t_c = %.1e: %s at t/t_end = %.4f after %llu collisions (cap %llu; %llu made elastic by TC)\n", t_c,
                r.status == AdvanceStatus::kStalled ? "stalled" : "reached", r.time / t_end,
                static_cast<unsigned long long>(r.collisions), static_cast<unsigned long long>(cap),
                static_cast<unsigned long long>(ed.counts().elastic_by_tc));
    if (t_c == 0.0) {
      EXPECT_EQ(r.status, AdvanceStatus::kStalled) << "rate " << r.collisions / r.time;
      EXPECT_LT(r.time, t_end);
    } else {
      EXPECT_EQ(r.status, AdvanceStatus::kReached);
      EXPECT_DOUBLE_EQ(r.time, t_end);
      EXPECT_LT(r.collisions, cap / 10);
    }
  }
}

// ---- invariants --------------------------------------------------------------------------------

// Dense shear, gammadot = 1, e = 0.8: (1) nu = 0.3 in a box that is not a cube (12 x 8 x 7.3 d:
// different cell counts in x and y, so the brick shift's cell index wraps at its own period);
// (2) the fig2 scene's 125 spheres at nu = 0.55, a cube of 4.92 d: 4 cells per side, the fewest
// allowed, where a cell comes back into the image stencil with another image after a brick
// shift. After every unit of strain no pair overlaps (all pairs through Box's nearest image,
// the ground truth for the cells, stencils and image rows), each window's shear work balances
// the fluctuation energy and the dissipation, and every collision happened at contact.
TEST(EventDrivenEngine, NoCollisionMissedInDenseShearAndTheWorkBalances) {
  struct Case {
    Vec3 L;
    double nu;
  };
  for (const Case& c : {Case{Vec3(12.0, 8.0, 7.3), 0.3}, Case{Vec3::Constant(std::cbrt(125 * kPi / 6.0 / 0.55)), 0.55}}) {
    Box<3> box(Vec3::Zero(), c.L, {true, true, true});
    box.set_shear_rate(1.0);
    box.set_offset_unwrapped(5.5);
    const int n = static_cast<int>(std::lround(c.nu * box.volume() / (kPi / 6.0)));
    const std::vector<Vec3> x = random_packing(std::vector<double>(n, 0.5 * 1.001), box, 99);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> normal(0.0, 0.6);
    Particles<3> p;
    for (int i = 0; i < n; ++i) p.add(x[i], Vec3(normal(rng), normal(rng), normal(rng)) + box.streaming_velocity(x[i]), 0.5, kPi / 6.0);
    EventDrivenShear ed(std::move(p), box, {0.8, {}});
    for (int k = 0; k < 15; ++k) {
      ed.begin_window();
      ed.advance_to(ed.time() + 1.0);
      const StressWindow w = ed.end_window();
      const double work = -w.volume * w.duration * w.total()(0, 1);
      EXPECT_NEAR(w.fluct_energy_end - w.fluct_energy_begin, work - w.dissipated, 1e-9 * w.dissipated);
      const Particles<3>& q = ed.particles();
      ASSERT_LT(max_relative_overlap(q.x, q.radius, ed.box()), 1e-9) << "nu " << c.nu << ", strain " << ed.time();
    }
    std::printf("nu %.2f, N %d, cells %d x %d x %d: %llu collisions, %llu brick shifts\n", c.nu, n, ed.cells()[0],
                ed.cells()[1], ed.cells()[2], static_cast<unsigned long long>(ed.counts().collisions),
                static_cast<unsigned long long>(ed.counts().brick_shifts));
    EXPECT_GT(ed.counts().collisions, 20000u);
    EXPECT_GT(ed.counts().brick_shifts, 50u);
    EXPECT_EQ(ed.counts().off_contact, 0u);
  }
}

// The calendar against the brute-force reference before every single event: 125 spheres at
// nu = 0.3 (5 cells per side) sheared to strain 3, through three wraps of the Lees-Edwards offset.
// (A bug at the wrap, fmod putting the offset at L_x - eps while the brick-shift count said 0, so
// that stencil images through the face were a whole L_x off, was caught by the nu = 0.1 shear
// test's off-contact count: one collision processed at |dr| = 0.57 d among 2e5. This check did
// not hit it when the fix was undone: it needs a pair predicted within 1/n strain of a wrap
// whose fmod rounds down.)
TEST(EventDrivenEngine, NoPairTouchesBeforeTheNextEventAllPairsReference) {
  Gas g = make_gas(125, 0.3, 0.5, 1.0, 21);
  EventDrivenShear ed(std::move(g.p), g.box, {0.8, {}});
  ed.set_validation(true);
  EXPECT_NO_THROW(ed.advance_to(3.0));
  EXPECT_GT(ed.counts().collisions, 1000u);
  EXPECT_EQ(ed.counts().off_contact, 0u);
}

// A bad configuration is refused with a message naming what is wrong.
TEST(EventDrivenEngine, RefusesWhatItCannotRun) {
  const Vec3 v = Vec3::Zero();
  EXPECT_THROW(EventDrivenShear(two(Vec3(1, 1, 1), v, Vec3(3, 3, 3), v), cube(3.9), {0.8, {}}), std::invalid_argument);
  EXPECT_THROW(EventDrivenShear(two(Vec3(1, 1, 1), v, Vec3(3, 3, 3), v), cube(6.0), {1.5, {}}), std::invalid_argument);
  EXPECT_THROW(EventDrivenShear(two(Vec3(1, 1, 1), v, Vec3(3, 7, 3), v), cube(6.0), {0.8, {}}), std::invalid_argument);
}

}  // namespace
