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
//   KE + U has no drift; its fluctuation is O((dt / t_c)^2) of the energy in
//   contact (Allen & Tildesley 1987, sec. 3.2). With ~100 steps per contact
//   that is < 1e-4 of the energy of the colliding pairs; the tolerance is 1e-4 of
//   the total, and 2e-4 for a long run with a few thousand collisions (the
//   small irregularity at contact onset, F ~ d^1.5, lets per-collision errors
//   random-walk a little). A contact law that is not conservative at e = 1 (any
//   damping, friction at mu = 0, a force that differs on loading and unloading)
//   loses a few per cent in the same run.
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

// A dense cluster (volume fraction ~0.25) of 200 spheres, radii 1-2 mm, flying
// apart with random velocities: many collisions in the first few hundred steps.
Simulation make_cluster(const PairInput& pi, double dt, std::uint64_t seed) {
  Simulation sim = testing::make_sim(kGlass, pi, dt);
  sim.set_skin(0.2e-3);
  add_random_spheres(sim, 200, 1.0e-3, 2.0e-3, 0.023, 0.5, seed);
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
    for (int n = 0; n < 3000; ++n) {
      sim.step();
      contacts += sim.stats().particle_contacts;
      worst = std::max(worst, norm(sim.momentum() - p0));
    }
    // Round-off: ~1e-16 per operation, summed over 200 particles and 3000 steps.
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

// With friction the engine applies the tangential force at lever arms R_i and
// R_j from the two centres, which are two different points when the spheres
// overlap by d; the pair's torque about the origin is then -d n x F_t instead of
// zero. The violation of L over a collision is bounded by d_max / (R_i + R_j)
// times the angular impulse of the friction forces; here, check that the change
// stays below 5% of the total frictional angular impulse sum R |F_t| dt
// (d / (R_i + R_j) ~ 1% for these collisions) and report the numbers.
TEST(Conservation, AngularMomentumWithFrictionChangesOnlyByTheOverlapLeverArm) {
  PairInput pi;
  pi.restitution = 0.5;
  pi.friction = 0.5;
  Simulation sim = make_cluster(pi, 1e-6, 13);
  const Vec3 l0 = angular_momentum(sim);
  Vec3 lspin0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) lspin0 += sim.particles().omega[i] * sim.particles().inertia[i];
  double friction_angular_impulse = 0;
  for (int n = 0; n < 3000; ++n) {
    sim.step();
    const Particles& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) friction_angular_impulse += norm(p.torque[i]) * sim.time_step();
  }
  const Vec3 dl = angular_momentum(sim) - l0;
  std::cout << "angular momentum change with friction: " << norm(dl)
            << ", frictional angular impulse: " << friction_angular_impulse << "\n";
  ASSERT_GT(friction_angular_impulse, 0);
  EXPECT_LT(norm(dl), 0.05 * friction_angular_impulse);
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
      ASSERT_NEAR(e / e0, 1.0, 1e-4) << "step " << n;
    }
  }
  ASSERT_EQ(quiet, 2000) << "collisions did not end";
  EXPECT_GT(contacts, 5000u);
  // No contact left: all the energy is kinetic again.
  EXPECT_NEAR(sim.kinetic_energy() / e0, 1.0, 1e-4);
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
  EXPECT_LT(worst, 2e-4);
  EXPECT_GT(pc, 5000u);
  EXPECT_GT(wc, 5000u);
  EXPECT_EQ(sim.particles().size(), 200u);
}

}  // namespace
}  // namespace demix
