// Rigid bodies: the NO_SQUISH integrator (sim/rigid_body_verlet.hpp) and
// clumps of spheres in the simulation, against closed forms and independent
// integrations.
//
// - A torque-free body conserves its kinetic energy and angular momentum:
//   NO_SQUISH is symplectic, so the energy error stays bounded, O((omega dt)^2).
// - Rotation near the intermediate axis flips (the tennis-racket theorem); the
//   flip times must be those of Euler's equations, I1 w1' = (I2 - I3) w2 w3 and
//   cyclic, integrated here by classical RK4 with a step 50 times smaller.
// - A body made of one sphere moves as the sphere (same law, same mass and
//   inertia), to round-off.
// - Momentum and angular momentum of an isolated group of colliding clumps are
//   conserved to round-off: contact forces are equal and opposite and act at
//   one contact point for both bodies (contact_geometry.hpp), and the kicks
//   and free rotations conserve both exactly in exact arithmetic.
// - On a rough incline a dumbbell with its axis down the slope cannot roll:
//   it stays when tan(theta) < mu and slides with a = g (sin - mu cos) otherwise.
// - A dumbbell dropped flat on a plane has two contacts in parallel, each with
//   the body's mass as effective mass (as LIGGGHTS's multisphere): stiffness
//   and damping double, so the damping ratio grows by sqrt(2) and the
//   restitution falls (Kodam, Bharadwaj, Curtis, Hancock & Wassgren 2009,
//   Chem. Eng. Sci. 64: the effective contact parameters of a multisphere
//   body depend on how many of its spheres touch).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/quaternion.hpp"
#include "io/binary_io.hpp"
#include "shape/clump.hpp"
#include "sim/body_rotation.hpp"
#include "sim/rigid_body_verlet.hpp"
#include "test_support.hpp"

namespace demix {
namespace {

constexpr double kPi = std::numbers::pi;

ClumpShape clump_of(std::vector<SphereElement> spheres) { return make_clump(spheres); }

// An asymmetric clump: four spheres of different sizes, not in a plane.
ClumpShape asymmetric_clump() {
  return clump_of({{{0, 0, 0}, 1.0e-3}, {{1.2e-3, 0, 0}, 0.8e-3}, {{0, 1.5e-3, 0}, 0.7e-3}, {{0.3e-3, 0.4e-3, 1.1e-3}, 0.6e-3}});
}

Vec3 body_omega(const Simulation& sim, std::size_t k) { return rotate_inverse(sim.bodies().q[k], sim.bodies().omega[k]); }

TEST(RigidBody, TorqueFreeBodyConservesEnergyAndAngularMomentum) {
  const Species s{"p", 2500, 1e7, 0.25};
  PairInput pi;
  const ClumpShape shape = asymmetric_clump();
  const Vec3 w0{30, -120, 50};  // rad/s, world frame
  const double dt = 1e-3 / norm(w0);  // omega dt = 1e-3, a typical DEM step for a spinning grain
  Simulation sim = testing::make_sim(s, pi, dt);
  sim.add_clump(0, shape, 0, 1.0, {0, 0, 0}, from_axis_angle({1, 2, 3}, 0.7), {0.01, 0, 0}, w0);
  sim.compute_forces();
  const double e0 = sim.kinetic_energy();
  const Vec3 l0 = sim.angular_momentum() - cross(sim.bodies().x[0], sim.bodies().v[0] * sim.bodies().mass[0]);
  double worst_e = 0, worst_l = 0;
  for (int k = 0; k < 100000; ++k) {
    sim.step();
    if (k % 1000 == 999) {
      const Bodies& b = sim.bodies();
      worst_e = std::max(worst_e, std::fabs(sim.kinetic_energy() / e0 - 1));
      worst_l = std::max(worst_l, norm(b.angular_momentum(0) - l0) / norm(l0));
    }
  }
  EXPECT_LT(worst_e, 1e-6);
  EXPECT_LT(worst_l, 1e-6);
  // It really turned: the orientation moved far from where it started.
  EXPECT_GT(std::fabs(sim.time() * norm(w0)), 99.0);
}

// Euler's equations in the body frame, by RK4.
Vec3 euler_rhs(const Vec3& w, const Vec3& i) {
  return {(i.y - i.z) * w.y * w.z / i.x, (i.z - i.x) * w.z * w.x / i.y, (i.x - i.y) * w.x * w.y / i.z};
}

// Times at which the intermediate-axis component changes sign.
std::vector<double> rk4_flips(Vec3 w, const Vec3& inertia, double h, double t_end) {
  std::vector<double> flips;
  double t = 0;
  while (t < t_end) {
    const Vec3 k1 = euler_rhs(w, inertia), k2 = euler_rhs(w + k1 * (h / 2), inertia),
               k3 = euler_rhs(w + k2 * (h / 2), inertia), k4 = euler_rhs(w + k3 * h, inertia);
    const Vec3 next = w + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6);
    if ((next.y > 0) != (w.y > 0)) flips.push_back(t + h * w.y / (w.y - next.y));
    w = next;
    t += h;
  }
  return flips;
}

TEST(RigidBody, RotationNearTheIntermediateAxisFlipsWithEulersPeriod) {
  const Species s{"p", 2500, 1e7, 0.25};
  const ClumpShape shape = asymmetric_clump();
  const Vec3 inertia = shape.principal_moments * s.density;
  ASSERT_LT(inertia.x, inertia.y);
  ASSERT_LT(inertia.y, inertia.z);
  const Vec3 wb0{2, 100, 2};  // body frame: nearly about the intermediate axis
  const double dt = 1e-5;     // omega dt = 1e-3
  // The reference first: its third flip sets how long to run.
  const std::vector<double> ref = rk4_flips(wb0, inertia, dt / 50, 2.0);
  ASSERT_GE(ref.size(), 3u);
  const double period = 2 * (ref[1] - ref[0]);
  const double t_end = ref[2] + 0.25 * period;
  Simulation sim = testing::make_sim(s, PairInput{}, dt);
  const Quaternion q0 = from_axis_angle({0.3, -1, 0.2}, 1.1);
  sim.add_clump(0, shape, 0, 1.0, {0, 0, 0}, q0, {}, rotate(q0, wb0));
  sim.compute_forces();
  std::vector<double> flips;
  double last = body_omega(sim, 0).y;
  while (sim.time() < t_end) {
    sim.step();
    const double now = body_omega(sim, 0).y;
    if ((now > 0) != (last > 0)) flips.push_back(sim.time() - dt * now / (now - last));
    last = now;
  }
  ASSERT_EQ(flips.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(flips[k], ref[k], 1e-3 * period) << "flip " << k;
}

// A sphere and a one-sphere body, each dropped spinning and sliding onto a
// rough floor: the same trajectory to round-off.
TEST(RigidBody, OneSphereBodyMovesAsTheSphere) {
  const Species ball{"ball", 2500, 5e7, 0.25}, floor_species{"floor", 0, 1e9, 0.25};
  PairInput pi;
  pi.restitution = 0.6;
  pi.friction = 0.4;
  pi.rolling = RollingLaw::Epsd;
  pi.rolling_friction = 0.1;
  const double r = 2e-3, dt = 2e-6;
  auto make = [&] {
    Simulation sim = testing::make_sim(ball, floor_species, pi, dt, {0, 0, -9.81});
    Wall floor;
    floor.species = 1;
    floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
    sim.add_wall(floor);
    return sim;
  };
  Simulation a = make(), b = make();
  const Vec3 x0{0, 0, 1.05 * r}, v0{0.3, 0.1, -0.4}, w0{5, -40, 8};
  a.add_particle(0, r, x0, v0);
  a.particles().omega[0] = w0;
  b.add_clump(0, clump_of({{{0, 0, 0}, r}}), 0, 1.0, x0, from_axis_angle({1, 1, 0}, 0.4), v0, w0);
  a.compute_forces();
  b.compute_forces();
  ASSERT_NEAR(b.bodies().mass[0] / a.particles().mass[0], 1, 1e-12);
  for (int k = 0; k < 20000; ++k) {
    a.step();
    b.step();
  }
  const Particles& p = a.particles();
  const Bodies& q = b.bodies();
  EXPECT_GT(norm(p.v[0] - v0), 0.1);  // it bounced and rolled
  EXPECT_LT(norm(p.x[0] - q.x[0]), 1e-9 * r);
  EXPECT_LT(norm(p.v[0] - q.v[0]), 1e-9 * norm(p.v[0]));
  EXPECT_LT(norm(p.omega[0] - q.omega[0]), 1e-9 * norm(p.omega[0]));
}

TEST(RigidBody, HeadOnCollisionOfOneSphereBodiesEqualsTheSpheres) {
  const Species s{"p", 2500, 5e7, 0.25};
  PairInput pi;
  pi.restitution = 0.7;
  pi.friction = 0.3;
  const double r = 1e-3, dt = 1e-7;
  Simulation a = testing::make_sim(s, pi, dt), b = testing::make_sim(s, pi, dt);
  a.add_particle(0, r, {-1.1 * r, 0, 0}, {0.5, 0, 0});
  a.add_particle(0, 0.8 * r, {1.1 * r, 0.2 * r, 0}, {-0.5, 0, 0});
  b.add_clump(0, clump_of({{{0, 0, 0}, r}}), 0, 1.0, {-1.1 * r, 0, 0}, {}, {0.5, 0, 0});
  b.add_clump(0, clump_of({{{0, 0, 0}, 0.8 * r}}), 0, 1.0, {1.1 * r, 0.2 * r, 0}, from_axis_angle({0, 0, 1}, 1), {-0.5, 0, 0});
  a.compute_forces();
  b.compute_forces();
  for (int k = 0; k < 20000; ++k) {
    a.step();
    b.step();
  }
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_GT(std::fabs(a.particles().v[i].x + (i == 0 ? -0.5 : 0.5)), 0.1) << "they collided";
    EXPECT_LT(norm(a.particles().v[i] - b.bodies().v[i]), 1e-9) << i;
    EXPECT_LT(norm(a.particles().omega[i] - b.bodies().omega[i]), 1e-9 * (1 + norm(a.particles().omega[i]))) << i;
  }
}

// Clumps of three spheres thrown at each other, no gravity, no walls.
Simulation colliding_clumps(int threads) {
  const Species s{"p", 2500, 5e7, 0.25};
  PairInput pi;
  pi.restitution = 0.5;
  pi.friction = 0.5;
  pi.rolling = RollingLaw::Epsd;
  pi.rolling_friction = 0.2;
  Simulation sim = testing::make_sim(s, pi, 1e-7);
  sim.set_threads(threads);
  const ClumpShape tri = clump_of({{{0, 0, 0}, 1e-3}, {{1.4e-3, 0, 0}, 0.9e-3}, {{0.6e-3, 1.2e-3, 0}, 0.8e-3}});
  Rng rng(7);
  for (int k = 0; k < 8; ++k) {
    const Vec3 x{(k % 2) * 4.2e-3, ((k / 2) % 2) * 4.2e-3, (k / 4) * 4.2e-3};
    const Vec3 v = (Vec3{2.1e-3, 2.1e-3, 2.1e-3} - x) * 200.0 + Vec3{rng.uniform() - 0.5, rng.uniform() - 0.5, 0} * 0.1;
    sim.add_clump(0, tri, 0, 1.0, x, random_orientation(rng), v, Vec3{rng.uniform(), rng.uniform(), rng.uniform()} * 50);
  }
  sim.compute_forces();
  return sim;
}

TEST(RigidBody, CollidingClumpsConserveMomentumAndAngularMomentum) {
  Simulation sim = colliding_clumps(1);
  const Vec3 p0 = sim.momentum(), l0 = sim.angular_momentum();
  double p_scale = 0, l_scale = 0;
  const Bodies& b = sim.bodies();
  for (std::size_t k = 0; k < b.size(); ++k) {
    p_scale += b.mass[k] * norm(b.v[k]);
    l_scale += norm(cross(b.x[k], b.v[k] * b.mass[k])) + norm(b.angular_momentum(k));
  }
  std::size_t max_contacts = 0;
  for (int k = 0; k < 30000; ++k) {
    sim.step();
    max_contacts = std::max(max_contacts, sim.stats().particle_contacts);
  }
  EXPECT_GE(max_contacts, 4u);
  EXPECT_LT(norm(sim.momentum() - p0), 1e-13 * p_scale);
  EXPECT_LT(norm(sim.angular_momentum() - l0), 1e-12 * l_scale);
  EXPECT_LT(sim.kinetic_energy(), 0.9 * 0.5 * p_scale * 200 * 2.1e-3 * std::sqrt(3.0)) << "collisions dissipated";
}

// Two spheres of radius r, centres 1.6 r apart, axis down the slope. The
// slope is the floor z = 0 with gravity tilted by theta.
struct InclineRun {
  double displacement, speed, acceleration, spin;
};
InclineRun dumbbell_on_incline(double theta, double mu) {
  const Species ball{"ball", 2500, 5e7, 0.25}, floor_species{"floor", 0, 5e7, 0.25};
  PairInput pi;
  pi.restitution = 0.3;
  pi.friction = mu;
  const double r = 2e-3, g = 9.81, dt = 2e-6;
  const Vec3 gravity{g * std::sin(theta), 0, -g * std::cos(theta)};
  Simulation sim = testing::make_sim(ball, floor_species, pi, dt, {0, 0, -g});
  Wall floor;
  floor.species = 1;
  floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  sim.add_wall(floor);
  sim.add_clump(0, clump_of({{{-0.8 * r, 0, 0}, r}, {{0.8 * r, 0, 0}, r}}), 0, 1.0, {0, 0, 0.999 * r}, {});
  sim.compute_forces();
  // Settle on the level floor, then tilt gravity: both contacts carry the load.
  for (int k = 0; k < 20000; ++k) sim.step();
  sim.set_gravity(gravity);
  const Vec3 x0 = sim.bodies().x[0];
  for (int k = 0; k < 10000; ++k) sim.step();
  const double t1 = sim.time(), v1 = sim.bodies().v[0].x;
  for (int k = 0; k < 20000; ++k) sim.step();
  const double t2 = sim.time(), v2 = sim.bodies().v[0].x;
  return {sim.bodies().x[0].x - x0.x, v2, (v2 - v1) / (t2 - t1), norm(sim.bodies().omega[0])};
}

TEST(RigidBody, DumbbellOnARoughInclineSlidesOnlyWhenTanThetaExceedsMu) {
  const double mu = 0.4, g = 9.81, r = 2e-3;
  const double steep = std::atan(mu) + 0.1, shallow = std::atan(mu) - 0.1;
  const InclineRun slide = dumbbell_on_incline(steep, mu);
  EXPECT_NEAR(slide.acceleration, g * (std::sin(steep) - mu * std::cos(steep)),
              0.01 * g * (std::sin(steep) - mu * std::cos(steep)));
  EXPECT_LT(slide.spin * r, 1e-3 * slide.speed) << "it slides, it does not roll";
  const InclineRun stay = dumbbell_on_incline(shallow, mu);
  EXPECT_LT(std::fabs(stay.displacement), 1e-3 * r);
  EXPECT_LT(std::fabs(stay.speed), 1e-4);
}

TEST(RigidBody, ClumpAtRestOnAPlaneStaysAtRest) {
  const Species ball{"ball", 2500, 5e7, 0.25}, floor_species{"floor", 0, 5e7, 0.25};
  PairInput pi;
  pi.restitution = 0.3;
  pi.friction = 0.5;
  const double r = 2e-3, dt = 2e-6;
  Simulation sim = testing::make_sim(ball, floor_species, pi, dt, {0, 0, -9.81});
  Wall floor;
  floor.species = 1;
  floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  sim.add_wall(floor);
  // Three unequal spheres in a triangle lying flat.
  sim.add_clump(0, clump_of({{{0, 0, 0}, r}, {{1.6 * r, 0, 0}, r}, {{0.7 * r, 1.5 * r, 0}, r}}), 0, 1.0,
                {0, 0, 0.999 * r}, {});
  sim.compute_forces();
  for (int k = 0; k < 30000; ++k) sim.step();
  const Vec3 x0 = sim.bodies().x[0];
  const Quaternion q0 = sim.bodies().q[0];
  for (int k = 0; k < 100000; ++k) sim.step();
  const Vec3 dx = sim.bodies().x[0] - x0;
  EXPECT_LT(std::hypot(dx.x, dx.y), 1e-9) << "no creeping drift";
  EXPECT_LT(std::fabs(dx.z), 1e-9);
  const Quaternion dq = conjugate(q0) * sim.bodies().q[0];
  EXPECT_LT(2 * norm(dq.vec()), 1e-7) << "no creeping spin (rad)";
  EXPECT_LT(norm(sim.bodies().omega[0]), 1e-6);
}

TEST(RigidBody, DumbbellDroppedFlatReboundsWithTheDampingOfTwoContactsInParallel) {
  const Species ball{"ball", 2500, 5e7, 0.25}, floor_species{"floor", 0, 5e7, 0.25};
  const double e = 0.6, tc = 1e-5, r = 2e-3, dt = tc / 2000;
  PairInput pi;
  pi.law = NormalLaw::Linear;
  pi.restitution = e;
  pi.friction = 0.3;
  pi.collision_time = tc;
  Simulation sim = testing::make_sim(ball, floor_species, pi, dt);
  Wall floor;
  floor.species = 1;
  floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  sim.add_wall(floor);
  const double v0 = 0.5;
  sim.add_clump(0, clump_of({{{-0.9 * r, 0, 0}, r}, {{0.9 * r, 0, 0}, r}}), 0, 1.0, {0, 0, r + 0.1 * v0 * tc},
                {}, {0, 0, -v0});
  sim.compute_forces();
  double t_first = -1, t_last = -1;
  while (sim.time() < 5 * tc) {
    sim.step();
    if (sim.stats().wall_contacts > 0) {
      EXPECT_EQ(sim.stats().wall_contacts, 2u);
      if (t_first < 0) t_first = sim.time();
      t_last = sim.time();
    }
  }
  // Each contact: k = M (pi^2 + ln^2 e) / tc^2 and damping 2 gamma M with
  // gamma = -ln e / tc (contact_law.hpp, linear_response). Two in parallel on
  // the body's mass M: omega0^2 = 2 k / M, gamma' = 2 gamma, so
  // e' = exp(-gamma' pi / sqrt(omega0^2 - gamma'^2)), t_c' = pi / sqrt(...).
  const double le = std::log(e), gamma2 = -2 * le / tc, w2 = 2 * (kPi * kPi + le * le) / (tc * tc);
  const double e_expected = std::exp(-gamma2 * kPi / std::sqrt(w2 - gamma2 * gamma2));
  const double tc_expected = kPi / std::sqrt(w2 - gamma2 * gamma2);
  EXPECT_NEAR(sim.bodies().v[0].z / v0, e_expected, 2e-3);
  EXPECT_LT(e_expected, e - 0.1) << "the two contacts damp more than one";
  EXPECT_NEAR(t_last - t_first, tc_expected, 2 * dt + 1e-3 * tc_expected);
  EXPECT_LT(norm(sim.bodies().omega[0]), 1e-9) << "dropped flat, it stays flat";
}

TEST(RigidBody, ClumpsGiveTheSameBitsForAnyThreadCountAndAfterACheckpoint) {
  auto bed = [](int threads) {
    const Species s{"p", 2500, 5e7, 0.25}, wall{"w", 0, 5e7, 0.25};
    PairInput pi;
    pi.friction = 0.5;
    Simulation sim = testing::make_sim(s, wall, pi, 2e-6, {0, 0, -9.81});
    sim.set_threads(threads);
    Wall box;
    box.name = "box";
    box.species = 1;
    box.primitives = make_box({0, 0, 0}, {0.05, 0.05, 0.2}, {"+z"});
    sim.add_wall(box);
    const ClumpShape tri = clump_of({{{0, 0, 0}, 1e-3}, {{1.4e-3, 0, 0}, 0.9e-3}, {{0.6e-3, 1.2e-3, 0}, 0.8e-3}});
    Rng rng(11);
    for (int k = 0; k < 520; ++k) {
      const Vec3 x{2.5e-3 + 5e-3 * (k % 9), 2.5e-3 + 5e-3 * ((k / 9) % 9), 3e-3 + 5e-3 * (k / 81)};
      sim.add_clump(0, tri, 0, 1.0, x, random_orientation(rng), {rng.uniform() - 0.5, rng.uniform() - 0.5, 0});
    }
    sim.compute_forces();
    return sim;
  };
  Simulation one = bed(1), two = bed(2), resumed = bed(1);
  ASSERT_GT(one.particles().size(), 1000u);
  for (int k = 0; k < 400; ++k) {
    one.step();
    two.step();
    resumed.step();
  }
  BinaryWriter w;
  resumed.save_state(w);
  Simulation loaded = bed(1);
  BinaryReader r(w.bytes().data(), w.bytes().size());
  loaded.load_state(r);
  for (int k = 0; k < 400; ++k) {
    one.step();
    two.step();
    loaded.step();
  }
  const Bodies &a = one.bodies(), &b = two.bodies(), &c = loaded.bodies();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  double moved = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(std::memcmp(&a.x[k], &b.x[k], sizeof(Vec3)), 0) << k;
    EXPECT_EQ(std::memcmp(&a.q[k], &b.q[k], sizeof(Quaternion)), 0) << k;
    EXPECT_EQ(std::memcmp(&a.x[k], &c.x[k], sizeof(Vec3)), 0) << k;
    EXPECT_EQ(std::memcmp(&a.conj[k], &c.conj[k], sizeof a.conj[k]), 0) << k;
    moved = std::max(moved, std::fabs(a.v[k].z));
  }
  EXPECT_GT(moved, 1e-3) << "the bed was moving";
}

// Bodies are renumbered in the order of their first particles whenever the
// particles are renumbered along space (Simulation::bodies_follow_particles):
// each body must still own its particles (same id, each particle at its
// place in the body), and a free sphere in a block of clump particles, whose
// kick the sphere integrator no longer skips with its block, must still fall
// as a free sphere: Verlet is exact under a constant force.
TEST(RigidBody, BodiesFollowTheirParticlesAndFreeSpheresAmongThemStillMove) {
  const Species s{"p", 2500, 5e7, 0.25};
  PairInput pi;
  pi.friction = 0.5;
  const double dt = 2e-6, g = 9.81;
  Simulation sim = testing::make_sim(s, pi, dt, {0, 0, -g});
  const ClumpShape tri = clump_of({{{0, 0, 0}, 1e-3}, {{1.4e-3, 0, 0}, 0.9e-3}, {{0.6e-3, 1.2e-3, 0}, 0.8e-3}});
  Rng rng(5);
  // Made in the reverse of the store's spatial order (top layer first, -x
  // first), with one free sphere among them, far enough from all.
  for (int k = 299; k >= 0; --k) {
    const Vec3 x{5e-3 * (k % 10), 5e-3 * ((k / 10) % 10), 5e-3 * (k / 100)};
    sim.add_clump(0, tri, 0, 1.0, x, random_orientation(rng), {});
    if (k == 155) sim.add_particle(0, 1e-3, x + Vec3{2.5e-3, 2.5e-3, 2.5e-3});
  }
  std::size_t free_slot = sim.particles().size();
  const auto free_id = [&] {
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      if (sim.particles().body[i] < 0) return sim.particles().id[i];
    return std::int64_t{-1};
  }();
  ASSERT_GE(free_id, 0);
  const double z0 = [&] {
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      if (sim.particles().id[i] == free_id) return sim.particles().x[i].z;
    return 0.0;
  }();
  sim.compute_forces();
  const int steps = 500;
  for (int k = 0; k < steps; ++k) sim.step();
  const Particles& p = sim.particles();
  const Bodies& b = sim.bodies();
  ASSERT_EQ(b.size(), 300u);
  std::vector<std::size_t> first(b.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body[i] < 0) {
      free_slot = i;
      continue;
    }
    const auto k = static_cast<std::size_t>(p.body[i]);
    first[k] = std::min(first[k], i);
    EXPECT_EQ(p.id[i], b.id[k]) << "slot " << i;
    EXPECT_LT(norm(p.x[i] - (b.x[k] + rotate(b.q[k], p.body_offset[i]))), 1e-15) << "slot " << i;
  }
  bool made_order = true;
  for (std::size_t k = 1; k < b.size(); ++k) {
    EXPECT_LT(first[k - 1], first[k]) << "body " << k;
    made_order = made_order && b.id[k - 1] < b.id[k];
  }
  EXPECT_FALSE(made_order) << "the bodies were renumbered";
  ASSERT_LT(free_slot, p.size());
  EXPECT_EQ(p.id[free_slot], free_id);
  const double t = steps * dt;
  EXPECT_NEAR(p.x[free_slot].z, z0 - 0.5 * g * t * t, 1e-12);
  EXPECT_NEAR(p.v[free_slot].z, -g * t, 1e-12);
}

// The polynomial sine and cosine of the sub-rotations (sim/body_rotation.hpp)
// against the library's, over their whole range and at tiny angles.
TEST(RigidBody, PolynomialSineAndCosineAreTheLibrarysToTwoUnitsInTheLastPlace) {
  const double eps = std::numeric_limits<double>::epsilon();
  double worst_s = 0, worst_c = 0;
  auto check = [&](double x) {
    double s, c;
    body_rotation::small_sincos(x, s, c);
    const double ls = std::sin(x), lc = std::cos(x);
    if (ls != 0) worst_s = std::max(worst_s, std::fabs(s - ls) / (eps * std::fabs(ls)));
    worst_c = std::max(worst_c, std::fabs(c - lc) / (eps * lc));
  };
  for (int k = -20000; k <= 20000; ++k) check(body_rotation::kPolynomialLimit * k / 20000.0);
  for (double x = 1e-300; x < 1e-2; x *= 1.7) {
    check(x);
    check(-x);
  }
  EXPECT_LE(worst_s, 2.0);
  EXPECT_LE(worst_c, 2.0);
}

// Bodies rotated in SIMD batches get the bits each gets alone, also a body
// turning by more than pi/4 in the step (the library's sine on its lane).
TEST(RigidBody, BatchedRotationGivesEachBodyTheBitsItGetsAlone) {
  Bodies batch;
  Rng rng(5);
  for (int k = 0; k < 2 * static_cast<int>(kLanes) + 3; ++k) {
    const Vec3 inertia{1e-9 * (1 + rng.uniform()), 2e-9 * (1 + rng.uniform()), 3e-9 * (1 + rng.uniform())};
    const Vec3 w = k == 3 ? Vec3{1e6, -5e5, 3e5} : Vec3{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5} * 300.0;
    batch.add(k, 0, 0, 1.0, 1e-6, 1e-9, inertia, {}, random_orientation(rng), {}, w);
    batch.torque[k] = Vec3{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5} * 1e-7;
  }
  Bodies alone = batch;
  const double dt = 1e-5;
  for (bool first : {true, false, true}) {
    rotate_bodies(batch, 0, batch.size(), dt, first);
    for (std::size_t k = 0; k < alone.size(); ++k) rotate_bodies(alone, k, k + 1, dt, first);
  }
  for (std::size_t k = 0; k < batch.size(); ++k) {
    EXPECT_EQ(std::memcmp(&batch.q[k], &alone.q[k], sizeof(Quaternion)), 0) << k;
    EXPECT_EQ(std::memcmp(&batch.conj[k], &alone.conj[k], sizeof batch.conj[k]), 0) << k;
    EXPECT_EQ(std::memcmp(&batch.omega[k], &alone.omega[k], sizeof(Vec3)), 0) << k;
  }
  // The fast body turns by more than pi/4 in a sub-rotation (half its body
  // rate about an axis, over dt or dt/2).
  const Vec3 wb = rotate_inverse(batch.q[3], batch.omega[3]);
  const double turn = std::max({std::fabs(wb.x) * dt / 2, std::fabs(wb.y) * dt / 4, std::fabs(wb.z) * dt / 4});
  EXPECT_GT(turn, body_rotation::kPolynomialLimit);
}

}  // namespace
}  // namespace demix
