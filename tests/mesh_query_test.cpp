// A mesh's queries against brute force over all its triangles: the bins, the
// bins' clearance (a query far from every triangle stops at once) and the
// bounding-sphere skip must never lose a triangle within reach. On the meshed
// drum of study 002 with lifters: a long thin shell, two flat caps and four
// small prisms, with points inside, near the walls and outside.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "devices/devices.hpp"
#include "sim/mesh_candidates.hpp"
#include "walls/mesh_surface.hpp"

namespace demix {
namespace {

// Distance from p to triangle abc, by the plane and the three edges (not the
// Voronoi-region code the mesh uses).
double distance_to_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = normalized(cross(b - a, c - a));
  const Vec3 q = p - n * dot(p - a, n);  // p in the plane
  const bool inside =
      dot(cross(b - a, q - a), n) >= 0 && dot(cross(c - b, q - b), n) >= 0 && dot(cross(a - c, q - c), n) >= 0;
  if (inside) return std::fabs(dot(p - a, n));
  auto to_segment = [&](const Vec3& u, const Vec3& v) {
    const double t = std::clamp(dot(p - u, v - u) / norm2(v - u), 0.0, 1.0);
    return norm(p - (u + (v - u) * t));
  };
  return std::min({to_segment(a, b), to_segment(b, c), to_segment(c, a)});
}

// The drum of the drum benchmark (bench/drum): a shell, two caps, four lifters.
devices::Drum benchmark_drum() {
  devices::Drum drum;
  drum.radius = 0.075;
  drum.length = 0.06;
  drum.lifters = 4;
  drum.lifter_height = 0.006;
  drum.lifter_width = 0.006;
  return drum;
}

TEST(MeshSurface, NearTrianglesAreEveryTriangleWithinReachOnADrum) {
  const devices::Drum drum = benchmark_drum();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::size_t found_total = 0, empty = 0;
  for (const devices::DeviceWall& w : devices::walls(drum)) {
    const MeshSurface mesh(w.mesh);
    const auto& v = w.mesh.vertices;
    for (int k = 0; k < 3000; ++k) {
      // Half the points anywhere in and around the drum, half within a few
      // millimetres of the shell's radius.
      const double phi = 2 * M_PI * u(rng);
      const double rho = k % 2 ? (drum.radius + 0.005) * std::sqrt(u(rng)) : drum.radius + 0.008 * (u(rng) - 0.8);
      const Vec3 x{rho * std::cos(phi), (drum.length + 0.01) * (u(rng) - 0.5), rho * std::sin(phi)};
      for (double r : {0.0005, 0.002, 0.008}) {
        std::vector<std::int32_t> brute;
        for (std::size_t t = 0; t < w.mesh.triangles.size(); ++t) {
          const auto& tri = w.mesh.triangles[t];
          // Clear of the threshold by far more than rounding, so both sides agree.
          const double d = distance_to_triangle(x, v[tri[0]], v[tri[1]], v[tri[2]]);
          if (std::fabs(d - r) < 1e-12) continue;
          if (d < r) brute.push_back(static_cast<std::int32_t>(t));
        }
        std::vector<std::int32_t> near;
        mesh.near_triangles(x, r, near);
        std::erase_if(near, [&](std::int32_t t) {
          const auto& tri = w.mesh.triangles[static_cast<std::size_t>(t)];
          return std::fabs(distance_to_triangle(x, v[tri[0]], v[tri[1]], v[tri[2]]) - r) < 1e-12;
        });
        ASSERT_EQ(near, brute) << w.name << " at (" << x.x << ", " << x.y << ", " << x.z << "), r " << r;
        EXPECT_EQ(mesh.near(x, r), !brute.empty()) << w.name;
        found_total += brute.size();
        empty += brute.empty();
      }
    }
  }
  // Both kinds of query were asked: many with triangles, many without.
  EXPECT_GT(found_total, 5000u);
  EXPECT_GT(empty, 10000u);
}

// The step loop's blocks (closest points of many spheres' triangles on SIMD
// lanes) give each sphere the contacts of its own contacts_among, to the bit:
// spheres near the shell, the caps' rims and the lifters, each testing the
// triangles near_triangles finds for a reach larger than its radius, as the
// candidate lists do.
TEST(MeshSurface, BlocksOfSpheresGetTheContactsOfEachOnItsOwn) {
  const devices::Drum drum = benchmark_drum();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::size_t contacts = 0, edges_or_vertices = 0;
  for (const devices::DeviceWall& w : devices::walls(drum)) {
    const MeshSurface mesh(w.mesh);
    for (std::size_t spheres : {1, 7, 32}) {
      for (int round = 0; round < 60; ++round) {
        std::vector<Vec3> x(spheres);
        std::vector<double> r(spheres);
        std::vector<std::int32_t> tris, start{0};
        for (std::size_t s = 0; s < spheres; ++s) {
          const double phi = 2 * M_PI * u(rng);
          const double rho = drum.radius + 0.006 * (u(rng) - 0.9);
          x[s] = {rho * std::cos(phi), (drum.length + 0.004) * (u(rng) - 0.5), rho * std::sin(phi)};
          r[s] = 0.001 + 0.003 * u(rng);
          mesh.near_triangles(x[s], r[s] + 0.001, tris);
          start.push_back(static_cast<std::int32_t>(tris.size()));
        }
        constexpr int K = 4;
        std::vector<MeshContact> block(spheres * K);
        std::vector<int> count(spheres);
        mesh.contacts_among_block(x.data(), r.data(), spheres, tris.data(), start.data(), block.data(), K,
                                  count.data());
        for (std::size_t s = 0; s < spheres; ++s) {
          MeshContact own[K];
          const int n = mesh.contacts_among(x[s], r[s], tris.data() + start[s],
                                            static_cast<std::size_t>(start[s + 1] - start[s]), own, K);
          ASSERT_EQ(count[s], n) << w.name << " sphere " << s;
          for (int c = 0; c < n; ++c) {
            const MeshContact& b = block[s * K + static_cast<std::size_t>(c)];
            EXPECT_EQ(std::memcmp(&b.normal, &own[c].normal, sizeof(Vec3)), 0) << w.name;
            EXPECT_EQ(std::memcmp(&b.point, &own[c].point, sizeof(Vec3)), 0) << w.name;
            EXPECT_EQ(std::memcmp(&b.overlap, &own[c].overlap, sizeof(double)), 0) << w.name;
            EXPECT_EQ(b.triangle, own[c].triangle) << w.name;
            const double to_face =
                std::fabs(dot(own[c].normal, mesh.normal(static_cast<std::size_t>(own[c].triangle))));
            edges_or_vertices += to_face < 1 - 1e-9;
          }
          contacts += static_cast<std::size_t>(n);
        }
      }
    }
  }
  EXPECT_GT(contacts, 2000u) << "the spheres should touch the walls";
  EXPECT_GT(edges_or_vertices, 100u) << "edge and vertex contacts should be exercised";
}

// A list build from the triangles (sim/mesh_candidates.hpp) gives what each
// particle's own query gives: the same particles, ascending, the same
// triangles, ascending, on one thread or two; on the drum's walls turned and
// moved away from their own frame, with particles of two sizes all through
// the drum and just outside it.
TEST(MeshCandidates, TheListsAreThoseOfEachParticlesOwnQuery) {
  const devices::Drum drum = benchmark_drum();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  Particles p;
  const Vec3 shift{0.01, -0.002, 0.003};
  for (int k = 0; k < 6000; ++k) {
    const double phi = 2 * M_PI * u(rng);
    const double rho = k % 3 ? drum.radius * std::sqrt(u(rng)) : drum.radius + 0.006 * (u(rng) - 0.7);
    const Vec3 x{rho * std::cos(phi), (drum.length + 0.006) * (u(rng) - 0.5), rho * std::sin(phi)};
    p.add(k + 1, 0, k % 2 ? 0.001 : 0.0015, 2500, x + shift);
  }
  const double margin = 0.0004;
  std::size_t listed = 0;
  for (const devices::DeviceWall& dw : devices::walls(drum)) {
    Wall wall;
    wall.name = dw.name;
    wall.mesh = std::make_shared<const MeshSurface>(dw.mesh);
    wall.motion.axis = {0, 1, 0};
    Pose pose;
    pose.angle = 0.7;
    pose.displacement = shift;
    wall.set_pose(pose);
    std::vector<std::int32_t> want_list, want_counts, want_tris;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::size_t found = wall.mesh->near_triangles(wall.to_local(p.x[i]), p.radius[i] + margin, want_tris);
      if (found == 0) continue;
      want_list.push_back(static_cast<std::int32_t>(i));
      want_counts.push_back(static_cast<std::int32_t>(found));
    }
    for (int threads : {1, 2}) {
      MeshCandidates search;
      std::vector<std::int32_t> list, counts, tris;
      search.find(wall, p, margin, threads, list, counts, tris);
      EXPECT_EQ(list, want_list) << dw.name << ", threads " << threads;
      EXPECT_EQ(counts, want_counts) << dw.name << ", threads " << threads;
      EXPECT_EQ(tris, want_tris) << dw.name << ", threads " << threads;
    }
    listed += want_list.size();
  }
  EXPECT_GT(listed, 1500u);  // the walls have candidates to find
}

}  // namespace
}  // namespace demix
