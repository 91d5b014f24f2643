// Superquadrics against wall primitives and triangles
// (shape/superquadric_wall.hpp, shape/superquadric_primitive.hpp): the sphere
// limit against walls/wall.hpp's touch() and an exact closest point on a
// triangle, blocky particles against brute-force searches (the deepest point
// over a dense, refined grid of surface points for flat and concave walls,
// the smallest gauge over dense samples of edges and rims, a 1D dual search
// for a pillar), and bounded iteration counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/rng.hpp"
#include "shape/superquadric_primitive.hpp"
#include "superquadric_brute.hpp"

namespace demix {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<std::pair<const char*, Primitive>> primitives() {
  return {{"plane", make_plane({0.1, 0, 0.2}, {0.1, -0.2, 1})},
          {"box face", make_box({-1, -1, -1}, {1, 1, 1}, {})[0]},
          {"rectangle", make_rectangle({0, 0, 0}, {0.2, 0.1, 1}, {1, 0, 0}, 1.0, 0.7)},
          {"disk", make_disk({0, 0.1, 0}, {0, 0.3, 1}, 0.8)},
          {"cylinder inside", make_cylinder({0, 0, 0}, {0, 0.1, 1}, 3, -2, 2, true)},
          {"cylinder outside", make_cylinder({0, 0, 0}, {0.1, 0, 1}, 0.5, -2, 2, false)},
          {"cone", make_cone({0, 0, 0}, {0, 0, 1}, 0, 1, 2, 3)}};
}

// n = 2, a = b = c = r, at random orientations: touch()'s sphere contact.
TEST(SuperquadricWall, SphereLimitGivesTouch) {
  Rng rng(1);
  for (const auto& [name, prim] : primitives()) {
    int touching = 0;
    for (int k = 0; k < 3000; ++k) {
      const double r = rng.uniform(0.1, 0.5);
      const Superquadric s = make_superquadric({r, r, r}, 2);
      Vec3 x{rng.uniform(-3.5, 3.5), rng.uniform(-3.5, 3.5), rng.uniform(-2, 3)};
      if (prim.kind == PrimitiveKind::Plane || prim.kind == PrimitiveKind::Rectangle || prim.kind == PrimitiveKind::Disk)
        x.z = rng.uniform(-0.6, 0.6);
      if (prim.kind == PrimitiveKind::BoxFace) x.x = rng.uniform(-1.4, -0.5);
      if (prim.kind == PrimitiveKind::Cylinder && !prim.inside) {
        const double rho = rng.uniform(0.5, 1.1), phi = rng.uniform(-kPi, kPi);
        x = Vec3{rho * std::cos(phi), rho * std::sin(phi), rng.uniform(-1.5, 1.5)};
      }
      const auto a = touch(prim, x, r);
      const SurfaceContact b = superquadric_touch(prim, place(s, x, random_orientation(rng)));
      ASSERT_EQ(a.has_value(), b.touching) << name << " " << k;
      if (!a) continue;
      ++touching;
      EXPECT_NEAR(b.overlap, a->overlap, 1e-9 * a->overlap + 1e-14 * r) << name;
      EXPECT_LT(norm(b.normal - a->normal), 1e-9) << name;
      EXPECT_LT(norm(b.point - a->point), 1e-9 * r) << name;
      EXPECT_LT(norm(b.particle_point - (x - a->normal * r)), 1e-9 * r) << name;
    }
    EXPECT_GT(touching, 100) << name;
  }
}

// The closest point of a triangle to x (Ericson, Real-Time Collision
// Detection, sec. 5.1.5, written out by region), with its feature.
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, int& feature) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return feature = 4, a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return feature = 5, b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return feature = 1, a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return feature = 6, c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return feature = 3, a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return feature = 2, b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double den = 1 / (va + vb + vc);
  return feature = 0, a + ab * (vb * den) + ac * (vc * den);
}

TEST(SuperquadricWall, SphereLimitOnATriangle) {
  Rng rng(2);
  const Vec3 a{0, 0, 0}, b{1.5, 0.2, 0.1}, c{0.3, 1.2, -0.2};
  int counts[7] = {};
  for (int k = 0; k < 6000; ++k) {
    const double r = rng.uniform(0.1, 0.6);
    const Vec3 x{rng.uniform(-0.8, 2.2), rng.uniform(-0.8, 2), rng.uniform(-0.7, 0.7)};
    int feature;
    const Vec3 cp = closest_on_triangle(x, a, b, c, feature);
    const double dist = norm(x - cp);
    const SurfaceContact s =
        superquadric_triangle_contact(place(make_superquadric({r, r, r}, 2), x, random_orientation(rng)), a, b, c);
    ASSERT_EQ(s.touching, dist < r) << k;
    if (!s.touching) continue;
    ++counts[feature];
    EXPECT_EQ(s.feature, feature) << k;
    EXPECT_NEAR(s.overlap, r - dist, 1e-9 * (r - dist) + 1e-14 * r);
    EXPECT_LT(norm(s.normal - (x - cp) / dist), 1e-9);
    EXPECT_LT(norm(s.point - cp), 1e-9 * r);
  }
  for (int f = 0; f < 7; ++f) EXPECT_GT(counts[f], 20) << f;
}

PlacedSuperquadric world_particle(const Superquadric& s, const Vec3& centre, const Quaternion& q) { return place(s, centre, q); }

// The largest of f over the placed particle's surface (brute force).
template <class F>
double surface_max_world(const PlacedSuperquadric& p, F&& f) {
  return testing::surface_maximum(*p.shape, [&](const Vec3& x) { return f(p.centre + p.rotation * x); });
}

// The smallest gauge along a segment or a circle: dense samples, then golden refinement.
template <class Curve>
double curve_min_gauge(const PlacedSuperquadric& p, Curve&& curve, double t0, double t1) {
  const int m = 2000;
  double best = 1e300, bt = t0;
  for (int i = 0; i <= m; ++i) {
    const double t = t0 + (t1 - t0) * i / m;
    const double g = p.gauge_value(curve(t));
    if (g < best) best = g, bt = t;
  }
  const double h = (t1 - t0) / m;
  double arg;
  return -testing::golden_max([&](double t) { return -p.gauge_value(curve(t)); }, std::max(t0, bt - h), std::min(t1, bt + h), arg);
}

// Blocky particles against each wall kind: the overlap is the deepest
// surface point's depth for flat and concave walls; for edges, rims and the
// pillar the growth scale sigma is checked through delta = (1/sigma - 1) nu.(y - c).
TEST(SuperquadricWall, BlockyParticlesMatchBruteForce) {
  Rng rng(3);
  for (const double n : {4.55, 10.05}) {
    const Superquadric s = make_superquadric({0.3, 0.25, 0.2}, n);
    for (int k = 0; k < 12; ++k) {
      const Quaternion q = random_orientation(rng);
      // Plane: depth = max over the surface of -(x - P).N.
      {
        const Vec3 P{0.1, 0, 0.2}, N = normalized(Vec3{0.1, -0.2, 1});
        const PlacedSuperquadric p = world_particle(s, P + N * rng.uniform(0, 0.25) + Vec3{0.3, -0.2, 0}, q);
        const SurfaceContact c = superquadric_plane_contact(p, P, N);
        const double depth = surface_max_world(p, [&](const Vec3& x) { return -dot(x - P, N); });
        ASSERT_EQ(c.touching, depth > 0);
        if (c.touching) {
          EXPECT_NEAR(c.overlap, depth, 1e-9);
          EXPECT_NEAR(p.gauge_value(c.particle_point), 1, 1e-12);
          EXPECT_NEAR(dot(c.point - P, N), 0, 1e-14);
        }
      }
      // Inside a cylinder: depth = max over the surface of rho(x) - R (four
      // poses per round: concave walls can have several deepest corners).
      for (int extra = 0; extra < 4; ++extra) {
        const Quaternion q = random_orientation(rng);
        const Vec3 axis = normalized(Vec3{0, 0.1, 1});
        const double R = 3;
        const Vec3 e = any_perpendicular(axis);
        const PlacedSuperquadric p = world_particle(s, e * (R - support(s, transpose_times(to_matrix(q), e)) + rng.uniform(-0.01, 0.02)) + axis * 0.4, q);
        const SurfaceContact c = superquadric_cylinder_contact(p, {0, 0, 0}, axis, R, -2, 2, true);
        const double depth = surface_max_world(p, [&](const Vec3& x) { return norm(x - axis * dot(x, axis)) - R; });
        ASSERT_EQ(c.touching, depth > 0);
        if (c.touching) {
          EXPECT_NEAR(c.overlap, depth, 1e-9);
        }
      }
      // Inside a cone: depth = max over the surface of the distance beyond the generator.
      for (int extra = 0; extra < 4; ++extra) {
        const Quaternion q = random_orientation(rng);
        const Primitive cone = make_cone({0, 0, 0}, {0, 0, 1}, 0, 1, 2, 3);
        const Vec3 e = normalized(Vec3{1, 0.3, 0});
        const double sc = 1.0, rho_wall = 1 + sc;  // the generator's radius at s = 1
        // The wall's outward normal there, and the particle placed to reach about 1 % of its size into the wall.
        const Vec3 out_normal = normalized(e * (2 / std::sqrt(8.0)) - Vec3{0, 0, 2 / std::sqrt(8.0)});
        const double reach = support(s, transpose_times(to_matrix(q), out_normal));
        const PlacedSuperquadric p = world_particle(s, Vec3{0, 0, sc} + e * rho_wall - out_normal * (reach - rng.uniform(-0.01, 0.02)), q);
        const SurfaceContact c = superquadric_touch(cone, p);
        // Distance beyond the generator line in the meridional plane: its
        // normal (ns, nr) in (s, rho), nr < 0 towards the axis.
        const double ds = 2, dr = 2, l = std::hypot(ds, dr);
        const double ns = dr / l, nr = -ds / l;
        const double depth2 = surface_max_world(p, [&](const Vec3& x) {
          return -((x.z - 0) * ns + (std::hypot(x.x, x.y) - 1) * nr);
        });
        ASSERT_EQ(c.touching, depth2 > 0);
        if (c.touching) {
          EXPECT_NEAR(c.overlap, depth2, 1e-9);
        }
      }
      // Rectangle edge: the smallest gauge over the boundary.
      {
        const Primitive rect = make_rectangle({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 1.0, 0.7);
        const PlacedSuperquadric p = world_particle(s, {1.0 + rng.uniform(0, 0.2), rng.uniform(-0.5, 0.5), rng.uniform(-0.2, 0.2)}, q);
        const SurfaceContact c = superquadric_touch(rect, p);
        double sigma = 1e300;
        const Vec3 corner[4] = {{-1, -0.7, 0}, {1, -0.7, 0}, {1, 0.7, 0}, {-1, 0.7, 0}};
        for (int e = 0; e < 4; ++e)
          sigma = std::min(sigma, curve_min_gauge(p, [&](double t) { return corner[e] + (corner[(e + 1) % 4] - corner[e]) * t; }, 0, 1));
        // Inside the face the plane solution applies instead; check only edge contacts here.
        if (c.touching && c.feature == 1) {
          const Vec3 nu = -c.normal;
          EXPECT_NEAR(c.overlap, (1 / sigma - 1) * dot(nu, c.point - p.centre), 1e-8);
          EXPECT_NEAR(p.gauge_value(c.point), sigma, 1e-11);
          EXPECT_NEAR(p.gauge_value(c.particle_point), 1, 1e-11);
        } else if (!c.touching) {
          // No face contact either: the plane solution is outside or sigma >= 1.
          EXPECT_TRUE(sigma >= 1 || std::fabs(p.centre.x) <= 1);
        }
      }
      // Disk rim: the smallest gauge over the rim circle.
      {
        const PlacedSuperquadric p = world_particle(s, {0.8 + rng.uniform(0, 0.2), 0.1, rng.uniform(-0.2, 0.2)}, q);
        const SurfaceContact c = superquadric_disk_contact(p, {0, 0, 0}, {0, 0, 1}, 0.8);
        const double sigma = curve_min_gauge(p, [&](double t) { return Vec3{0.8 * std::cos(t), 0.8 * std::sin(t), 0}; }, -kPi, kPi);
        if (c.touching && c.feature == 1) {
          EXPECT_NEAR(p.gauge_value(c.point), sigma, 1e-11);
          EXPECT_NEAR(c.overlap, (1 / sigma - 1) * dot(-c.normal, c.point - p.centre), 1e-8);
        }
      }
      // Outside a pillar: sigma* = max over normals n perpendicular to the axis of
      // n.(c - axis point) / (h(-n) + R), a 1D dual search.
      {
        const Vec3 axis{0, 0, 1};
        const double R = 0.5;
        const PlacedSuperquadric p = world_particle(s, {R + rng.uniform(0.05, 0.35), 0.1, 0.3}, q);
        const SurfaceContact c = superquadric_cylinder_contact(p, {0, 0, 0}, axis, R, -2, 2, false);
        const Vec3 cp{0, 0, p.centre.z};
        double arg;
        const double sigma = testing::golden_max([&](double t) {
          const Vec3 nn{std::cos(t), std::sin(t), 0};
          return dot(nn, p.centre - cp) / (p.support_about_centre(-nn) + R);
        }, -kPi / 2, kPi / 2, arg);
        const Vec3 nn{std::cos(arg), std::sin(arg), 0};
        ASSERT_EQ(c.touching, sigma < 1);
        if (c.touching) {
          EXPECT_LT(norm(c.normal - nn), 1e-7);
          EXPECT_NEAR(c.overlap, p.support_about_centre(-nn) + R - dot(nn, p.centre - cp), 1e-9);
        }
      }
    }
  }
}

// Blocky particles reaching a triangle past its edges and corners: the
// smallest gauge over the three edges (dense samples, then golden
// refinement) decides whether they touch and gives the contact point's
// gauge. The edges' searches stop early where a bound proves they stay
// above the best found or above 1 (min_on_segment); poses are drawn so that
// the smallest gauge falls on both sides of 1 and often on a second or third
// edge, so that a wrong bound loses contacts or picks the wrong edge.
TEST(SuperquadricWall, BlockyParticlesPastATrianglesEdgesMatchBruteForce) {
  Rng rng(11);
  const Vec3 a{0, 0, 0}, b{1.2, 0, 0}, c{0.3, 1.0, 0};
  const Vec3 v[3] = {a, b, c};
  int touching = 0, apart = 0, later_edge = 0;
  for (const double n : {2.5, 4.55, 10.05}) {
    const Superquadric s = make_superquadric({0.3, 0.25, 0.2}, n);
    for (int k = 0; k < 400; ++k) {
      const Quaternion q = random_orientation(rng);
      // A centre anywhere near the triangle: over its face (face contacts,
      // skipped below, or apart at the plane) or beyond an edge or a corner.
      const Vec3 x{rng.uniform(-0.5, 1.7), rng.uniform(-0.5, 1.4), rng.uniform(-0.25, 0.25)};
      const PlacedSuperquadric p = place(s, x, q);
      const SurfaceContact got = superquadric_triangle_contact(p, a, b, c);
      double sigma = 1e300;
      int best_edge = -1;
      for (int e = 0; e < 3; ++e) {
        const double g = curve_min_gauge(p, [&](double t) { return v[e] + (v[(e + 1) % 3] - v[e]) * t; }, 0, 1);
        if (g < sigma) sigma = g, best_edge = e;
      }
      if (got.touching && got.feature == 0) continue;  // the face's plane solution
      if (std::fabs(sigma - 1) < 1e-7) continue;       // too near to call
      ASSERT_EQ(got.touching, sigma < 1) << "n " << n << " pose " << k << " sigma " << sigma;
      if (!got.touching) {
        ++apart;
        continue;
      }
      ++touching;
      later_edge += best_edge > 0;
      EXPECT_NEAR(p.gauge_value(got.point), sigma, 1e-11) << "n " << n << " pose " << k;
      EXPECT_NEAR(p.gauge_value(got.particle_point), 1, 1e-11);
    }
  }
  EXPECT_GT(touching, 200);
  EXPECT_GT(apart, 200);
  EXPECT_GT(later_edge, 100);
}

// Two poses (found by a search over random ones) where the deepest corner
// into a concave wall is reached only from the start turned one way, and
// only from the start turned the other way.
TEST(SuperquadricWall, ConcaveWallCornersFromBothTurnedStarts) {
  const Superquadric s = make_superquadric({0.3, 0.25, 0.2}, 4.55);
  const Vec3 axis = normalized(Vec3{0, 0.1, 1});
  const double R = 3;
  const Vec3 e = any_perpendicular(axis);
  const struct {
    Quaternion q;
    double offset;
  } poses[] = {{{-0.44159595536176949, 0.011178753651680383, 0.89371848766206563, -0.078328235560055429}, 0.0079035134778690872},
               {{0.65988506641594302, 0.66957682975973198, -0.30162609405628932, 0.15887185891302472}, 0.018613759336008937}};
  for (const auto& pose : poses) {
    const PlacedSuperquadric p =
        place(s, e * (R - support(s, transpose_times(to_matrix(pose.q), e)) + pose.offset) + axis * 0.4, pose.q);
    const SurfaceContact c = superquadric_cylinder_contact(p, {0, 0, 0}, axis, R, -2, 2, true);
    const double depth = surface_max_world(p, [&](const Vec3& x) { return norm(x - axis * dot(x, axis)) - R; });
    ASSERT_TRUE(c.touching);
    EXPECT_NEAR(c.overlap, depth, 1e-9);
  }
}

// Iterations stay bounded over random poses against every primitive.
TEST(SuperquadricWall, IterationCountsAreBounded) {
  Rng rng(4);
  for (const double n : {2.0, 4.55, 10.05}) {
    const Superquadric s = make_superquadric({0.3, 0.2, 0.25}, n);
    for (const auto& [name, prim] : primitives()) {
      int max_iterations = 0;
      long sum = 0;
      for (int k = 0; k < 3000; ++k) {
        Vec3 x{rng.uniform(-3.2, 3.2), rng.uniform(-3.2, 3.2), rng.uniform(-2, 3)};
        if (prim.kind == PrimitiveKind::Plane || prim.kind == PrimitiveKind::Rectangle || prim.kind == PrimitiveKind::Disk)
          x.z = rng.uniform(-0.4, 0.4);
        // Inside the concave walls, near them (centres inside, as in a run).
        const double phi = rng.uniform(-kPi, kPi), reach = s.bounding_radius;
        if (prim.kind == PrimitiveKind::Cylinder && prim.inside) {
          const double rho = prim.radius - rng.uniform(0, 1.5 * reach);
          x = Vec3{rho * std::cos(phi), rho * std::sin(phi), rng.uniform(-1.5, 1.5)};
        }
        if (prim.kind == PrimitiveKind::Cone) {
          const double z = rng.uniform(0.2, 1.8), rho = 1 + z - rng.uniform(0, 1.5 * reach);
          x = Vec3{rho * std::cos(phi), rho * std::sin(phi), z};
        }
        const SurfaceContact c = superquadric_touch(prim, place(s, x, random_orientation(rng)));
        max_iterations = std::max(max_iterations, int(c.counts.iterations));
        sum += c.counts.iterations;
        EXPECT_TRUE(c.counts.converged) << name;
      }
      // Measured maxima (seed 4, 3000 poses): a rectangle's four edges 34,
      // a rim 11, the pillar 10, planes and box faces 0 (closed form); the
      // concave walls 123 over three starts (a cap of 100 each, reached only
      // by a crawling ascent at overlaps of most of the particle's size),
      // means 22 there and below 4 elsewhere.
      const bool concave = prim.kind == PrimitiveKind::Cone || (prim.kind == PrimitiveKind::Cylinder && prim.inside);
      EXPECT_LE(max_iterations, concave ? 300 : 40) << name << " " << n;
      EXPECT_LT(sum / 3000.0, concave ? 40 : 5) << name << " " << n;
    }
  }
}


// The edge searches that reached the iteration cap on study 002's quick
// shape drum before rtsafe's bisections (superquadric_wall.cpp, SafeNewton):
// n = 4.55 grains of 2 mm half-axes against an edge of the drum's mantle and
// edges of its end cap (y = 15 mm), the poses as the run had them in the
// mesh's frame. Each is the first edge of a triangle whose third corner lies
// beyond the edge, away from the grain, in the wall's plane, so that the
// edge is searched. Newton kept in its bracket alone took the cap's 60
// iterations on each without converging; with the bisections 7 or 8.
TEST(SuperquadricWall, DrumEdgesThatReachedTheCapConverge) {
  struct Case {
    double n;
    Vec3 centre;
    double rotation[9];
    Vec3 y0, y1;
  };
  const Case cases[] = {
      {4.55, {0.004050856904793851, 0.0031339296816382508, -0.04779903767781726}, {-0.8574979654078331, 0.5100775294208376, -0.06721720985998807, -0.511021232666509, -0.8595604975874727, -0.003612582342159774, -0.059619955429611085, 0.03125163943078425, 0.9977318256663257}, {0.003270156461507156, 0.015, -0.04989294616193018}, {0.0065263096110026, 0.0, -0.04957224306869052}},
      {4.55, {0.004051113290500029, 0.0031336975772521193, -0.04779887754753173}, {-0.8574668772971962, 0.5101341371531166, -0.06718419791321023, -0.5110665245801544, -0.8595328191861642, -0.0037868450520540855, -0.05967882197026493, 0.03108850033261646, 0.9977334029465538}, {0.003270156461507156, 0.015, -0.04989294616193018}, {0.0065263096110026, 0.0, -0.04957224306869052}},
      {4.55, {0.03789687060834593, 0.012915299473940711, -0.01434261854822019}, {0.6792322689385116, -0.053783528379516235, -0.7319500371662612, -0.10508702902453679, -0.9941619885642854, -0.02446746461533663, -0.7263609579013991, 0.09353754630604952, -0.6809188543928024}, {0.03156433764983686, 0.015, -0.010714648843438718}, {0.04734650647475529, 0.015, -0.01607197326515808}},
      {4.55, {0.027845372755968014, 0.012904902275913238, 0.010676149273283543}, {-0.7565604588190169, -0.6464783531830631, 0.09839721041408384, -0.01432650197719759, -0.13404947655062235, -0.9908710759617526, 0.653766795954533, -0.7510635636896646, 0.09215476007849532}, {0.030795984417042892, 0.015, 0.012756114412169662}, {0.014947879025544807, 0.015, 0.007371478170316687}},
      {4.55, {0.027845372755968014, 0.012904902275913238, 0.010676149273283543}, {-0.7565604588190169, -0.6464783531830631, 0.09839721041408384, -0.01432650197719759, -0.13404947655062235, -0.9908710759617526, 0.653766795954533, -0.7510635636896646, 0.09215476007849532}, {0.014947879025544807, 0.015, 0.007371478170316687}, {0.030795984417042892, 0.015, 0.012756114412169662}}};
  for (const Case& k : cases) {
    const Superquadric s = make_superquadric({0.001999999997821247, 0.001999999997821247, 0.001999999997821247}, k.n);
    PlacedSuperquadric p{&s, k.centre, Mat3::identity()};
    for (int r = 0; r < 9; ++r) p.rotation(r / 3, r % 3) = k.rotation[r];
    // The wall's plane: the end cap's (normal y) or, for the mantle's edge
    // along y, the plane through it facing the drum's axis.
    const Vec3 edge = k.y1 - k.y0, mid = (k.y0 + k.y1) * 0.5;
    const Vec3 normal = std::fabs(edge.y) > 0.5 * norm(edge) ? normalized(Vec3{mid.x, 0, mid.z}) : Vec3{0, 1, 0};
    Vec3 away = normalized(cross(edge, normal));
    if (dot(away, k.centre - mid) > 0) away = -away;
    const SurfaceContact c = superquadric_triangle_contact(p, k.y0, k.y1, mid + away * 0.01);
    EXPECT_TRUE(c.counts.converged) << "edge from " << k.y0.x << " " << k.y0.y << " " << k.y0.z;
    EXPECT_LE(c.counts.iterations, 30);  // its edges together; measured 4 or 5 (7 or 8 before the tangents' bound)
    // The edge's full search, which the bound now ends early: the one that
    // reached the cap of 60 before the bisections.
    NarrowPhaseCounts full;
    superquadric_segment_minimum(p, k.y0, k.y1, full);
    EXPECT_TRUE(full.converged);
    EXPECT_GE(full.iterations, 5);  // the search ran its course (measured 7 or 8)
    EXPECT_LE(full.iterations, 30);
  }
}

}  // namespace
}  // namespace demix
