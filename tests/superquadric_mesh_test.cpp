// A superquadric against many triangles of a mesh at once
// (superquadric_mesh_contacts, shape/superquadric_wall.hpp): a flat region
// tessellated into many triangles is the analytic plane's one contact
// wherever the particle lies on it, and its other triangles' edges are not
// searched; a concave corner of two planes is two contacts, each plane's.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/mat3.hpp"
#include "core/quaternion.hpp"
#include "core/rng.hpp"
#include "shape/superquadric_wall.hpp"

namespace demix {
namespace {

// The square [-h, h]^2 of the plane z = 0, cut into cells x cells squares
// of two triangles each (counter-clockwise seen from +z), then turned by
// `turn` about the origin.
std::vector<std::array<Vec3, 3>> tessellated_square(double h, int cells, const Mat3& turn, double shift_x = 0) {
  std::vector<std::array<Vec3, 3>> out;
  const double step = 2 * h / cells;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j) {
      // Each grid line's coordinate from its index, so that neighbours share their vertices to the bit.
      const double x0 = shift_x - h + i * step, y0 = -h + j * step, x1 = shift_x - h + (i + 1) * step,
                   y1 = -h + (j + 1) * step;
      const Vec3 a = turn * Vec3{x0, y0, 0}, b = turn * Vec3{x1, y0, 0}, c = turn * Vec3{x1, y1, 0},
                 d = turn * Vec3{x0, y1, 0};
      out.push_back({a, b, c});
      out.push_back({a, c, d});
    }
  return out;
}

struct Resolved {
  std::vector<MeshHit> hits;
  int iterations = 0;  // the edges' Newton steps over all triangles
};

// The triangle across each edge (tri[k][e], tri[k][e + 1]): the one with
// the same two vertices, -1 where none (as MeshSurface's neighbours).
std::vector<std::array<int, 3>> adjacency(const std::vector<std::array<Vec3, 3>>& tris) {
  std::vector<std::array<int, 3>> adj(tris.size(), {-1, -1, -1});
  for (std::size_t k = 0; k < tris.size(); ++k)
    for (int e = 0; e < 3; ++e) {
      const Vec3 &p = tris[k][e], &q = tris[k][(e + 1) % 3];
      for (std::size_t j = 0; j < tris.size() && adj[k][e] < 0; ++j)
        for (int f = 0; f < 3 && j != k; ++f)
          if ((tris[j][f] == p && tris[j][(f + 1) % 3] == q) || (tris[j][f] == q && tris[j][(f + 1) % 3] == p))
            adj[k][e] = static_cast<int>(j);
    }
  return adj;
}

Resolved resolve(const PlacedSuperquadric& s, const std::vector<std::array<Vec3, 3>>& tris) {
  Resolved r;
  r.hits.resize(4);
  std::vector<NarrowPhaseCounts> counts(tris.size());
  const std::vector<std::array<int, 3>> adj = adjacency(tris);
  r.hits.resize(static_cast<std::size_t>(superquadric_mesh_contacts(
      s, tris.data(), adj.data(), static_cast<int>(tris.size()), r.hits.data(), 4, counts.data())));
  for (const NarrowPhaseCounts& c : counts) r.iterations += c.iterations;
  return r;
}

// A random particle overlapping the plane with normal `up` through the
// origin by up to 10 % of its reach, its centre over the square's middle.
PlacedSuperquadric on_plane(const Superquadric& shape, Rng& rng, const Mat3& turn) {
  PlacedSuperquadric s = place(shape, {0, 0, 0}, random_orientation(rng));
  const Vec3 up = turn * Vec3{0, 0, 1};
  const double reach = s.support_about_centre(-up);
  s.centre = turn * Vec3{rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), 0} + up * (reach * rng.uniform(0.9, 0.9999));
  return s;
}

TEST(SuperquadricMesh, FlatTessellationIsThePlanesOneContact) {
  Rng rng(5);
  for (const double n : {2.0, 4.55, 10.05}) {
    for (int k = 0; k < 400; ++k) {
      const Superquadric shape =
          make_superquadric({rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0)}, n);
      // Cells of 0.4 to 1 (smaller and larger than the particle), the plane z = 0.
      const auto tris = tessellated_square(4.0, 8 + static_cast<int>(rng.uniform(0, 12)), Mat3::identity());
      const PlacedSuperquadric s = on_plane(shape, rng, Mat3::identity());
      const SurfaceContact plane = superquadric_plane_contact(s, {0, 0, 0}, {0, 0, 1});
      ASSERT_TRUE(plane.touching);
      const Resolved r = resolve(s, tris);
      ASSERT_EQ(r.hits.size(), 1u) << n << " " << k;
      const SurfaceContact& c = r.hits[0].contact;
      // The same support along -z: the plane's numbers to the bit.
      EXPECT_EQ(std::memcmp(&c.normal, &plane.normal, sizeof(Vec3)), 0) << n << " " << k;
      EXPECT_EQ(c.overlap, plane.overlap) << n << " " << k;
      EXPECT_EQ(std::memcmp(&c.particle_point, &plane.particle_point, sizeof(Vec3)), 0) << n << " " << k;
      EXPECT_EQ(r.iterations, 0) << n << " " << k;  // no edge searched
    }
  }
}

// The same square turned about a random axis: its triangles' normals and
// planes agree only to round-off, and it is still one contact, the plane's;
// also with its vertices rounded to floats, as a binary STL stores them.
TEST(SuperquadricMesh, TurnedFlatTessellationIsStillOneContact) {
  Rng rng(6);
  for (const double n : {4.55, 10.05}) {
    for (int k = 0; k < 300; ++k) {
      const Mat3 turn = to_matrix(random_orientation(rng));
      auto tris = tessellated_square(4.0, 12, turn);
      if (k % 2)
        for (auto& t : tris)
          for (Vec3& v : t) v = {double(float(v.x)), double(float(v.y)), double(float(v.z))};
      const Superquadric shape =
          make_superquadric({rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0)}, n);
      const PlacedSuperquadric s = on_plane(shape, rng, turn);  // s points at shape
      const Vec3 up = turn * Vec3{0, 0, 1};
      const SurfaceContact plane = superquadric_plane_contact(s, {0, 0, 0}, up);
      const Resolved r = resolve(s, tris);
      ASSERT_EQ(r.hits.size(), 1u) << n << " " << k;
      const SurfaceContact& c = r.hits[0].contact;
      const double tol = k % 2 ? 1e-6 : 1e-12;  // the floats move the triangles' plane by about 1e-7
      EXPECT_LT(norm(c.normal - plane.normal), tol) << n << " " << k;
      EXPECT_NEAR(c.overlap, plane.overlap, tol) << n << " " << k;
      EXPECT_EQ(r.iterations, 0) << n << " " << k;
    }
  }
}

// A concave right-angled corner, the floor z = 0 and the wall x = 0 (both
// tessellated, crossing): a particle pressed into both has two contacts,
// each the plane's own.
TEST(SuperquadricMesh, ConcaveCornerIsOneContactPerPlane) {
  Rng rng(7);
  const Mat3 wall = Mat3::from_columns({0, 1, 0}, {0, 0, 1}, {1, 0, 0});  // z -> x: the plane x = 0, normal +x
  std::vector<std::array<Vec3, 3>> tris = tessellated_square(4.0, 10, Mat3::identity());
  for (auto& t : tessellated_square(4.0, 10, wall)) tris.push_back(t);
  const Superquadric shape = make_superquadric({0.6, 0.5, 0.4}, 4.55);
  for (int k = 0; k < 300; ++k) {
    PlacedSuperquadric s = place(shape, {0, 0, 0}, random_orientation(rng));
    const double down = s.support_about_centre({0, 0, -1}), back = s.support_about_centre({-1, 0, 0});
    s.centre = {back * rng.uniform(0.9, 0.999), rng.uniform(-1, 1), down * rng.uniform(0.9, 0.999)};
    const SurfaceContact floor = superquadric_plane_contact(s, {0, 0, 0}, {0, 0, 1});
    const SurfaceContact side = superquadric_plane_contact(s, {0, 0, 0}, {1, 0, 0});
    const Resolved r = resolve(s, tris);
    ASSERT_EQ(r.hits.size(), 2u) << k;
    for (const MeshHit& h : r.hits) {
      const SurfaceContact& want = h.contact.normal.z > 0.5 ? floor : side;
      EXPECT_LT(norm(h.contact.normal - want.normal), 1e-12) << k;
      EXPECT_NEAR(h.contact.overlap, want.overlap, 1e-12) << k;
    }
  }
}

// Two coplanar sheets with a slit between them, z = 0 for x <= 0 and for
// x >= 0.3 (not joined by any edge): a blocky particle whose face contact
// is on the first sheet and which reaches over the slit keeps the second
// sheet's rim contact, the one that sheet alone gives, when its direction
// is its own (more than about 18 degrees from the plane's).
TEST(SuperquadricMesh, CoplanarSheetAcrossASlitKeepsItsRimContact) {
  Rng rng(8);
  std::vector<std::array<Vec3, 3>> left = tessellated_square(2.0, 8, Mat3::identity(), -2.0);
  const std::vector<std::array<Vec3, 3>> right = tessellated_square(2.0, 8, Mat3::identity(), 2.3);
  std::vector<std::array<Vec3, 3>> both = left;
  both.insert(both.end(), right.begin(), right.end());
  const Superquadric shape = make_superquadric({0.5, 0.5, 0.5}, 10.05);
  int kept = 0;
  for (int k = 0; k < 3000; ++k) {
    PlacedSuperquadric s = place(shape, {0, 0, 0}, random_orientation(rng));
    const double down = s.support_about_centre({0, 0, -1});
    s.centre = {rng.uniform(-0.3, 0.6), rng.uniform(-1, 1), down * rng.uniform(0.85, 0.999)};
    const Resolved all = resolve(s, both), alone = resolve(s, right);
    const Resolved on_left = resolve(s, left);
    if (on_left.hits.empty() || on_left.hits[0].contact.feature != 0 || alone.hits.empty()) continue;
    const SurfaceContact& rim = alone.hits[0].contact;
    if (rim.feature == 0 || dot(rim.normal, {0, 0, 1}) >= 0.95) continue;  // a face, or the plane's direction
    bool found = false;
    for (const MeshHit& h : all.hits)
      found = found || (h.contact.overlap == rim.overlap && h.contact.normal == rim.normal);
    EXPECT_TRUE(found) << k;
    ++kept;
  }
  // Measured (seed 8): rim contacts of their own direction in about 1 % of the poses.
  EXPECT_GT(kept, 10);
  RecordProperty("rim_contacts", kept);
}

}  // namespace
}  // namespace demix
