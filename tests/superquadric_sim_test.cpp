// Superquadric particles in the simulation (sim/shape_pair_forces.hpp,
// sim/shape_wall_forces.hpp), against the sphere path, conservation laws and
// the geometry of tipping.
//
// - n = 2 with equal half-axes is a sphere: the same forces, torques and
//   trajectories as the sphere path, pairs and walls alike, to round-off
//   (the narrow phase's normal and overlap agree to about 1e-15, the laws are
//   the same functions).
// - Elastic, frictionless collisions of blocky particles keep the kinetic
//   energy (the Hertz law without damping is conservative; velocity Verlet
//   gives it back to O(dt^2)); every collision keeps momentum and angular
//   momentum to round-off (one contact point and opposite forces).
// - A block on a rough incline tips, rather than slides, once the incline is
//   steeper than the angle at which its centre of mass passes over its
//   support point: for |x|^n + |y|^n + |z|^n = 1 the largest angle between a
//   support direction u and the support point x(u), 22.0 degrees for
//   n = 4.55 and 32.8 for n = 10.05 (the support point is
//   x_i = sign(u_i) |u_i|^(q-1) / |u|_q^(q-1), q = n / (n - 1); computed in the
//   test). A sphere rolls at any angle.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "core/quaternion.hpp"
#include "io/binary_io.hpp"
#include "shape/mass_properties.hpp"
#include "test_support.hpp"
#include "walls/mesh_surface.hpp"

namespace demix {
namespace {

constexpr double kPi = std::numbers::pi;

// A species whose particles are superquadrics of exponent n, sized by
// volume-equivalent diameter (the default shape is equal half-axes 1).
SpeciesShape sq_shape(double n, Vec3 half_axes = {1, 1, 1}) {
  SpeciesShape s;
  s.kind = SpeciesShape::Kind::Superquadric;
  s.superquadric = make_superquadric(half_axes, n);
  s.sq_mass = superquadric_mass_properties(s.superquadric);
  s.template_diameter = volume_equivalent_diameter(s.sq_mass.volume);
  return s;
}

// Particle species 0 and 1 (spheres or superquadrics), wall species 2.
Simulation make(const PairInput& pi, double dt, Vec3 g, const SpeciesShape& s0, const SpeciesShape& s1,
                double youngs = 5e7) {
  Simulation sim;
  sim.materials().add_species({"a", 2500, youngs, 0.25});
  sim.materials().add_species({"b", 2500, youngs, 0.25});
  sim.materials().add_species({"wall", 0, youngs, 0.25});
  sim.materials().set_default(pi);
  sim.materials().finalize();
  sim.set_time_step(dt);
  sim.set_gravity(g);
  sim.set_species_shape(0, s0);
  sim.set_species_shape(1, s1);
  return sim;
}

PairInput rough() {
  PairInput pi;
  pi.restitution = 0.6;
  pi.friction = 0.4;
  pi.rolling = RollingLaw::Epsd;
  pi.rolling_friction = 0.1;
  return pi;
}

// The state of particle or body k of a run, as users see it.
struct Motion {
  Vec3 x, v, w;
};
Motion motion_of(const Simulation& sim, std::size_t k) {
  if (sim.bodies().size() > 0) return {sim.bodies().x[k], sim.bodies().v[k], sim.bodies().omega[k]};
  return {sim.particles().x[k], sim.particles().v[k], sim.particles().omega[k]};
}

void expect_same_motion(const Simulation& a, const Simulation& b, std::size_t k, double scale_v, double scale_w) {
  const Motion ma = motion_of(a, k), mb = motion_of(b, k);
  EXPECT_LT(norm(ma.x - mb.x), 1e-9 * 1e-3) << k;
  EXPECT_LT(norm(ma.v - mb.v), 1e-9 * scale_v) << k;
  EXPECT_LT(norm(ma.w - mb.w), 1e-9 * scale_w) << k;
}

TEST(SuperquadricSim, EllipsoidOfEqualAxesCollidesAsTheSphere) {
  const double r1 = 1e-3, r2 = 0.7e-3, dt = 2e-7;
  // Superquadric-superquadric; superquadric-sphere with the superquadric as
  // the pair's first particle; and with the sphere first (the narrow phase
  // then takes the pair the other way round and swaps its contact back).
  for (int variant = 0; variant < 3; ++variant) {
    const bool both = variant == 0, sphere_first = variant == 2;
    Simulation spheres = make(rough(), dt, {}, SpeciesShape{}, SpeciesShape{});
    Simulation shapes = make(rough(), dt, {}, sq_shape(2), both ? sq_shape(2) : SpeciesShape{});
    const Vec3 x1{-1.05 * r1, 0, 0}, x2{1.05 * r2, 0.3 * r2, 0.1 * r2};
    const Vec3 v1{0.4, 0.05, 0}, v2{-0.3, 0, 0.02}, w1{0, 0, 80}, w2{30, -20, 0};
    auto add_first = [&] {
      spheres.add_particle(0, r1, x1, v1);
      spheres.particles().omega.back() = w1;
      shapes.add_grain(0, 2 * r1, x1, from_axis_angle({1, 2, 3}, 0.7), v1, w1);
    };
    auto add_second = [&] {
      spheres.add_particle(1, r2, x2, v2);
      spheres.particles().omega.back() = w2;
      shapes.add_grain(1, 2 * r2, x2, from_axis_angle({0, 1, 1}, 2.0), v2, w2);
    };
    if (sphere_first) {
      add_second();
      add_first();
    } else {
      add_first();
      add_second();
    }
    spheres.compute_forces();
    shapes.compute_forces();
    double contacts = 0;
    for (int k = 0; k < 6000; ++k) {
      spheres.step();
      shapes.step();
      contacts += static_cast<double>(spheres.stats().particle_contacts);
      ASSERT_EQ(spheres.stats().particle_contacts, shapes.stats().particle_contacts) << "step " << k;
    }
    ASSERT_GT(contacts, 100) << "they collided";
    if (both) {
      expect_same_motion(spheres, shapes, 0, 0.4, 80);
      expect_same_motion(spheres, shapes, 1, 0.4, 80);
    } else {
      // The superquadric is body 0; the sphere is a particle slot of its own.
      const std::size_t ball_1 = sphere_first ? 1 : 0, ball_2 = sphere_first ? 0 : 1;  // the spheres' slots
      const Motion sq = motion_of(shapes, 0), sp = motion_of(spheres, ball_1);
      EXPECT_LT(norm(sq.v - sp.v), 1e-9 * 0.4) << variant;
      EXPECT_LT(norm(sq.w - sp.w), 1e-9 * 80) << variant;
      const Particles& q = shapes.particles();
      for (std::size_t i = 0; i < q.size(); ++i)
        if (!q.shaped[i]) {
          EXPECT_LT(norm(q.v[i] - spheres.particles().v[ball_2]), 1e-9 * 0.4) << variant;
          EXPECT_LT(norm(q.omega[i] - spheres.particles().omega[ball_2]), 1e-9 * 80) << variant;
        }
    }
  }
}

// A ball dropped spinning onto each kind of wall: the n = 2 superquadric as the sphere.
TEST(SuperquadricSim, EllipsoidOfEqualAxesTouchesEveryWallAsTheSphere) {
  const double r = 1e-3, dt = 2e-7;
  std::vector<std::pair<std::string, Wall>> walls;
  auto wall_of = [](std::vector<Primitive> prims) {
    Wall w;
    w.species = 2;
    w.primitives = std::move(prims);
    return w;
  };
  walls.push_back({"plane", wall_of({make_plane({0, 0, 0}, {0, 0.2, 1})})});
  walls.push_back({"rectangle", wall_of({make_rectangle({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.01, 0.01)})});
  walls.push_back({"disk", wall_of({make_disk({0, 0, 0}, {0, 0, 1}, 0.01)})});
  walls.push_back({"cylinder", wall_of({make_cylinder({0, 0, 0.0015}, {1, 0, 0}, 0.0016, -1, 1, true)})});
  walls.push_back({"box", wall_of(make_box({-0.01, -0.01, 0}, {0.01, 0.01, 0.02}, {"+z"}))});
  walls.push_back({"cone", wall_of({make_cone({0, 0, 0}, {0, 0, 1}, 0, 0.0008, 0.01, 0.0108)})});
  {
    TriangleMesh m;
    m.vertices = {{-0.01, -0.01, 0}, {0.01, -0.01, 0}, {0.01, 0.01, 0}, {-0.01, 0.01, 0}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    Wall w;
    w.species = 2;
    w.mesh = std::make_shared<const MeshSurface>(std::move(m));
    walls.push_back({"mesh", w});
  }
  for (const auto& [name, wall] : walls) {
    Simulation sphere = make(rough(), dt, {0, 0, -9.81}, SpeciesShape{}, SpeciesShape{});
    Simulation shape = make(rough(), dt, {0, 0, -9.81}, sq_shape(2), SpeciesShape{});
    sphere.add_wall(wall);
    shape.add_wall(wall);
    const Vec3 x0{0.0003, 0.0002, 1.08 * r}, v0{0.2, -0.1, -0.3}, w0{20, 50, -10};
    sphere.add_particle(0, r, x0, v0);
    sphere.particles().omega[0] = w0;
    shape.add_grain(0, 2 * r, x0, from_axis_angle({1, -1, 2}, 1.3), v0, w0);
    sphere.compute_forces();
    shape.compute_forces();
    std::size_t touched = 0;
    for (int k = 0; k < 8000; ++k) {
      sphere.step();
      shape.step();
      touched += sphere.stats().wall_contacts;
      ASSERT_EQ(sphere.stats().wall_contacts, shape.stats().wall_contacts) << name << " step " << k;
    }
    ASSERT_GT(touched, 100u) << name;
    const Motion a = motion_of(sphere, 0), b = motion_of(shape, 0);
    EXPECT_LT(norm(a.x - b.x), 1e-12) << name;
    EXPECT_LT(norm(a.v - b.v), 1e-9 * 0.3) << name;
    EXPECT_LT(norm(a.w - b.w), 1e-9 * 50) << name;
    EXPECT_LT(norm(sphere.walls()[0].force - shape.walls()[0].force), 1e-9 * norm(sphere.walls()[0].force) + 1e-15)
        << name;
  }
}

// Two blocky particles thrown at each other in random poses, no gravity;
// stiff enough (E = 5e9 Pa) that the deepest overlap is about 1 % of their size.
Simulation blocks(double n, const PairInput& pi, int seed, int threads = 1) {
  Simulation sim = make(pi, 2e-8, {}, sq_shape(n, {1, 0.8, 0.6}), sq_shape(n), 5e9);
  sim.set_threads(threads);
  Rng rng(static_cast<std::uint64_t>(seed));
  sim.add_grain(0, 2e-3, {-1.1e-3, 0, 0}, random_orientation(rng), {0.5, 0.02, 0}, {0, 40, 10});
  sim.add_grain(1, 1.6e-3, {1.1e-3, 0.2e-3, 0}, random_orientation(rng), {-0.5, 0, 0.01}, {-30, 0, 20});
  sim.compute_forces();
  return sim;
}

// Round-off over a run of kSteps: a machine epsilon per step, relative to the
// size of the angular momenta that cancel in the total.
constexpr int kSteps = 60000;
constexpr double kRoundOff = kSteps * 2.2e-16;
// That size.
double angular_scale(const Simulation& sim) {
  const Bodies& b = sim.bodies();
  double l = 0;
  for (std::size_t k = 0; k < b.size(); ++k) l += norm(cross(b.x[k], b.v[k] * b.mass[k])) + norm(b.angular_momentum(k));
  return l;
}

TEST(SuperquadricSim, ElasticFrictionlessCollisionsKeepEnergyAndMomentum) {
  PairInput pi;
  pi.restitution = 1.0;
  pi.friction = 0.0;
  for (double n : {4.55, 10.05})
    for (int seed = 1; seed <= 4; ++seed) {
      Simulation sim = blocks(n, pi, seed);
      const double e0 = sim.kinetic_energy();
      const Vec3 p0 = sim.momentum(), l0 = sim.angular_momentum();
      std::size_t steps_in_contact = 0;
      for (int k = 0; k < kSteps; ++k) {
        sim.step();
        steps_in_contact += sim.stats().particle_contacts > 0;
      }
      ASSERT_GT(steps_in_contact, 20u) << "n " << n << " seed " << seed << ": they collided";
      ASSERT_EQ(sim.stats().particle_contacts, 0u) << "and parted";
      EXPECT_NEAR(sim.kinetic_energy() / e0, 1, 2e-4) << "n " << n << " seed " << seed;
      EXPECT_LT(norm(sim.momentum() - p0), 1e-13 * norm(p0) + 1e-18) << "n " << n << " seed " << seed;
      EXPECT_LT(norm(sim.angular_momentum() - l0), kRoundOff * angular_scale(sim)) << "n " << n << " seed " << seed;
    }
}

TEST(SuperquadricSim, FrictionalCollisionsKeepMomentumAndAngularMomentum) {
  for (double n : {4.55, 10.05})
    for (int seed = 5; seed <= 8; ++seed) {
      Simulation sim = blocks(n, rough(), seed);
      const Vec3 p0 = sim.momentum(), l0 = sim.angular_momentum();
      const double e0 = sim.kinetic_energy();
      for (int k = 0; k < kSteps; ++k) sim.step();
      EXPECT_LT(sim.kinetic_energy(), e0) << "the collision dissipated";
      EXPECT_LT(norm(sim.momentum() - p0), 1e-13 * norm(p0) + 1e-18) << "n " << n << " seed " << seed;
      EXPECT_LT(norm(sim.angular_momentum() - l0), kRoundOff * angular_scale(sim)) << "n " << n << " seed " << seed;
    }
}

// The largest angle between a support direction and its support point, in
// the x-z cross-section of |x|^n + |y|^n + |z|^n <= 1, and the rotation from
// face down at which it is reached (beyond it the block falls over).
struct Tipping {
  double angle, rotation;
};
Tipping tipping(double n) {
  const double q = n / (n - 1);
  Tipping best{0, 0};
  for (int k = 0; k <= 20000; ++k) {
    const double phi = 0.25 * kPi * k / 20000;
    const double ux = std::sin(phi), uz = -std::cos(phi);
    const double s = std::pow(std::pow(std::fabs(ux), q) + std::pow(std::fabs(uz), q), (q - 1) / q);
    const double xx = std::copysign(std::pow(std::fabs(ux), q - 1), ux) / s;
    const double xz = std::copysign(std::pow(std::fabs(uz), q - 1), uz) / s;
    const double beta = std::acos(std::min(1.0, (xx * ux + xz * uz) / std::hypot(xx, xz)));
    if (beta > best.angle) best = {beta, phi};
  }
  return best;
}

// A block resting face down on a rough floor, gravity then tilted by theta
// about y for 0.08 s: the angle it has turned through (a sphere: the distance
// it rolled, in m).
constexpr double kIncline = 0.08;
double turned_on_incline(double n, double theta) {
  PairInput pi;
  pi.restitution = 0.3;
  pi.friction = 1.2;  // enough not to slide below 50 degrees
  const double d = 4e-3, dt = 2e-6, g = 9.81;
  Simulation sim = make(pi, dt, {0, 0, -g}, n == 2 ? SpeciesShape{} : sq_shape(n), SpeciesShape{});
  Wall floor;
  floor.species = 2;
  floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  sim.add_wall(floor);
  if (n == 2) {
    sim.add_particle(0, 0.5 * d, {0, 0, 0.5 * d});
  } else {
    const double a = d / sq_shape(n).template_diameter;  // the half-axis of a unit template scaled to d
    sim.add_grain(0, d, {0, 0, 0.999 * a}, {});
  }
  sim.compute_forces();
  for (int k = 0; k < 20000; ++k) sim.step();  // settle
  const Vec3 x0 = motion_of(sim, 0).x;
  sim.set_gravity({g * std::sin(theta), 0, -g * std::cos(theta)});
  // 0.08 s: several tipping times of a 4 mm block (sqrt(a / g) ~ 0.015 s).
  for (int k = 0; k < 40000; ++k) sim.step();
  if (n == 2) return norm(sim.particles().x[0] - x0);
  const Quaternion q = sim.bodies().q[0];
  return 2 * std::acos(std::min(1.0, std::fabs(q.w)));
}

TEST(SuperquadricSim, BlockOnARoughInclineTipsAtTheAngleItsGeometryGives) {
  const double deg = kPi / 180;
  EXPECT_NEAR(tipping(4.55).angle / deg, 22.0, 0.05);
  EXPECT_NEAR(tipping(10.05).angle / deg, 32.8, 0.05);
  for (double n : {4.55, 10.05}) {
    const Tipping t = tipping(n);
    EXPECT_LT(turned_on_incline(n, t.angle - 2 * deg), t.rotation) << "n " << n << ": below the tipping angle it rocks onto its edge and stays";
    EXPECT_GT(turned_on_incline(n, t.angle + 2 * deg), 0.5 * kPi / 2) << "n " << n << ": above it the block tips over";
  }
  // A sphere rolls without slipping at any angle: a = 5/7 g sin(theta).
  const double theta = 3 * deg, rolled = turned_on_incline(2, theta);
  EXPECT_NEAR(rolled, 0.5 * 5.0 / 7.0 * 9.81 * std::sin(theta) * kIncline * kIncline, 0.03 * rolled);
}

TEST(SuperquadricSim, SameBitsForAnyThreadCountAndAfterACheckpoint) {
  auto bed = [](int threads) {
    PairInput pi = rough();
    Simulation sim = make(pi, 2e-6, {0, 0, -9.81}, sq_shape(4.55), SpeciesShape{});
    sim.set_threads(threads);
    Wall box;
    box.name = "box";
    box.species = 2;
    box.primitives = make_box({0, 0, 0}, {0.05, 0.05, 0.2}, {"+z"});
    sim.add_wall(box);
    Rng rng(3);
    // A loose lattice of 3.2 mm (the blocks' corners reach 1.5 mm), thrown about.
    for (int k = 0; k < 1100; ++k) {
      const Vec3 x{2e-3 + 3.2e-3 * (k % 15), 2e-3 + 3.2e-3 * ((k / 15) % 15), 2e-3 + 3.2e-3 * (k / 225)};
      const Vec3 v{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5};
      sim.add_grain(k % 3 == 0 ? 1 : 0, 2.6e-3, x, random_orientation(rng), v * 2.0);
    }
    sim.compute_forces();
    return sim;
  };
  Simulation one = bed(1), two = bed(2), resumed = bed(1);
  for (int k = 0; k < 300; ++k) {
    one.step();
    two.step();
    resumed.step();
  }
  BinaryWriter w;
  resumed.save_state(w);
  Simulation loaded = bed(1);
  BinaryReader r(w.bytes().data(), w.bytes().size());
  loaded.load_state(r);
  for (int k = 0; k < 300; ++k) {
    one.step();
    two.step();
    loaded.step();
  }
  ASSERT_GT(one.shape_pair_tally().contacts, 100u);
  const Particles &a = one.particles(), &b = two.particles(), &c = loaded.particles();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a.x[i], &b.x[i], sizeof(Vec3)), 0) << i;
    EXPECT_EQ(std::memcmp(&a.x[i], &c.x[i], sizeof(Vec3)), 0) << i;
    EXPECT_EQ(std::memcmp(&a.omega[i], &c.omega[i], sizeof(Vec3)), 0) << i;
  }
}

}  // namespace
}  // namespace demix
