// Results do not depend on the thread count: the same forces, positions and
// wall loads to the last bit for 1, 2 and 3 threads.
#include <gtest/gtest.h>

#include <cstring>

#include "fill/insertion.hpp"
#include "sim/simulation.hpp"
#include "walls/mesh_surface.hpp"

namespace demix {
namespace {

// A mesh floor of 4 x 4 cells over the box's floor, 1 mm above it: mesh walls
// take the serial path after the other walls, and the second half-kick then
// runs apart from the wall loop (wall_forces.cpp).
Wall mesh_floor() {
  TriangleMesh m;
  const int n = 4;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.push_back({0.05 * i / n, 0.05 * j / n, 0.001});
  auto id = [&](int i, int j) { return std::int32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  Wall w;
  w.name = "mesh floor";
  w.mesh = std::make_shared<const MeshSurface>(std::move(m));
  return w;
}

Simulation falling_bed(int threads, bool with_mesh = false) {
  Simulation sim;
  sim.materials().add_species({"glass", 2500, 1e7, 0.25});
  PairInput pi;
  pi.rolling = RollingLaw::Epsd;
  pi.rolling_friction = 0.05;
  sim.materials().set_default(pi);
  sim.materials().finalize();
  sim.set_time_step(1e-5);
  sim.set_threads(threads);
  Wall box;
  box.name = "box";
  box.primitives = make_box({0, 0, 0}, {0.05, 0.05, 0.2}, {"+z"});
  sim.add_wall(box);
  Wall drum;  // a moving wall, checked against every particle
  drum.name = "ring";
  drum.primitives.push_back(make_cylinder({0.025, 0.025, 0}, {0, 0, 1}, 0.024, 0, 0.2, true));
  drum.motion.type = MotionType::Rotation;
  drum.motion.pivot = {0.025, 0.025, 0};
  drum.motion.omega = 3;
  sim.add_wall(drum);
  if (with_mesh) sim.add_wall(mesh_floor());
  InsertSpec spec;
  spec.region.kind = Region::Kind::Box;
  spec.region.lo = {0, 0, 0};
  spec.region.hi = {0.05, 0.05, 0.1};
  spec.components = {{0, SizeDistribution::single(0.002), 0.5}, {0, SizeDistribution::single(0.003), 0.5}};
  spec.amount = 5000;
  spec.velocity = {0.3, -0.2, -1.5};  // thrown at the floor: a dense, sheared pile within a few ms
  Rng rng(11);
  insert(sim, spec, rng);
  sim.compute_forces();
  return sim;
}

void expect_same_results(bool with_mesh) {
  Simulation one = falling_bed(1, with_mesh);
  Simulation two = falling_bed(2, with_mesh);
  Simulation three = falling_bed(3, with_mesh);
  for (int k = 0; k < 1500; ++k) {
    one.step();
    two.step();
    three.step();
  }
  ASSERT_GT(one.stats().particle_contacts, 1000u) << "the bed should have settled into contact";
  ASSERT_GT(one.stats().wall_contacts, 100u) << "the bed should lie on its floor";
  if (with_mesh)  // the wall's load is the reaction: downward
    ASSERT_LT(one.walls().back().force.z, 0.0) << "the bed should press on the mesh floor";
  const Particles& a = one.particles();
  for (const Simulation* s : {&two, &three}) {
    const Particles& b = s->particles();
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), a.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(std::memcmp(a.v.data(), b.v.data(), a.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(std::memcmp(a.omega.data(), b.omega.data(), a.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(std::memcmp(a.force.data(), b.force.data(), a.size() * sizeof(Vec3)), 0);
    for (std::size_t w = 0; w < one.walls().size(); ++w) {
      EXPECT_EQ(one.walls()[w].force, s->walls()[w].force);
      EXPECT_EQ(one.walls()[w].torque, s->walls()[w].torque);
      EXPECT_EQ(one.walls()[w].triangle_force, s->walls()[w].triangle_force);
    }
    EXPECT_EQ(one.stats().particle_contacts, s->stats().particle_contacts);
    EXPECT_EQ(one.stats().wall_contacts, s->stats().wall_contacts);
  }
}

TEST(Threads, SameResultsToTheLastBitForAnyThreadCount) { expect_same_results(false); }

TEST(Threads, SameResultsWithAMeshWall) { expect_same_results(true); }

}  // namespace
}  // namespace demix
