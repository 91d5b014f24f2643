// Study 001: a silo (flat bottom or conical hopper) filled from a feed region
// above it and discharging onto a belt conveyor below its outlet.
#include <cmath>
#include <numbers>

#include "devices/devices.hpp"
#include "devices/mesh_builder.hpp"

namespace demix::devices {

Device build(const Silo& p) {
  const char* me = "silo";
  const double r = 0.5 * p.diameter, ro = 0.5 * p.outlet_diameter;
  check_parameter(p.diameter > 0 && p.height > 0, me, "diameter and height must be > 0");
  check_parameter(ro > 0 && ro < r, me, "outlet_diameter must lie in (0, diameter)");
  check_parameter(p.mesh.segments >= 8, me, "mesh.segments must be >= 8");
  const bool conical = p.bottom == Silo::Bottom::Conical;
  if (conical)
    check_parameter(p.hopper_half_angle_deg > 0 && p.hopper_half_angle_deg < 90, me,
                    "hopper_half_angle_deg must lie in (0, 90)");
  const Vec3 dir{p.belt_direction.x, p.belt_direction.y, 0};
  check_parameter(norm(dir) > 0 && std::fabs(p.belt_direction.z) < 1e-12 * norm(p.belt_direction), me,
                  "belt_direction must be a non-zero horizontal vector");
  check_parameter(p.belt_gap > 0, me, "belt_gap must be > 0");
  check_parameter(p.belt_width >= p.outlet_diameter, me, "belt_width must be at least outlet_diameter");
  check_parameter(p.belt_upstream >= ro && p.belt_length - p.belt_upstream >= ro, me,
                  "the belt must extend past the outlet on both sides (belt_upstream, belt_length)");
  check_parameter(p.feed_diameter > 0 && p.feed_diameter <= p.diameter && p.feed_height > 0 && p.feed_gap >= 0,
                  me, "feed region: 0 < feed_diameter <= diameter, feed_height > 0, feed_gap >= 0");

  const int n = p.mesh.segments;
  const double e = p.mesh.max_edge;
  const Frame f;  // origin at the outlet centre, axis +z
  const double z_cyl = conical ? (r - ro) / std::tan(p.hopper_half_angle_deg * std::numbers::pi / 180) : 0.0;
  const double z_top = z_cyl + p.height;
  const Loop outlet = circle(f, ro, 0, n), base = circle(f, r, z_cyl, n), top = circle(f, r, z_top, n);

  MeshBuilder cyl, bottom, gate, belt;
  band(cyl, base, top, divisions(p.height, e), true, Radial::Inward);
  if (conical)
    band(bottom, outlet, base, divisions(std::hypot(r - ro, z_cyl), e), true, Radial::Inward);
  else
    annulus(bottom, outlet, base, divisions(r - ro, e), true, Axial::Plus);
  cap(gate, outlet, f.origin, divisions(ro, e), true, Axial::Plus);
  {
    // Belt: P(u, v) = o + u dir + v side, side = z x dir, so dir x side = +z.
    const Vec3 d = normalized(dir), side = cross(Vec3{0, 0, 1}, d), o{0, 0, -p.belt_gap};
    const double u0 = -p.belt_upstream, u1 = p.belt_length - p.belt_upstream, v = 0.5 * p.belt_width;
    belt.quad_grid(o + d * u0 - side * v, o + d * u1 - side * v, o + d * u1 + side * v, o + d * u0 + side * v,
                   divisions(p.belt_length, e), divisions(p.belt_width, e));
  }

  Device dev;
  dev.name = "silo";
  const std::string bottom_name = conical ? "cone" : "floor";
  dev.walls.push_back({"cylinder", cyl.take(), "body", {}, {}, {}});
  dev.walls.push_back({bottom_name, bottom.take(), "body", {}, {}, {}});
  dev.walls.push_back({"gate", gate.take(), "gate", {}, {}, {}});
  DeviceWall bw{"belt", belt.take(), "belt", normalized(dir), {}, {}};
  dev.walls.push_back(std::move(bw));

  const double inscribed = std::cos(std::numbers::pi / n);
  dev.fill.is_box = false;
  dev.fill.base = f.at(0, 0, z_cyl);
  dev.fill.radius = r * inscribed;
  dev.fill.height = p.height;
  FillRegion feed;
  feed.is_box = false;
  feed.base = f.at(0, 0, z_top + p.feed_gap);
  feed.radius = 0.5 * p.feed_diameter;
  feed.height = p.feed_height;
  dev.feed = feed;
  dev.outlet = OutletPlane{f.origin, {0, 0, -1}, p.outlet_diameter};
  dev.enclosures.push_back(
      {"silo", {"cylinder", bottom_name, "gate"}, {{"top", top}}, f.at(0, 0, z_cyl + 0.5 * p.height), true});
  return dev;
}

std::vector<DeviceWall> walls(const Silo& p) { return build(p).walls; }

}  // namespace demix::devices
