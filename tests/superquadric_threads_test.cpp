// Superquadrics on several threads give the same bits as on one
// (sim/shape_pair_forces.hpp, sim/shape_wall_forces.hpp): the pairs are
// evaluated in chunks taken by whichever thread is free and each thread adds
// its own particles' results in pair order; the wall contacts of all walls
// are found in chunks and added afterwards in the order one thread adds them.
// A bed of blocky grains and spheres thrown into a bin whose floor is a
// tessellated mesh and whose sides are an analytic box, so that a grain near
// a side is a candidate of both walls (its forces must come in wall order),
// and every wall's force, torque and per-triangle load is a sum over many
// particles (which must come in candidate order).
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "core/quaternion.hpp"
#include "shape/mass_properties.hpp"
#include "test_support.hpp"
#include "walls/mesh_surface.hpp"

namespace demix {
namespace {

SpeciesShape blocky(double n) {
  SpeciesShape s;
  s.kind = SpeciesShape::Kind::Superquadric;
  s.superquadric = make_superquadric({1, 0.8, 0.7}, n);
  s.sq_mass = superquadric_mass_properties(s.superquadric);
  s.template_diameter = volume_equivalent_diameter(s.sq_mass.volume);
  return s;
}

// A floor of 2 x cells x cells triangles over [0, side]^2 at z = 0.
std::shared_ptr<const MeshSurface> floor_mesh(double side, int cells) {
  TriangleMesh m;
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) m.vertices.push_back({side * i / cells, side * j / cells, 0});
  auto at = [&](int i, int j) { return j * (cells + 1) + i; };
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return std::make_shared<const MeshSurface>(std::move(m));
}

Simulation bin(int threads) {
  constexpr double kSide = 0.03;
  Simulation sim;
  sim.materials().add_species({"block", 2500, 5e7, 0.25});
  sim.materials().add_species({"sphere", 2500, 5e7, 0.25});
  sim.materials().add_species({"wall", 0, 5e7, 0.25});
  PairInput pi;
  pi.restitution = 0.5;
  pi.friction = 0.5;
  pi.rolling = RollingLaw::Epsd;
  pi.rolling_friction = 0.1;
  sim.materials().set_default(pi);
  sim.materials().finalize();
  sim.set_time_step(2e-6);
  sim.set_gravity({0, 0, -9.81});
  sim.set_species_shape(0, blocky(4.55));
  sim.set_species_shape(1, SpeciesShape{});
  sim.set_threads(threads);
  Wall floor;
  floor.name = "floor";
  floor.species = 2;
  floor.mesh = floor_mesh(kSide, 12);
  sim.add_wall(floor);
  Wall sides;
  sides.name = "sides";
  sides.species = 2;
  sides.primitives = make_box({0, 0, -0.01}, {kSide, kSide, 0.1}, {"+z", "-z"});
  sim.add_wall(sides);
  Rng rng(11);
  // Layers of 9 x 9 a little apart, thrown about: within the 10 ms of the run
  // they reach the floor and the sides.
  for (int k = 0; k < 405; ++k) {
    const Vec3 x{1.7e-3 + 3.3e-3 * (k % 9), 1.7e-3 + 3.3e-3 * ((k / 9) % 9), 1.6e-3 + 3.3e-3 * (k / 81)};
    const Vec3 v{rng.uniform() - 0.5, rng.uniform() - 0.5, -rng.uniform()};
    if (k % 4 == 3)
      sim.add_particle(1, 1.2e-3, x, v);
    else
      sim.add_grain(0, 2.4e-3, x, random_orientation(rng), v);
  }
  sim.compute_forces();
  return sim;
}

TEST(SuperquadricThreads, SameBitsOnOneTwoAndThreeThreadsWithMeshAndPrimitiveWalls) {
  Simulation one = bin(1), two = bin(2), three = bin(3);
  std::size_t wall_contacts = 0, shape_pairs = 0, fewest_candidates = ~std::size_t{0}, unequal_wall_sums = 0;
  constexpr int kSteps = 5000;
  // A wall's sums never feed back into the motion of these fixed walls: they
  // are compared at every step.
  auto same = [](const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; };
  for (int k = 0; k < kSteps; ++k) {
    one.step();
    two.step();
    three.step();
    wall_contacts += one.stats().wall_contacts;
    shape_pairs = std::max(shape_pairs, one.shape_pair_count());
    fewest_candidates = std::min(fewest_candidates, one.shape_wall_candidates());
    for (std::size_t w = 0; w < one.walls().size(); ++w) {
      const Wall &wa = one.walls()[w], &wb = two.walls()[w], &wc = three.walls()[w];
      unequal_wall_sums += !same(wa.force, wb.force) || !same(wa.force, wc.force) || !same(wa.torque, wb.torque) ||
                           !same(wa.torque, wc.torque) || wa.triangle_force != wb.triangle_force ||
                           wa.triangle_force != wc.triangle_force;
    }
  }
  EXPECT_EQ(unequal_wall_sums, 0u);
  // The run must have reached both walls, with enough candidates in every
  // step for the threaded wall loop (kThreadedShapeWallsFrom), many shape
  // pairs, and more of them than the threaded pair path's least (256), over
  // more particles than its apply's (kThreadedSweepFrom).
  ASSERT_GT(wall_contacts, 20000u);
  ASSERT_GE(fewest_candidates, 32u);
  ASSERT_GT(one.shape_pair_tally().contacts, 20000u);
  ASSERT_GT(shape_pairs, 256u);
  ASSERT_GT(one.particles().size(), 256u);
  const Particles &a = one.particles(), &b = two.particles(), &c = three.particles();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a.x[i], &b.x[i], sizeof(Vec3)), 0) << i;
    EXPECT_EQ(std::memcmp(&a.x[i], &c.x[i], sizeof(Vec3)), 0) << i;
    EXPECT_EQ(std::memcmp(&a.omega[i], &b.omega[i], sizeof(Vec3)), 0) << i;
    EXPECT_EQ(std::memcmp(&a.omega[i], &c.omega[i], sizeof(Vec3)), 0) << i;
  }
  for (std::size_t w = 0; w < one.walls().size(); ++w) {
    const Wall &wa = one.walls()[w], &wb = two.walls()[w], &wc = three.walls()[w];
    EXPECT_GT(norm(wa.force), 0) << wa.name;
    EXPECT_EQ(std::memcmp(&wa.force, &wb.force, sizeof(Vec3)), 0) << wa.name;
    EXPECT_EQ(std::memcmp(&wa.force, &wc.force, sizeof(Vec3)), 0) << wa.name;
    EXPECT_EQ(std::memcmp(&wa.torque, &wb.torque, sizeof(Vec3)), 0) << wa.name;
    EXPECT_EQ(std::memcmp(&wa.torque, &wc.torque, sizeof(Vec3)), 0) << wa.name;
    ASSERT_EQ(wa.triangle_force.size(), wb.triangle_force.size());
    for (std::size_t t = 0; t < wa.triangle_force.size(); ++t) {
      EXPECT_EQ(wa.triangle_force[t], wb.triangle_force[t]) << wa.name << " triangle " << t;
      EXPECT_EQ(wa.triangle_force[t], wc.triangle_force[t]) << wa.name << " triangle " << t;
    }
  }
}

}  // namespace
}  // namespace demix
