// Triangle-mesh walls against analytic walls: a sphere must feel the same
// force from a tessellated plane as from the analytic plane, wherever it sits
// (face, edge, vertex) and as it slides and rolls across triangle boundaries.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "test_support.hpp"
#include "walls/mesh_surface.hpp"

namespace demix {
namespace {

// The square [-h, h]^2 at z = 0, n x n cells, each split into two triangles
// along alternating diagonals (so edges run in three directions).
TriangleMesh square_mesh(double h, int n) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.push_back({-h + 2 * h * i / n, -h + 2 * h * j / n, 0});
  auto id = [&](int i, int j) { return std::int32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if ((i + j) % 2) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      } else {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      }
    }
  return m;
}

const Species kSteel{"steel", 7800, 2e9, 0.3};

Simulation sim_with_floor(bool meshed, int n, const PairInput& pi, double dt) {
  Simulation sim = testing::make_sim(kSteel, kSteel, pi, dt, {0, 0, -9.81});
  Wall floor;
  floor.name = "floor";
  floor.species = 1;
  if (meshed) {
    floor.mesh = std::make_shared<const MeshSurface>(square_mesh(0.05, n));
  } else {
    floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  }
  sim.add_wall(floor);
  return sim;
}

TEST(MeshSurface, OneContactWhereverTheSphereSits) {
  const MeshSurface s(square_mesh(0.05, 10));  // cells of 10 mm
  MeshContact out[4];
  const double r = 0.004, z = 0.0039;
  // Face interior, on an edge, on a diagonal edge, on a vertex shared by 6 triangles.
  for (Vec3 x : {Vec3{0.0031, 0.0042, z}, Vec3{0.005, 0.0071, z}, Vec3{0.0025, 0.0025, z}, Vec3{0.01, 0.0, z},
                 Vec3{0.0, 0.0, z}}) {
    const int n = s.contacts(x, r, out, 4);
    ASSERT_EQ(n, 1) << "at " << x.x << ", " << x.y;
    EXPECT_NEAR(out[0].overlap, r - z, 1e-15);
    EXPECT_NEAR(out[0].normal.z, 1.0, 1e-12);
  }
}

TEST(MeshSurface, ConcaveCornerGivesOneContactPerFaceAndConvexEdgeOne) {
  // An L-shaped surface: floor z = 0 (x > 0) and wall x = 0 (z > 0).
  TriangleMesh m;
  m.vertices = {{0, -1, 0}, {1, -1, 0}, {1, 1, 0}, {0, 1, 0}, {0, -1, 1}, {0, 1, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 5}, {0, 5, 4}};
  const MeshSurface s(m);
  MeshContact out[4];
  EXPECT_EQ(s.contacts({0.009, 0.3, 0.009}, 0.01, out, 4), 2);  // in the corner: floor and wall
  // A convex edge: the ridge of two faces meeting at 90 degrees, sphere above the ridge.
  TriangleMesh roof;
  roof.vertices = {{-1, -1, -1}, {0, -1, 0}, {0, 1, 0}, {-1, 1, -1}, {1, -1, -1}, {1, 1, -1}};
  roof.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};
  const MeshSurface ridge(roof);
  const int n = ridge.contacts({0, 0.2, 0.009}, 0.01, out, 4);
  ASSERT_EQ(n, 1);
  EXPECT_NEAR(out[0].overlap, 0.001, 1e-12);
  EXPECT_NEAR(out[0].normal.z, 1.0, 1e-12);
}

// plane_reaches is a necessary condition of within (the candidate lists'
// cheap rejection, sim/mesh_candidates.cpp): over random triangles, from
// well shaped ones to slivers whose normal cannot be trusted, and points
// near them, within never holds where plane_reaches does not, and
// plane_reaches rejects points off the plane.
TEST(MeshSurface, PlaneTestNeverRejectsWhatWithinAccepts) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  TriangleMesh m;
  for (int k = 0; k < 200; ++k) {
    const Vec3 a{u(rng), u(rng), u(rng)}, e1{u(rng), u(rng), u(rng)};
    // Every fourth a sliver: its third corner nearly on the first edge.
    const double thin = k % 4 == 0 ? std::pow(10.0, -2 - 12 * (u(rng) + 1) / 2) : 1.0;
    const Vec3 e2 = e1 * (0.5 + 0.4 * u(rng)) + Vec3{u(rng), u(rng), u(rng)} * thin;
    const auto base = static_cast<std::int32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {a, a + e1, a + e2});
    m.triangles.push_back({base, base + 1, base + 2});
  }
  const MeshSurface s(m);
  int within = 0, rejected = 0;
  for (std::int32_t t = 0; t < 200; ++t)
    for (int k = 0; k < 500; ++k) {
      const auto& tri = m.triangles[static_cast<std::size_t>(t)];
      const Vec3 on = m.vertices[tri[0]] * 0.3 + m.vertices[tri[1]] * 0.3 + m.vertices[tri[2]] * 0.4;
      const Vec3 x = on + Vec3{u(rng), u(rng), u(rng)} * 0.3;
      const double r = 0.15 * (u(rng) + 1.001);
      const bool in = s.within(t, x, r), plane = s.plane_reaches(t, x, r);
      within += in;
      rejected += !plane;
      EXPECT_TRUE(plane || !in) << "triangle " << t << " point " << k;
    }
  EXPECT_GT(within, 10000);
  EXPECT_GT(rejected, 10000);
}

// A sphere settling on the floor comes to the same overlap on the meshed as
// on the analytic plane, for a fine and a coarse mesh, on a face, an edge and
// a vertex.
TEST(MeshWall, RestingSphereHasTheAnalyticOverlap) {
  PairInput pi;
  pi.restitution = 0.3;
  pi.friction = 0.5;
  const double r = 0.002, dt = 2e-7;
  auto settle = [&](bool meshed, int n, Vec3 xy) {
    Simulation sim = sim_with_floor(meshed, n, pi, dt);
    sim.add_particle(0, r, {xy.x, xy.y, r * 1.0001});
    sim.compute_forces();
    for (int k = 0; k < 40000; ++k) sim.step();
    return r - sim.particles().x[0].z;
  };
  const double analytic = settle(false, 0, {});
  // Hertz: m g = 4/3 E* sqrt(R) d^1.5.
  const Species& s = kSteel;
  const double m = s.density * 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
  const double e_star = effective_youngs(s, s);
  EXPECT_NEAR(analytic / std::pow(3 * m * 9.81 / (4 * e_star * std::sqrt(r)), 2.0 / 3.0), 1.0, 1e-3);
  for (int n : {4, 25})
    for (Vec3 xy : {Vec3{0.0031, 0.0017, 0}, Vec3{0.0, 0.0013, 0}, Vec3{0.0, 0.0, 0}}) {
      const double d = settle(true, n, xy);
      EXPECT_NEAR(d / analytic, 1.0, 1e-9) << "mesh " << n << " at " << xy.x << ", " << xy.y;
    }
}

// A sphere launched sliding across the tessellation turns to rolling; the
// normal force stays m g within 1e-6 (no spikes at edges or vertices) and the
// trajectory equals the analytic plane's, so the tangential history carried
// over every triangle boundary.
TEST(MeshWall, SlidingAndRollingAcrossTrianglesIsSmooth) {
  PairInput pi;
  pi.restitution = 0.3;
  pi.friction = 0.9;  // sliding turns to rolling after about 14 ms (2 v0 / (7 mu g))
  const double r = 0.002, dt = 2e-7;
  auto run = [&](bool meshed, int n, double& worst_force_error) {
    Simulation sim = sim_with_floor(meshed, n, pi, dt);
    sim.add_particle(0, r, {-0.03, -0.011, r - 1.3e-7}, {0.4, 0.15, 0});
    sim.compute_forces();
    // Let the normal oscillation from the initial placement die out (4 ms), then record.
    for (int k = 0; k < 20000; ++k) sim.step();
    const double mg = sim.particles().mass[0] * 9.81;
    worst_force_error = 0;
    for (int k = 0; k < 100000; ++k) {
      sim.step();
      worst_force_error = std::max(worst_force_error, std::fabs(-sim.walls()[0].force.z - mg) / mg);
    }
    return sim.particles().x[0];
  };
  double e_analytic, e_fine, e_coarse;
  const Vec3 a = run(false, 0, e_analytic);
  const Vec3 fine = run(true, 40, e_fine);
  const Vec3 coarse = run(true, 8, e_coarse);
  // It must have crossed the coarse mesh's grid line x = -0.025 (and the fine
  // mesh's many edges) well before the end.
  EXPECT_GT(a.x, -0.025 + 0.002) << "the sphere should have crossed triangle edges";
  for (const Vec3& b : {fine, coarse}) {
    EXPECT_NEAR(b.x, a.x, 1e-9);
    EXPECT_NEAR(b.y, a.y, 1e-9);
    EXPECT_NEAR(b.z, a.z, 1e-12);
  }
  EXPECT_LT(e_fine, 1e-6);
  EXPECT_LT(e_coarse, 1e-6);
  EXPECT_NEAR(e_fine, e_analytic, 1e-9);
}

// A closed box made of 12 triangles and the analytic box: a sphere thrown
// into a corner region rebounds alike.
TEST(MeshWall, SphereInMeshedBoxReboundsAsInAnalyticBox) {
  TriangleMesh box;
  const double L = 0.02;
  box.vertices = {{0, 0, 0}, {L, 0, 0}, {L, L, 0}, {0, L, 0}, {0, 0, L}, {L, 0, L}, {L, L, L}, {0, L, L}};
  box.triangles = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                   {2, 3, 7}, {2, 7, 6}, {1, 2, 6}, {1, 6, 5}, {0, 4, 7}, {0, 7, 3}};
  PairInput pi;
  pi.restitution = 0.7;
  pi.friction = 0.2;
  auto run = [&](bool meshed) {
    Simulation sim = testing::make_sim(kSteel, kSteel, pi, 2e-7, {0, 0, -9.81});
    Wall w;
    w.species = 1;
    if (meshed) {
      w.mesh = std::make_shared<const MeshSurface>(box);
    } else {
      w.primitives = make_box({0, 0, 0}, {L, L, L}, {});
    }
    sim.add_wall(w);
    sim.add_particle(0, 0.002, {0.01, 0.01, 0.01}, {0.7, -0.5, -0.9});
    sim.compute_forces();
    for (int k = 0; k < 200000; ++k) sim.step();
    return std::pair{sim.particles().x[0], sim.particles().v[0]};
  };
  const auto [xa, va] = run(false);
  const auto [xm, vm] = run(true);
  EXPECT_LT(norm(xa - xm), 1e-9);
  EXPECT_LT(norm(va - vm), 1e-6 * norm(va) + 1e-9);
}

// A mesh wall's contacts use per-candidate triangle lists built with the
// neighbour list; a state saved and loaded mid-run rebuilds them, and the
// loaded run continues to the last bit as the one never stopped.
TEST(MeshWall, SavedAndLoadedStateContinuesBitForBit) {
  PairInput pi;
  pi.restitution = 0.5;
  pi.friction = 0.4;
  auto make = [&] {
    Simulation sim = sim_with_floor(true, 12, pi, 2e-6);
    sim.set_skin(0.0008);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        sim.add_particle(0, 0.002, {-0.02 + 0.0071 * i, -0.02 + 0.0069 * j, 0.0019999 + 1e-8 * (i + j)},
                         {0.05 * (i - 2.5), 0.03 * (j - 2.5), 0.0});  // sliding across triangles
    sim.compute_forces();
    return sim;
  };
  Simulation a = make();
  for (int k = 0; k < 3000; ++k) a.step();
  BinaryWriter w;
  a.save_state(w);
  Simulation b = make();
  BinaryReader r(w.bytes().data(), w.bytes().size());
  b.load_state(r);
  for (int k = 0; k < 3000; ++k) {
    a.step();
    b.step();
  }
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    EXPECT_EQ(a.particles().x[i].x, b.particles().x[i].x) << i;
    EXPECT_EQ(a.particles().x[i].z, b.particles().x[i].z) << i;
    EXPECT_EQ(a.particles().v[i].y, b.particles().v[i].y) << i;
  }
  EXPECT_GT(a.stats().wall_contacts, 20u);  // the spheres rest on the mesh
}

}  // namespace
}  // namespace demix
