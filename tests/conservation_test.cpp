// Conservation laws for many-particle systems.
//
// * Linear momentum: every particle-particle contact applies +F to one sphere
//   and -F to the other (Newton's third law), so with no walls and no gravity
//   sum m v is constant, whatever the contact law, damping, friction or rolling
//   resistance: the only error is floating-point round-off.
// * Angular momentum about the origin, L = sum (x_i x m_i v_i + I_i omega_i):
//   the pair's forces act along the line of centres plus, with friction, a
//   tangential force at the contact point; the torque of the pair about the
//   origin is (x_i - x_j) x F + tau_i + tau_j. With zero friction only the
//   central force remains and L is conserved exactly (to round-off).
// * Energy: with e = 1 (no damping) and zero friction, the Hertz contact is
//   conservative with potential U = 8/15 E* sqrt(R*) d^(5/2) (the integral of
//   4/3 E* sqrt(R*) d^(3/2); Johnson 1985, sec. 4.2), also against fixed plane
//   walls (R* = R). Velocity Verlet is symplectic, so the total energy
//   KE + U has no drift; its error is O((dt / t_c)^2) of the energy stored in
//   the contacts at that moment (Allen & Tildesley 1987, sec. 3.2; Hairer,
//   Lubich & Wanner 2003), plus a small random walk of per-collision errors
//   (the force d^1.5 is not smooth at contact onset). Here dt / t_c ~ 1e-2 and a
//   few per cent of the spheres are in contact at a time, so |dE| / E ~ 1e-6
//   per collision; tolerances: 1e-5 for the dispersing cluster, 5e-5 for the
//   closed box (over a thousand particle-particle and several hundred wall
//   collisions). Any dissipation at e = 1, friction acting at mu = 0, or a
//   normal force that differs on loading and unloading loses orders of
//   magnitude more.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

#include "test_support.hpp"

namespace demix {
namespace {

constexpr double kPi = std::numbers::pi;
const Species kGlass{"glass", 2500, 1.0e9, 0.25};

// Random sequential addition of n non-overlapping spheres with radii uniform in
// [r_min, r_max] in the cube [0, side]^3, with random velocities in [-v, v]^3.
void add_random_spheres(Simulation& sim, int n, double r_min, double r_max, double side, double v,
                        std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> xs;
  std::vector<double> rs;
  int tries = 0;
  while (static_cast<int>(xs.size()) < n) {
    ASSERT_LT(++tries, 1000000) << "packing too dense";
    const double r = r_min + (r_max - r_min) * u(rng);
    const Vec3 x{r + (side - 2 * r) * u(rng), r + (side - 2 * r) * u(rng), r + (side - 2 * r) * u(rng)};
    bool ok = true;
    for (std::size_t k = 0; k < xs.size() && ok; ++k) ok = norm(x - xs[k]) > r + rs[k];
    if (!ok) continue;
    xs.push_back(x);
    rs.push_back(r);
    sim.add_particle(0, r, x, {v * (2 * u(rng) - 1), v * (2 * u(rng) - 1), v * (2 * u(rng) - 1)});
  }
}

Vec3 angular_momentum(const Simulation& sim) {
  const Particles& p = sim.particles();
  Vec3 l;
  for (std::size_t i = 0; i < p.size(); ++i) l += cross(p.x[i], p.v[i] * p.mass[i]) + p.omega[i] * p.inertia[i];
  return l;
}

double momentum_scale(const Simulation& sim) {
  double s = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) s += sim.particles().mass[i] * norm(sim.particles().v[i]);
  return s;
}

// Elastic Hertz energy stored in all particle-particle and particle-wall contacts.
double hertz_potential(const Simulation& sim) {
  const Particles& p = sim.particles();
  const MaterialTable& mt = sim.materials();
  double u = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = p.radius[i] + p.radius[j] - norm(p.x[i] - p.x[j]);
      if (d <= 0) continue;
      const double rs = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
      const double es = effective_youngs(mt.species(p.species[i]), mt.species(p.species[j]));
      u += 8.0 / 15.0 * es * std::sqrt(rs) * std::pow(d, 2.5);
    }
  for (const Wall& w : sim.walls())
    for (const Primitive& prim : w.primitives)
      for (std::size_t i = 0; i < p.size(); ++i) {
        const auto hit = touch(prim, w.to_local(p.x[i]), p.radius[i]);
        if (!hit) continue;
        const double es = effective_youngs(mt.species(p.species[i]), mt.species(w.species));
        u += 8.0 / 15.0 * es * std::sqrt(p.radius[i]) * std::pow(hit->overlap, 2.5);
      }
  return u;
}

// A dense cluster (volume fraction ~0.3) of 200 spheres, radii 1-2 mm, flying
// apart with random velocities: many collisions in the first few hundred steps.
Simulation make_cluster(const PairInput& pi, double dt, std::uint64_t seed) {
  Simulation sim = testing::make_sim(kGlass, pi, dt);
  sim.set_skin(0.2e-3);
  add_random_spheres(sim, 200, 1.0e-3, 2.0e-3, 0.0215, 0.5, seed);
  sim.compute_forces();
  return sim;
}

TEST(Conservation, MomentumIsConservedWithoutWallsForEveryContactLaw) {
  std::vector<PairInput> laws(3);
  laws[0].restitution = 0.5;  // Hertz-Mindlin, friction, EPSD rolling
  laws[0].friction = 0.5;
  laws[0].rolling = RollingLaw::Epsd;
  laws[0].rolling_friction = 0.1;
  laws[1].law = NormalLaw::Linear;  // linear, constant-torque rolling
  laws[1].restitution = 0.3;
  laws[1].friction = 0.8;
  laws[1].collision_time = 5e-5;
  laws[1].rolling = RollingLaw::ConstantTorque;
  laws[1].rolling_friction = 0.05;
  laws[2].restitution = 1.0;  // elastic, frictionless
  laws[2].friction = 0.0;
  for (std::size_t k = 0; k < laws.size(); ++k) {
    Simulation sim = make_cluster(laws[k], 1e-6, 7 + k);
    const Vec3 p0 = sim.momentum();
    const double scale = momentum_scale(sim);
    std::size_t contacts = 0;
    double worst = 0;
    for (int n = 0; n < 5000; ++n) {
      sim.step();
      contacts += sim.stats().particle_contacts;
      worst = std::max(worst, norm(sim.momentum() - p0));
    }
    // Round-off: ~1e-16 per operation, summed over 200 particles and 5000 steps.
    EXPECT_LT(worst, 1e-12 * scale) << "law " << k;
    EXPECT_GT(contacts, 10000u) << "law " << k << ": too few collisions for the test to mean anything";
  }
}

TEST(Conservation, AngularMomentumIsConservedWithoutFriction) {
  for (double e : {1.0, 0.4}) {
    PairInput pi;
    pi.restitution = e;
    pi.friction = 0.0;
    Simulation sim = make_cluster(pi, 1e-6, 11);
    const Vec3 l0 = angular_momentum(sim);
    // Scale: sum |x| m |v| (the origin is a corner of the cluster).
    double scale = 0;
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      scale += norm(sim.particles().x[i]) * sim.particles().mass[i] * norm(sim.particles().v[i]);
    double worst = 0;
    for (int n = 0; n < 3000; ++n) {
      sim.step();
      worst = std::max(worst, norm(angular_momentum(sim) - l0));
    }
    EXPECT_LT(worst, 1e-12 * scale) << "e = " << e;
  }
}

// With friction, L is conserved only if the two tangential forces of a pair,
// +F_t on i and -F_t on j, act at one common point: then the pair's torque about
// the origin is (x_i - x_j) x F_t + tau_i + tau_j = 0. The common point on the
// line of centres is at arm_i = R_i - d/2 from i and arm_j = R_j - d/2 from j
// (arm_i + arm_j = |x_i - x_j|), as LAMMPS's pair granular does
// (dist_to_contact = radi - 0.5 delta), and so does demix. Lever arms R_i and
// R_j instead would be two points a distance d apart: each frictional contact
// would add a spurious torque -d n x F_t and L would drift by ~d / (R_i + R_j)
// of the frictional angular impulse. Checked here with one oblique collision of two spinning spheres, where the
// whole change of L is that spurious torque, and with the cluster.
TEST(Conservation, AngularMomentumIsConservedWithFriction) {
  PairInput pi;
  pi.restitution = 0.5;
  pi.friction = 0.5;
  {
    Simulation sim = testing::make_sim(kGlass, pi, 1e-7);
    const double r = 1.5e-3;
    sim.add_particle(0, r, {0, 0, 0}, {1.0, 0, 0});
    sim.add_particle(0, r, {2.2 * r, 1.2 * r, 0.3 * r}, {-1.0, 0, 0});
    sim.particles().omega[0] = {100, -300, 500};
    sim.particles().omega[1] = {-200, 50, 400};
    sim.compute_forces();
    const Vec3 l0 = angular_momentum(sim);
    Vec3 spin0 = sim.particles().omega[0] * sim.particles().inertia[0];
    std::size_t contacts = 0;
    for (int n = 0; n < 20000; ++n) {
      sim.step();
      contacts += sim.stats().particle_contacts;
    }
    ASSERT_GT(contacts, 100u);
    // The collision must have exchanged spin, or the test proves nothing.
    const Vec3 spin1 = sim.particles().omega[0] * sim.particles().inertia[0];
    const double scale = norm(spin1 - spin0);
    ASSERT_GT(scale, 1e-3 * norm(spin0));
    EXPECT_LT(norm(angular_momentum(sim) - l0), 1e-9 * scale) << "two-sphere oblique collision";
  }
  {
    Simulation sim = make_cluster(pi, 1e-6, 13);
    const Vec3 l0 = angular_momentum(sim);
    double scale = 0;
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      scale += norm(sim.particles().x[i]) * sim.particles().mass[i] * norm(sim.particles().v[i]);
    for (int n = 0; n < 5000; ++n) sim.step();
    EXPECT_LT(norm(angular_momentum(sim) - l0), 1e-12 * scale) << "cluster";
  }
}

TEST(Conservation, ElasticFrictionlessKineticEnergyReturnsAfterCollisionsEnd) {
  PairInput pi;
  pi.restitution = 1.0;
  pi.friction = 0.0;
  Simulation sim = make_cluster(pi, 5e-7, 17);
  const double e0 = sim.kinetic_energy() + hertz_potential(sim);
  std::size_t contacts = 0;
  int quiet = 0;
  int n = 0;
  for (; n < 200000 && quiet < 2000; ++n) {
    sim.step();
    const std::size_t c = sim.stats().particle_contacts;
    contacts += c;
    quiet = c == 0 ? quiet + 1 : 0;
    if (n % 200 == 0) {
      const double e = sim.kinetic_energy() + hertz_potential(sim);
      ASSERT_NEAR(e / e0, 1.0, 1e-5) << "step " << n;
    }
  }
  ASSERT_EQ(quiet, 2000) << "collisions did not end";
  EXPECT_GT(contacts, 5000u);
  // No contact left: all the energy is kinetic again.
  EXPECT_NEAR(sim.kinetic_energy() / e0, 1.0, 1e-5);
}

TEST(Conservation, ElasticFrictionlessEnergyInClosedBox) {
  PairInput pi;
  pi.restitution = 1.0;
  pi.friction = 0.0;
  Simulation sim = testing::make_sim(kGlass, kGlass, pi, 5e-7);
  const double side = 0.03;
  Wall box;
  box.name = "box";
  box.species = 1;
  box.primitives = make_box({0, 0, 0}, {side, side, side}, {});
  sim.add_wall(box);
  sim.set_skin(0.2e-3);
  add_random_spheres(sim, 200, 1.0e-3, 2.0e-3, side, 1.0, 23);
  sim.compute_forces();
  const double e0 = sim.kinetic_energy() + hertz_potential(sim);
  std::size_t pc = 0, wc = 0;
  double worst = 0;
  for (int n = 0; n < 40000; ++n) {
    sim.step();
    pc += sim.stats().particle_contacts;
    wc += sim.stats().wall_contacts;
    if (n % 100 == 0) worst = std::max(worst, std::fabs((sim.kinetic_energy() + hertz_potential(sim)) / e0 - 1));
  }
  EXPECT_LT(worst, 5e-5);
  EXPECT_GT(pc, 5000u);
  EXPECT_GT(wc, 5000u);
  EXPECT_EQ(sim.particles().size(), 200u);
}

}  // namespace
}  // namespace demix
