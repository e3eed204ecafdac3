// Walls as shapes with their own materials (wall_forces.hpp, walls/*.hpp):
//  - a wall's own restitution is what a sphere rebounds with, whatever the particles' is;
//  - a sphere settled on a plane under gravity feels exactly m g from it, and the tally records
//    that load on the wall, its torque about the wall's reference point and its contact stress;
//  - the wall pass equals a brute-force reference written here from the law equations (a plane,
//    and a cylinder near periodic faces, where every image is tried), on one thread and split in
//    two slot blocks as on two threads, also over steps with tangential history;
//  - the sparse history keeps a touching contact and forgets one that opened.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "bagnold/contact/linear.hpp"
#include "bagnold/contact/none.hpp"
#include "bagnold/contact/tangential_spring.hpp"
#include "bagnold/contact/walton_braun.hpp"
#include "bagnold/simulation.hpp"

using namespace bagnold;

namespace {

constexpr double kRadius = 0.5, kMass = 1.0, kStiffness = 1.0e6;

Box<3> open_box() { return Box<3>(Vec3::Constant(-10.0), Vec3::Constant(20.0), {false, false, false}); }

/// Head-on impact of one sphere on the floor y = 0 whose contacts follow `wall_law`, while the
/// particles' own law has restitution 0.3; dt = t_c/50 of the sphere-wall contact. Returns
/// v_out / v_in.
template <class Normal>
double rebound(const Normal& particle_law, const Normal& wall_law) {
  const double dt = wall_law.contact_time(kMass, kRadius, 1.0) / 50.0;
  Particles<3> p;
  p.add(Vec3(0.0, kRadius + 0.01, 0.0), Vec3(0.0, -1.0, 0.0), kRadius, kMass);
  std::vector<Wall<3, Normal, NoTangential>> walls{{PlaneWall<3>{}, wall_law, {}}};
  Simulation<3, Normal, NoTangential> sim(p, open_box(), particle_law, {}, dt, 0.05, Vec3::Zero(), walls);
  while (sim.particles().v[0][1] < 0.0 || sim.particles().x[0][1] < kRadius + 1e-3) sim.step();
  return sim.particles().v[0][1];
}

TEST(Walls, ASphereReboundsWithTheWallsOwnRestitution) {
  // 0.5 %: the integrator's worst case over contact phases for e >= 0.6 at t_c/50
  // (ARCHITECTURE.md, "Order of one time step"; tests/cpp/test_simulation.cpp)
  for (double e_wall : {0.6, 0.8, 0.95}) {
    EXPECT_NEAR(rebound(LinearSpringDashpot{kStiffness, 0.3}, LinearSpringDashpot{kStiffness, e_wall}), e_wall,
                5e-3 * e_wall)
        << "linear, e_wall = " << e_wall;
    // Walton-Braun never reads the overlap rate: its e is exact up to where the latch falls
    EXPECT_NEAR(rebound(WaltonBraun::from_restitution(kStiffness, 0.3), WaltonBraun::from_restitution(2 * kStiffness, e_wall)),
                e_wall, 5e-3 * e_wall)
        << "walton_braun, e_wall = " << e_wall;
  }
}

TEST(Walls, ASettledSphereFeelsExactlyItsWeightAndTheWallRecordsIt) {
  const double g = 9.81;
  const LinearSpringDashpot law{kStiffness, 0.5};
  const double dt = law.contact_time(kMass, kRadius, 0.0) / 50.0;
  Particles<3> p;
  const Vec3 x0(0.3, kRadius, 0.2);  // touching, not in equilibrium: it settles
  p.add(x0, Vec3::Zero(), kRadius, kMass);
  PlaneWall<3> floor;
  using Sim = Simulation<3, LinearSpringDashpot, NoTangential>;
  Sim sim(p, open_box(), law, {}, dt, 0.05, Vec3(0.0, -g, 0.0), {floor});
  // zeta = 0.215 for e = 0.5, omega = 1000/s: the oscillation decays as exp(-215 t); 0.3 s
  // leaves exp(-65), far below rounding.
  while (sim.time() < 0.3) sim.step();
  ContactTally<3> tally;
  sim.step(&tally);
  const Particles<3>& q = sim.particles();
  const double mg = kMass * g;
  // Tolerance: at rest the force k delta can be wrong by k ulp(y) (the discrete fixed point of
  // the position), 1e6 * 1.1e-16 = 1.1e-10 of a 9.81 weight, i.e. ~1e-11 relative: 1e-9 leaves
  // a factor 100.
  EXPECT_NEAR(q.f[0][1], mg, 1e-9 * mg);
  EXPECT_EQ(q.f[0][0], 0.0);
  EXPECT_EQ(q.f[0][2], 0.0);
  ASSERT_EQ(tally.wall_loads.size(), 1u);
  const WallLoad<3>& load = tally.wall_loads[0];
  EXPECT_EQ(load.contacts, 1u);
  EXPECT_EQ(tally.wall_contacts, 1u);
  EXPECT_NEAR(load.force[1], -mg, 1e-9 * mg);
  // torque on the wall about its point (the origin) from -m g y at the contact point (x0_x, 0, x0_z)
  EXPECT_NEAR(load.torque[0], x0[2] * mg, 1e-9 * mg);
  EXPECT_NEAR(load.torque[1], 0.0, 1e-12 * mg);
  EXPECT_NEAR(load.torque[2], -x0[0] * mg, 1e-9 * mg);
  // stress: (x_i - x_c) (x) F = (gap y) (x) (m g y), gap = r - m g / k
  const double gap = q.x[0][1];
  EXPECT_NEAR(tally.contact_stress_sum(1, 1), gap * mg, 1e-9 * gap * mg);
  EXPECT_EQ(tally.contact_stress_sum(0, 1), 0.0);
}

// ---- the wall pass against a brute-force reference -------------------------------------------

constexpr double kMu = 0.4, kE = 0.7;

/// One contact from the equations of linear.hpp, tangential_spring.hpp and wall_forces.hpp
/// (fresh history: xi = vt dt), for a wall surface at normal n and overlap delta moving at u.
void reference_contact(const Particles<3>& p, std::size_t i, const Vec3& n, double delta, const Vec3& u, double dt,
                       Vec3& f, Vec3& tau) {
  const double m = p.mass[i], r = p.radius[i];
  const double zeta = -std::log(kE) / std::sqrt(std::numbers::pi * std::numbers::pi + std::log(kE) * std::log(kE));
  const Vec3 vrel = p.v[i] - u;
  const double fn = kStiffness * delta + 2.0 * zeta * std::sqrt(kStiffness * m) * (-vrel.dot(n));
  const Vec3 vc = vrel + p.w[i].cross(-r * n);
  const Vec3 vt = vc - vc.dot(n) * n;
  Vec3 ft = Vec3::Zero();
  if (fn > 0.0) {
    ft = -(2.0 / 7.0) * kStiffness * vt * dt;
    if (ft.norm() > kMu * fn) ft *= kMu * fn / ft.norm();
  }
  f += fn * n + ft;
  tau += (-r * n).cross(ft);
}

using Law = LinearSpringDashpot;
using Tang = TangentialSpring;
using Pass = WallForces<3, Law, Tang>;

struct Scene {
  Particles<3> p;
  Box<3> box;
  std::vector<Wall<3, Law, Tang>> walls;
};

/// Spheres scattered near a plane floor (y = 0, sliding in x) and a spinning cylinder whose
/// centre sits near the periodic x and z faces, so that contacts reach across them.
Scene make_scene(unsigned seed) {
  Scene s;
  s.box = Box<3>(Vec3::Zero(), Vec3(8.0, 10.0, 8.0), {true, false, true});
  const Law law{kStiffness, kE};
  const Tang tang = Tang::from_normal_stiffness(kStiffness, kMu);
  s.walls.push_back({PlaneWall<3>{Vec3::Zero(), Vec3::UnitY(), Vec3(0.3, 0.0, 0.0)}, law, tang});
  s.walls.push_back({CylinderWall<3>{Vec3(0.4, 5.0, 7.9), 1.5, Vec3(0.0, -0.2, 0.0), 2.0}, law, tang});
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0), c(-1.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    const double r = 0.4 + 0.2 * u(rng);
    Vec3 x;
    if (k % 2 == 0) {  // near the floor, some touching
      x = Vec3(8.0 * u(rng), r + 0.05 * c(rng), 8.0 * u(rng));
    } else {  // near the cylinder surface, around it, across the x face
      const double phi = 2.0 * std::numbers::pi * u(rng);
      const double s_axis = 1.5 + r + 0.05 * c(rng);
      x = Vec3(0.4 + s_axis * std::cos(phi), 5.0 + s_axis * std::sin(phi), 8.0 * u(rng));
    }
    s.box.wrap(x, x);  // only positions matter here (no shear: the velocity argument is unused)
    const std::size_t i = s.p.add(x, Vec3(c(rng), c(rng), c(rng)), r, 1.0 + u(rng), 0, k % 37 == 5);
    s.p.w[i] = Vec3(3 * c(rng), 3 * c(rng), 3 * c(rng));
  }
  return s;
}

TEST(Walls, WallPassMatchesABruteForceReferenceOverImages) {
  Scene s = make_scene(7);
  const double dt = 1e-4;
  Particles<3> ref = s.p;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    ref.f[i].setZero();
    ref.tau[i].setZero();
  }
  std::size_t touching = 0, across = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (ref.fixed[i]) continue;
    const double r = ref.radius[i];
    const Vec3& x = ref.x[i];
    if (x[1] < r) {  // the floor
      ++touching;
      reference_contact(ref, i, Vec3::UnitY(), r - x[1], Vec3(0.3, 0.0, 0.0), dt, ref.f[i], ref.tau[i]);
    }
    for (int a = -1; a <= 1; ++a) {  // every image of the cylinder, by brute force
      const Vec3 axis(0.4 + 8.0 * a, 5.0, 0.0);
      Vec3 sep = x - axis;
      sep[2] = 0.0;
      const double dist = sep.norm();
      if (dist >= 1.5 + r) continue;
      ++touching;
      across += a != 0;
      const Vec3 n = sep / dist;
      const Vec3 u = Vec3(0.0, -0.2, 0.0) + Vec3(0.0, 0.0, 2.0).cross(1.5 * n);
      reference_contact(ref, i, n, 1.5 + r - dist, u, dt, ref.f[i], ref.tau[i]);
    }
  }
  ASSERT_GT(touching, 50u) << "the scene must have contacts";
  ASSERT_GT(across, 5u) << "the scene must have cylinder contacts across the periodic x face";

  Pass pass(s.walls);
  pass.begin_step(1);
  ContactTally<3> tally;
  pass.add_forces<true>(s.p, s.box, dt, 0, s.p.size(), 0, &tally, StoredVelocity<3>{});
  pass.end_step(1);
  Vec3 total = Vec3::Zero();
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    total += s.p.f[i];
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(s.p.f[i][d], ref.f[i][d], 1e-9 * (1.0 + ref.f[i].norm())) << "slot " << i;
      EXPECT_NEAR(s.p.tau[i][d], ref.tau[i][d], 1e-9 * (1.0 + ref.tau[i].norm())) << "slot " << i;
    }
  }
  EXPECT_EQ(tally.wall_contacts, touching);
  const Vec3 on_walls = tally.wall_loads[0].force + tally.wall_loads[1].force;
  EXPECT_NEAR((on_walls + total).norm(), 0.0, 1e-9 * total.norm());  // Newton's third law
  EXPECT_EQ(pass.history(0).size() + pass.history(1).size(), touching);
}

TEST(Walls, SlotBlocksAsOnTwoThreadsGiveTheOneThreadForcesAndHistoryBitForBit) {
  Scene a = make_scene(11), b = make_scene(11);
  Pass one(a.walls), two(b.walls);
  const double dt = 1e-4;
  const std::size_t n = a.p.size(), split = n / 3;
  for (int step = 0; step < 40; ++step) {  // the spheres move: contacts open, close and keep history
    for (Scene* s : {&a, &b}) {
      for (std::size_t i = 0; i < n; ++i) {
        s->p.f[i].setZero();
        s->p.tau[i].setZero();
        if (!s->p.fixed[i]) s->p.x[i] += s->p.v[i] * (50 * dt);
        s->box.wrap(s->p.x[i], s->p.x[i]);
      }
    }
    one.begin_step(1);
    one.add_forces<false>(a.p, a.box, dt, 0, n, 0, nullptr, StoredVelocity<3>{});
    one.end_step(1);
    two.begin_step(2);
    two.add_forces<false>(b.p, b.box, dt, split, n, 1, nullptr, StoredVelocity<3>{});  // order must not matter
    two.add_forces<false>(b.p, b.box, dt, 0, split, 0, nullptr, StoredVelocity<3>{});
    two.end_step(2);
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(a.p.f[i], b.p.f[i]) << "step " << step << " slot " << i;
      ASSERT_EQ(a.p.tau[i], b.p.tau[i]) << "step " << step << " slot " << i;
    }
    for (std::size_t w = 0; w < 2; ++w) {
      ASSERT_EQ(one.history(w).size(), two.history(w).size());
      for (std::size_t k = 0; k < one.history(w).size(); ++k) {
        ASSERT_EQ(one.history(w)[k].slot, two.history(w)[k].slot);
        ASSERT_EQ(one.history(w)[k].history.tangential.xi, two.history(w)[k].history.tangential.xi);
      }
    }
  }
}

TEST(Walls, SparseHistoryIsKeptWhileTouchingAndDroppedWhenTheContactOpens) {
  Particles<3> p;
  p.add(Vec3(1.0, 0.49, 1.0), Vec3(1.0, 0.0, 0.0), 0.5, 1.0);  // sliding along the floor
  p.add(Vec3(3.0, 0.49, 1.0), Vec3::Zero(), 0.5, 1.0);
  const Box<3> box = open_box();
  Pass pass({{PlaneWall<3>{}, Law{kStiffness, kE}, Tang::from_normal_stiffness(kStiffness, kMu)}});
  const auto step = [&] {
    pass.begin_step(1);
    pass.add_forces<false>(p, box, 1e-4, 0, p.size(), 0, nullptr, StoredVelocity<3>{});
    pass.end_step(1);
  };
  step();
  step();
  ASSERT_EQ(pass.history(0).size(), 2u);
  EXPECT_EQ(pass.history(0)[0].slot, 0u);
  EXPECT_NEAR(pass.history(0)[0].history.tangential.xi[0], 2e-4, 1e-15);  // two steps of vt dt
  p.x[0][1] = 0.6;  // lifts off
  step();
  ASSERT_EQ(pass.history(0).size(), 1u);
  EXPECT_EQ(pass.history(0)[0].slot, 1u);
  p.x[0][1] = 0.49;  // a re-contact starts fresh
  step();
  ASSERT_EQ(pass.history(0).size(), 2u);
  EXPECT_NEAR(pass.history(0)[0].history.tangential.xi[0], 1e-4, 1e-15);
}

}  // namespace
