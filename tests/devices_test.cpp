// Built-in devices (devices/devices.hpp): every mesh is free of degenerate
// triangles, its normals point into the particle region, and each enclosure's
// walls leave no gap except the openings it lists. The checks are shown to
// fail on meshes with a gap, a flipped triangle or a displaced wall.
//
// Checks, per enclosure, on the union of its walls (vertices merged):
//  - edges: an edge used by two triangles is run in opposite directions by
//    them (consistent orientation); no edge has three or more triangles; an
//    edge used by one triangle only (a boundary edge) lies on the rim of a
//    listed opening (its ends and midpoint within 1e-9 m of a rim side);
//  - facing: every triangle faces the enclosure's interior point (normal
//    towards it; away from it for a solid). This can hold for every triangle
//    only because each interior point lies in its enclosure's kernel (on the
//    particle side of every wall's plane): the enclosures are convex, except
//    the wedge hopper with its throat, whose kernel holds the mid-plane
//    points above the outlet;
//  - rays: from the interior point, thousands of rays each meet a wall or
//    leave through a listed opening, and the wall met first faces back
//    towards the point. Together with the edge check this is the orientation
//    proof for non-convex unions too: consistency carries the orientation of
//    a triangle a ray met to its whole connected component.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "devices/devices.hpp"
#include "devices/mesh_builder.hpp"
#include "io/stl.hpp"

namespace demix::devices {
namespace {

constexpr double kTol = 1e-9;

// ----------------------------------------------------------------- checks

// Triangles that are not proper: index out of range, repeated vertex, area
// below 1e-12 m^2, or a shape so thin (area / longest edge^2 < 1e-3) that its
// normal is unreliable.
int degenerate_triangles(const TriangleMesh& m) {
  int bad = 0;
  const auto nv = static_cast<std::int32_t>(m.vertices.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    bool ok = true;
    for (int k = 0; k < 3; ++k) ok = ok && tri[k] >= 0 && tri[k] < nv;
    ok = ok && tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2];
    if (ok) {
      const Vec3 a = m.vertices[tri[0]], b = m.vertices[tri[1]], c = m.vertices[tri[2]];
      const double longest = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
      const double area = triangle_area(m, t);
      ok = area > 1e-12 && area / longest > 1e-3;
    }
    if (!ok) ++bad;
  }
  return bad;
}

TriangleMesh union_of(const Device& d, const Enclosure& e) {
  MeshBuilder b(kTol);
  for (const auto& name : e.walls) {
    const DeviceWall* w = d.wall(name);
    EXPECT_NE(w, nullptr) << "enclosure " << e.name << " names a missing wall " << name;
    if (w) b.add(w->mesh);
  }
  return b.take();
}

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double s = std::clamp(dot(p - a, ab) / norm2(ab), 0.0, 1.0);
  return norm(p - (a + ab * s));
}

bool on_rim(const Vec3& p, const std::vector<Vec3>& rim) {
  for (std::size_t i = 0; i < rim.size(); ++i)
    if (segment_distance(p, rim[i], rim[(i + 1) % rim.size()]) < kTol) return true;
  return false;
}

struct EdgeReport {
  int inconsistent = 0;   // two triangles run the edge the same way
  int non_manifold = 0;   // three or more triangles
  int stray_boundary = 0; // boundary edge off every listed opening's rim
  int boundary = 0;
};

EdgeReport check_edges(const TriangleMesh& m, const std::vector<Opening>& openings) {
  struct Use {
    int count = 0, direction = 0;
  };
  std::map<std::pair<std::int32_t, std::int32_t>, Use> edges;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = t[k], b = t[(k + 1) % 3];
      auto& u = edges[{std::min(a, b), std::max(a, b)}];
      ++u.count;
      u.direction += a < b ? 1 : -1;
    }
  EdgeReport r;
  for (const auto& [key, use] : edges) {
    if (use.count > 2) ++r.non_manifold;
    if (use.count == 2 && use.direction != 0) ++r.inconsistent;
    if (use.count == 1) {
      ++r.boundary;
      const Vec3 a = m.vertices[key.first], b = m.vertices[key.second];
      const bool on_opening = std::any_of(openings.begin(), openings.end(), [&](const Opening& o) {
        return on_rim(a, o.rim) && on_rim(b, o.rim) && on_rim((a + b) * 0.5, o.rim);
      });
      if (!on_opening) ++r.stray_boundary;
    }
  }
  return r;
}

// Triangles whose normal does not point towards `p` (away from it for a solid).
int triangles_not_facing(const TriangleMesh& m, const Vec3& p, bool inside) {
  int bad = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const Vec3 c = (m.vertices[tri[0]] + m.vertices[tri[1]] + m.vertices[tri[2]]) / 3.0;
    const double s = dot(triangle_normal(m, t), p - c);
    if (inside ? !(s > 0) : !(s < 0)) ++bad;
  }
  return bad;
}

// Moeller-Trumbore; distance along the unit ray, or nothing.
std::optional<double> ray_hit(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, q = cross(d, e2);
  const double det = dot(e1, q);
  if (std::fabs(det) < 1e-300) return std::nullopt;
  const Vec3 s = o - a;
  const double u = dot(s, q) / det;
  if (u < -1e-12 || u > 1 + 1e-12) return std::nullopt;
  const Vec3 r = cross(s, e1);
  const double v = dot(d, r) / det;
  if (v < -1e-12 || u + v > 1 + 1e-12) return std::nullopt;
  const double t = dot(e2, r) / det;
  if (t <= 0) return std::nullopt;
  return t;
}

struct RayReport {
  int rays = 0, escaped = 0, wrong_side = 0, through_openings = 0;
  std::optional<std::size_t> last_triangle_hit;  // by the last ray that met a wall
};

// Rays in `count` directions spread evenly over the sphere (Fibonacci lattice).
RayReport cast_rays(const TriangleMesh& m, const std::vector<Opening>& openings, const Vec3& o, bool inside,
                    int count = 4000) {
  RayReport r;
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1 - (2 * i + 1.0) / count, rho = std::sqrt(1 - z * z);
    const Vec3 d{rho * std::cos(golden * i), rho * std::sin(golden * i), z};
    double best = INFINITY;
    std::size_t best_t = 0;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const auto& tri = m.triangles[t];
      if (auto h = ray_hit(o, d, m.vertices[tri[0]], m.vertices[tri[1]], m.vertices[tri[2]]); h && *h < best) {
        best = *h;
        best_t = t;
      }
    }
    double exit = INFINITY;
    for (const auto& op : openings) {
      Vec3 c{};
      for (const auto& p : op.rim) c += p;
      c /= static_cast<double>(op.rim.size());
      for (std::size_t k = 0; k < op.rim.size(); ++k)
        if (auto h = ray_hit(o, d, c, op.rim[k], op.rim[(k + 1) % op.rim.size()]); h) exit = std::min(exit, *h);
    }
    ++r.rays;
    if (best == INFINITY && exit == INFINITY) {
      ++r.escaped;
    } else if (exit < best) {
      ++r.through_openings;
    } else {
      r.last_triangle_hit = best_t;
      const double s = dot(triangle_normal(m, best_t), d);
      if (inside ? !(s < 0) : !(s > 0)) ++r.wrong_side;
    }
  }
  return r;
}

// Signed volume enclosed by a closed surface: negative when normals point in.
double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) v += dot(m.vertices[t[0]], cross(m.vertices[t[1]], m.vertices[t[2]]));
  return v / 6;
}

// Every check on every wall and enclosure of a device.
void check_device(const Device& d) {
  SCOPED_TRACE(d.name);
  ASSERT_FALSE(d.walls.empty());
  std::set<std::string> names;
  for (const auto& w : d.walls) {
    SCOPED_TRACE(w.name);
    EXPECT_TRUE(names.insert(w.name).second) << "duplicate wall name";
    EXPECT_GT(w.mesh.size(), 0u);
    EXPECT_EQ(degenerate_triangles(w.mesh), 0);
    const std::set<std::string> roles{"body", "gate", "belt", "rotor", "container"};
    EXPECT_TRUE(roles.count(w.role)) << w.role;
    if (w.role == "belt") {
      EXPECT_NEAR(norm(w.belt_direction), 1, 1e-12);
      for (std::size_t t = 0; t < w.mesh.size(); ++t) {
        EXPECT_NEAR(dot(triangle_normal(w.mesh, t), w.belt_direction), 0, 1e-12);  // tangential
        EXPECT_GT(triangle_normal(w.mesh, t).z, 0.999);                            // carries from above
      }
    }
    if (w.role == "rotor") {
      EXPECT_NEAR(norm(w.axis), 1, 1e-12);
    }
  }
  ASSERT_FALSE(d.enclosures.empty());
  for (const auto& e : d.enclosures) {
    SCOPED_TRACE(e.name);
    const TriangleMesh u = union_of(d, e);
    const EdgeReport er = check_edges(u, e.openings);
    EXPECT_EQ(er.inconsistent, 0);
    EXPECT_EQ(er.non_manifold, 0);
    EXPECT_EQ(er.stray_boundary, 0);
    EXPECT_EQ(er.boundary > 0, !e.openings.empty());
    EXPECT_EQ(triangles_not_facing(u, e.interior_point, e.particles_inside), 0);
    const RayReport rr = cast_rays(u, e.openings, e.interior_point, e.particles_inside);
    EXPECT_EQ(rr.escaped, 0);
    EXPECT_EQ(rr.wrong_side, 0);
    if (e.openings.empty()) {
      EXPECT_EQ(rr.through_openings, 0);
      const double v = signed_volume(u);
      EXPECT_TRUE(e.particles_inside ? v < 0 : v > 0) << v;
    } else {
      EXPECT_GT(rr.through_openings, 0);
    }
  }
  // The fill region lies in the first enclosure: its centre sees only
  // inward faces and no gap, and from its extreme points (just inside) every
  // ray meets the inner side of a wall or leaves through an opening.
  const Enclosure& main = d.enclosures.front();
  const TriangleMesh u = union_of(d, main);
  const Vec3 c = d.fill.centre();
  EXPECT_EQ(triangles_not_facing(u, c, true), 0);
  const RayReport rr = cast_rays(u, main.openings, c, true, 1000);
  EXPECT_EQ(rr.escaped, 0);
  EXPECT_EQ(rr.wrong_side, 0);
  std::vector<Vec3> extremes;
  if (d.fill.is_box) {
    for (int k = 0; k < 8; ++k)
      extremes.push_back({k & 1 ? d.fill.hi.x : d.fill.lo.x, k & 2 ? d.fill.hi.y : d.fill.lo.y,
                          k & 4 ? d.fill.hi.z : d.fill.lo.z});
  } else {
    const Vec3 e1 = any_perpendicular(d.fill.axis), e2 = cross(d.fill.axis, e1);
    for (int k = 0; k < 16; ++k) {
      const double phi = 2 * std::numbers::pi * k / 16;
      const Vec3 rim = (e1 * std::cos(phi) + e2 * std::sin(phi)) * d.fill.radius;
      extremes.push_back(d.fill.base + rim);
      extremes.push_back(d.fill.base + rim + d.fill.axis * d.fill.height);
    }
  }
  for (auto p : extremes) {
    p = c + (p - c) * 0.999;  // just inside the region's boundary
    const RayReport from_p = cast_rays(u, main.openings, p, true, 100);
    EXPECT_EQ(from_p.escaped, 0) << p.x << " " << p.y << " " << p.z;
    EXPECT_EQ(from_p.wrong_side, 0) << p.x << " " << p.y << " " << p.z;
  }
}

Vec3 mesh_lo(const TriangleMesh& m) {
  Vec3 lo{INFINITY, INFINITY, INFINITY};
  for (const auto& v : m.vertices) lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
  return lo;
}
Vec3 mesh_hi(const TriangleMesh& m) {
  Vec3 hi{-INFINITY, -INFINITY, -INFINITY};
  for (const auto& v : m.vertices) hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
  return hi;
}

// ------------------------------------------------------------------ tests

TEST(DeviceMeshBuilder, SharesVerticesWithinTolerance) {
  MeshBuilder b;
  const auto i = b.vertex({0.1, 0.2, 0.3});
  EXPECT_EQ(b.vertex({0.1 + 1e-12, 0.2, 0.3 - 1e-12}), i);
  EXPECT_NE(b.vertex({0.1 + 1e-6, 0.2, 0.3}), i);
}

TEST(DeviceMeshBuilder, HelpersFollowTheNormalConvention) {
  const Frame f;
  const Loop lo = circle(f, 1, 0, 16), hi = circle(f, 1, 1, 16);
  MeshBuilder in, out, up, down;
  band(in, lo, hi, 2, true, Radial::Inward);
  band(out, lo, hi, 2, true, Radial::Outward);
  cap(up, lo, f.origin, 3, true, Axial::Plus);
  cap(down, lo, f.origin, 3, true, Axial::Minus);
  const TriangleMesh a = in.take(), b = out.take(), c = up.take(), d = down.take();
  EXPECT_EQ(triangles_not_facing(a, {0, 0, 0.5}, true), 0);
  EXPECT_EQ(triangles_not_facing(b, {0, 0, 0.5}, false), 0);
  for (std::size_t t = 0; t < c.size(); ++t) EXPECT_GT(triangle_normal(c, t).z, 0.999);
  for (std::size_t t = 0; t < d.size(); ++t) EXPECT_LT(triangle_normal(d, t).z, -0.999);
  // An inward box is a closed surface with negative signed volume 2 x 3 x 4.
  MeshBuilder bx;
  box(bx, {0, 0, 0}, {2, 3, 4}, {}, true, 0.7);
  const TriangleMesh m = bx.take();
  EXPECT_NEAR(signed_volume(m), -24, 1e-9);
  const EdgeReport r = check_edges(m, {});
  EXPECT_EQ(r.boundary, 0);
  EXPECT_EQ(r.inconsistent, 0);
  EXPECT_EQ(triangles_not_facing(m, {1, 1.5, 2}, true), 0);
}

TEST(DeviceWedgeHopper, PassesGeometryChecks) {
  for (double throat : {0.014, 0.0}) {
    WedgeHopper p;
    p.throat_height = throat;
    check_device(build(p));
  }
}

TEST(DeviceWedgeHopper, MatchesTheStudyDimensions) {
  const WedgeHopper p;
  const Device d = build(p);
  const double hw = wedge_height(p);
  EXPECT_NEAR(hw, 0.096 * std::tan(50 * std::numbers::pi / 180), 1e-12);
  const Vec3 glo = mesh_lo(d.wall("gate")->mesh), ghi = mesh_hi(d.wall("gate")->mesh);
  EXPECT_NEAR(ghi.x - glo.x, 0.028, 1e-12);  // L3: the outlet
  EXPECT_NEAR(ghi.y - glo.y, 0.040, 1e-12);  // thickness
  EXPECT_NEAR(ghi.z, 0, 1e-15);
  const Vec3 lo = mesh_lo(d.wall("front")->mesh), hi = mesh_hi(d.wall("front")->mesh);
  EXPECT_NEAR(hi.x - lo.x, 0.220, 1e-12);                // L2
  EXPECT_NEAR(hi.z - lo.z, 0.014 + hw + 0.200, 1e-12);  // L1 + wedge + L4
  // The inclined parts of the side walls: normals 50 degrees from the vertical.
  const TriangleMesh& right = d.wall("right")->mesh;
  int inclined = 0;
  for (std::size_t t = 0; t < right.size(); ++t) {
    const Vec3 n = triangle_normal(right, t);
    if (std::fabs(n.z) > 0.1) {
      ++inclined;
      EXPECT_NEAR(std::acos(n.z) * 180 / std::numbers::pi, 50, 1e-9);
      EXPECT_LT(n.x, 0);
    }
  }
  EXPECT_GT(inclined, 0);
  EXPECT_NEAR(d.fill.hi.z, 0.014 + hw + 0.2, 1e-12);
  ASSERT_TRUE(d.outlet);
  EXPECT_EQ(d.outlet->normal.z, -1);
  EXPECT_EQ(d.wall("gate")->role, "gate");
  EXPECT_THROW(build(WedgeHopper{0.02, 0.2, 0.028}), std::invalid_argument);  // outlet wider than the top
}

TEST(DeviceSilo, PassesGeometryChecksFlatAndConical) {
  for (auto bottom : {Silo::Bottom::Flat, Silo::Bottom::Conical}) {
    Silo p;
    p.bottom = bottom;
    const Device d = build(p);
    check_device(d);
    EXPECT_TRUE(d.wall(bottom == Silo::Bottom::Flat ? "floor" : "cone"));
  }
}

TEST(DeviceSilo, BeltFeedAndOutlet) {
  Silo p;
  p.belt_direction = {0, 2, 0};
  const Device d = build(p);
  const DeviceWall* belt = d.wall("belt");
  ASSERT_TRUE(belt);
  EXPECT_EQ(belt->role, "belt");
  EXPECT_NEAR(belt->belt_direction.y, 1, 1e-15);
  // The belt lies belt_gap below the outlet and covers it.
  const Vec3 lo = mesh_lo(belt->mesh), hi = mesh_hi(belt->mesh);
  EXPECT_NEAR(lo.z, -p.belt_gap, 1e-15);
  EXPECT_NEAR(hi.z, -p.belt_gap, 1e-15);
  EXPECT_LT(lo.x, -0.5 * p.outlet_diameter);
  EXPECT_GT(hi.x, 0.5 * p.outlet_diameter);
  EXPECT_NEAR(hi.y - lo.y, p.belt_length, 1e-12);
  // Cone: half-angle 30 degrees, so the cylinder starts (R - r) / tan 30 up.
  const double z_cyl = (0.15 - 0.02) / std::tan(std::numbers::pi / 6);
  EXPECT_NEAR(mesh_hi(d.wall("cone")->mesh).z, z_cyl, 1e-12);
  ASSERT_TRUE(d.feed);
  EXPECT_NEAR(d.feed->base.z, z_cyl + p.height + p.feed_gap, 1e-12);
  EXPECT_LE(d.feed->radius, d.fill.radius);
  ASSERT_TRUE(d.outlet);
  EXPECT_NEAR(d.outlet->size, 0.04, 0);
  p.belt_direction = {0, 0, 1};
  EXPECT_THROW(build(p), std::invalid_argument);
}

TEST(DeviceDrum, PassesGeometryChecksWithAndWithoutLifters) {
  for (int lifters : {0, 6}) {
    Drum p;
    p.lifters = lifters;
    const Device d = build(p);
    check_device(d);
    EXPECT_EQ(d.walls.size(), 3u + lifters);
    for (const auto& w : d.walls) {
      EXPECT_EQ(w.role, "rotor");
      EXPECT_EQ(w.axis_point, (Vec3{0, 0, 0}));
      EXPECT_EQ(w.axis, (Vec3{0, 1, 0}));
    }
  }
}

TEST(DeviceDrum, VolumeLiftersAndFroude) {
  Drum p;
  p.lifters = 4;
  const Device d = build(p);
  // Shell and caps close a 96-gon prism.
  MeshBuilder b;
  for (const char* n : {"shell", "cap_minus", "cap_plus"}) b.add(d.wall(n)->mesh);
  const double n = p.mesh.segments;
  EXPECT_NEAR(-signed_volume(b.mesh()), 0.5 * n * std::sin(2 * std::numbers::pi / n) * 0.05 * 0.05 * 0.05, 1e-12);
  // Lifter 0 stands at +z, reaching lifter_height into the drum.
  const TriangleMesh& l0 = d.wall("lifter_0")->mesh;
  EXPECT_NEAR(mesh_lo(l0).z, p.radius - p.lifter_height, 1e-12);
  EXPECT_NEAR(mesh_hi(l0).x - mesh_lo(l0).x, p.lifter_width, 1e-12);
  EXPECT_LT(d.fill.radius, p.radius - p.lifter_height);
  // Fr = omega^2 R / g: 1 rpm in a 50 mm drum is Fr = 5.59e-5.
  EXPECT_NEAR(froude_from_rpm(1, 0.05), std::pow(2 * std::numbers::pi / 60, 2) * 0.05 / 9.81, 1e-18);
  EXPECT_NEAR(froude_from_rpm(1, 0.05), 5.59e-5, 1e-7);
  EXPECT_NEAR(rpm_from_froude(froude_from_rpm(3.5, 0.2), 0.2), 3.5, 1e-12);
  EXPECT_NEAR(omega_from_rpm(60), 2 * std::numbers::pi, 1e-15);
  p.lifter_height = 0.03;  // more than R / 2
  EXPECT_THROW(build(p), std::invalid_argument);
}

TEST(DeviceHopperChuteBin, PassesGeometryChecksConicalAndPyramidal) {
  for (auto shape : {HopperChuteBin::Shape::Conical, HopperChuteBin::Shape::Pyramidal}) {
    HopperChuteBin p;
    p.hopper_shape = shape;
    check_device(build(p));
  }
}

TEST(DeviceHopperChuteBin, LayoutFollowsTheParameters) {
  const HopperChuteBin p;
  const Device d = build(p);
  const Vec3 t = chute_direction(p);
  EXPECT_NEAR(std::asin(-t.z) * 180 / std::numbers::pi, 30, 1e-12);
  // The chute axis passes chute_drop below the outlet centre.
  const Vec3 under = chute_start(p) + t * p.chute_upstream;
  EXPECT_NEAR(under.x, 0, 1e-15);
  EXPECT_NEAR(under.z, -p.chute_drop, 1e-15);
  // Semicircular: every chute vertex off the upper end cap lies at chute_radius from the axis.
  const TriangleMesh& chute = d.wall("chute")->mesh;
  int on_trough = 0;
  for (const auto& v : chute.vertices) {
    const Vec3 rel = v - chute_start(p);
    const Vec3 radial = rel - t * dot(rel, t);
    const Vec3 up = cross(t, Vec3{0, 1, 0});
    EXPECT_LE(dot(radial, up), 1e-12);  // nothing above the axis plane
    if (dot(rel, t) > 1e-9) {
      EXPECT_NEAR(norm(radial), p.chute_radius, 1e-12);
      ++on_trough;
    }
  }
  EXPECT_GT(on_trough, 0);
  // The bin lies below the chute's lower end, its rim clear of it.
  const Vec3 end = chute_start(p) + t * p.chute_length;
  const Vec3 blo = mesh_lo(d.wall("bin")->mesh), bhi = mesh_hi(d.wall("bin")->mesh);
  EXPECT_NEAR(blo.z, end.z - p.bin_drop, 1e-12);
  EXPECT_LT(bhi.z, mesh_lo(chute).z);
  EXPECT_NEAR(0.5 * (blo.x + bhi.x), end.x + p.bin_offset, 1e-12);
  // Half-angle 45 degrees from the vertical: the converging part is (0.15 - 0.05) high.
  EXPECT_NEAR(d.fill.base.z, 0.10, 1e-12);
  HopperChuteBin bad;
  bad.bin_drop = 0.2;  // chute end below the rim
  EXPECT_THROW(build(bad), std::invalid_argument);
}

TEST(DeviceVibratedCylinder, PassesGeometryChecks) {
  const VibratedCylinder p;
  const Device d = build(p);
  check_device(d);
  ASSERT_EQ(d.walls.size(), 1u);
  EXPECT_EQ(d.walls[0].role, "container");
  // 150 mm inner diameter: vertices on the circle, floor at z = 0.
  for (const auto& v : d.walls[0].mesh.vertices) {
    const double r = std::hypot(v.x, v.y);
    EXPECT_TRUE(std::fabs(r - 0.075) < 1e-12 || v.z == 0) << r;
  }
  EXPECT_NEAR(mesh_hi(d.walls[0].mesh).z, 0.25, 1e-15);
  EXPECT_FALSE(d.outlet);
}

TEST(DeviceTessellation, ResolutionFollowsTheParameters) {
  VibratedCylinder p;
  p.mesh = {32, 0.05};
  const Device coarse = build(p);
  p.mesh = {128, 0.01};
  const Device fine = build(p);
  EXPECT_LT(coarse.walls[0].mesh.size() * 10, fine.walls[0].mesh.size());
  check_device(coarse);
  // No edge longer than max_edge on the side wall (its triangles' legs).
  for (const auto& t : fine.walls[0].mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = fine.walls[0].mesh.vertices[t[k]], b = fine.walls[0].mesh.vertices[t[(k + 1) % 3]];
      if (std::fabs(a.z - b.z) > 0) {
        EXPECT_LE(std::fabs(a.z - b.z), 0.01 + 1e-12);
      }
    }
}

TEST(DeviceTranslate, MovesEverything) {
  Drum p;
  p.lifters = 2;
  Device d = build(p);
  translate(d, {1, 2, 3});
  EXPECT_EQ(d.walls[0].axis_point, (Vec3{1, 2, 3}));
  EXPECT_NEAR(d.fill.base.y, 2 - 0.025, 1e-15);
  check_device(d);
}

// --------------------------------------- the checks catch broken meshes

TEST(DeviceChecks, CatchARemovedTriangle) {
  Silo p;
  p.bottom = Silo::Bottom::Flat;
  const Device d = build(p);
  const Enclosure& e = d.enclosures.front();
  TriangleMesh u = union_of(d, e);
  const RayReport before = cast_rays(u, e.openings, e.interior_point, true, 500);
  ASSERT_TRUE(before.last_triangle_hit);
  ASSERT_EQ(before.escaped, 0);
  // Remove the triangle the last ray (straight down) meets, at the gate's
  // centre: a hole exactly where a ray goes, with three interior edges.
  u.triangles.erase(u.triangles.begin() + static_cast<std::ptrdiff_t>(*before.last_triangle_hit));
  EXPECT_EQ(check_edges(u, e.openings).stray_boundary, 3);
  EXPECT_GE(cast_rays(u, e.openings, e.interior_point, true, 500).escaped, 1);
}

TEST(DeviceChecks, CatchAFlippedTriangle) {
  const Device d = build(VibratedCylinder{});
  const Enclosure& e = d.enclosures.front();
  TriangleMesh u = union_of(d, e);
  std::swap(u.triangles[10][1], u.triangles[10][2]);
  EXPECT_EQ(check_edges(u, e.openings).inconsistent, 3);
  EXPECT_EQ(triangles_not_facing(u, e.interior_point, true), 1);
}

TEST(DeviceChecks, CatchAGateThatDoesNotCloseTheOutlet) {
  Device d = build(Silo{});
  DeviceWall* gate = nullptr;
  for (auto& w : d.walls)
    if (w.name == "gate") gate = &w;
  ASSERT_TRUE(gate);
  for (auto& v : gate->mesh.vertices) v.z -= 0.001;  // a 1 mm slit all round the gate
  const Enclosure& e = d.enclosures.front();
  const EdgeReport r = check_edges(union_of(d, e), e.openings);
  EXPECT_EQ(r.stray_boundary, 2 * Tessellation{}.segments);  // gate rim and outlet rim
}

TEST(DeviceChecks, CatchAPlateMovedOffItsEdge) {
  Device d = build(WedgeHopper{});
  for (auto& w : d.walls)
    if (w.name == "front")
      for (auto& v : w.mesh.vertices) v.y -= 0.0005;
  const Enclosure& e = d.enclosures.front();
  EXPECT_GT(check_edges(union_of(d, e), e.openings).stray_boundary, 0);
}

TEST(DeviceChecks, CatchAnUnlistedOpening) {
  const Device d = build(VibratedCylinder{});
  const Enclosure& e = d.enclosures.front();
  const TriangleMesh u = union_of(d, e);
  EXPECT_EQ(check_edges(u, {}).stray_boundary, Tessellation{}.segments);  // the top rim
  EXPECT_GT(cast_rays(u, {}, e.interior_point, true, 500).escaped, 0);
}

TEST(DeviceChecks, CatchAWrongSideInterior) {
  // Seen from outside the cylinder, its walls face away: the facing checks fail.
  const Device d = build(VibratedCylinder{});
  const TriangleMesh u = union_of(d, d.enclosures.front());
  EXPECT_GT(triangles_not_facing(u, {0.2, 0, 0.1}, true), 0);
  EXPECT_GT(cast_rays(u, d.enclosures.front().openings, {0.2, 0, 0.1}, true, 500).wrong_side, 0);
}

// -------------------------------------------------------------- STL files

TEST(DeviceStl, WallsRoundTripThroughStl) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "demix_devices_test";
  std::filesystem::create_directories(dir);
  Drum drum;
  drum.lifters = 3;
  for (const Device& d : {build(WedgeHopper{}), build(Silo{}), build(drum), build(HopperChuteBin{}),
                          build(VibratedCylinder{})})
    for (const auto& w : d.walls) {
      SCOPED_TRACE(d.name + "/" + w.name);
      const std::string path = (dir / (d.name + "_" + w.name + ".stl")).string();
      write_stl(path, w.mesh, true, d.name + " " + w.name);
      const StlReadResult back = read_stl(path);
      EXPECT_EQ(back.dropped_degenerate, 0u);
      EXPECT_EQ(back.mesh.triangles.size(), w.mesh.triangles.size());
      EXPECT_EQ(back.mesh.vertices.size(), w.mesh.vertices.size());  // shared vertices survive
    }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace demix::devices
