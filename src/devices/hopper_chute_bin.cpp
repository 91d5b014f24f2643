// Study 003: a hopper with an outlet gate, a chute of semicircular cross
// section below it, and a receiving bin (open box) at the chute's lower end.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "devices/devices.hpp"
#include "devices/mesh_builder.hpp"

namespace demix::devices {

namespace {

double radians(double deg) { return deg * std::numbers::pi / 180; }

// Square of side s at height z, centred on the z axis, counter-clockwise
// about +z, each side in k parts.
Loop square(double s, double z, int k) {
  const double h = 0.5 * s;
  Loop out;
  const Vec3 c[4] = {{-h, -h, z}, {h, -h, z}, {h, h, z}, {-h, h, z}};
  for (int side = 0; side < 4; ++side) {
    const Vec3 a = c[side], b = c[(side + 1) % 4];
    for (int j = 0; j < k; ++j) out.push_back(a + (b - a) * (static_cast<double>(j) / k));
  }
  return out;
}

}  // namespace

Vec3 chute_direction(const HopperChuteBin& p) {
  const double b = radians(p.chute_inclination_deg);
  return {std::cos(b), 0, -std::sin(b)};
}

Vec3 chute_start(const HopperChuteBin& p) {
  return Vec3{0, 0, -p.chute_drop} - chute_direction(p) * p.chute_upstream;
}

Device build(const HopperChuteBin& p) {
  const char* me = "hopper-chute-bin";
  const bool round = p.hopper_shape == HopperChuteBin::Shape::Conical;
  const double top = 0.5 * p.top_width, out = 0.5 * p.outlet_width;
  check_parameter(out > 0 && out < top, me, "outlet_width must lie in (0, top_width)");
  check_parameter(p.upper_height > 0, me, "upper_height must be > 0");
  check_parameter(p.hopper_half_angle_deg > 0 && p.hopper_half_angle_deg < 90, me,
                  "hopper_half_angle_deg must lie in (0, 90)");
  check_parameter(p.mesh.segments >= 8, me, "mesh.segments must be >= 8");
  check_parameter(p.chute_radius >= out, me, "chute_radius must be at least half the outlet width");
  check_parameter(p.chute_length > p.chute_upstream + out, me,
                  "chute_length must exceed chute_upstream plus half the outlet width");
  check_parameter(p.chute_inclination_deg >= 0 && p.chute_inclination_deg < 90, me,
                  "chute_inclination_deg must lie in [0, 90)");
  check_parameter(p.chute_upstream >= out, me, "chute_upstream must be at least half the outlet width");
  const Vec3 t = chute_direction(p), s0 = chute_start(p);
  check_parameter(s0.z < 0, me, "the chute's upper end must lie below the outlet (raise chute_drop)");
  check_parameter(p.bin_length > 0 && p.bin_width > 0 && p.bin_height > 0, me, "bin sizes must be > 0");
  const Vec3 s1 = s0 + t * p.chute_length;
  const Vec3 u{std::sin(radians(p.chute_inclination_deg)), 0, std::cos(radians(p.chute_inclination_deg))};
  const double floor_z = s1.z - p.bin_drop;
  check_parameter(s1.z - p.chute_radius * u.z > floor_z + p.bin_height, me,
                  "the chute's lower end must clear the bin's rim (raise bin_drop or lower bin_height)");

  const int n = p.mesh.segments;
  const double e = p.mesh.max_edge;
  const double z_up = (top - out) / std::tan(radians(p.hopper_half_angle_deg)), z_top = z_up + p.upper_height;

  // Hopper and gate.
  MeshBuilder hopper, gate;
  Loop l_out, l_base, l_top;
  const Frame f;
  if (round) {
    l_out = circle(f, out, 0, n);
    l_base = circle(f, top, z_up, n);
    l_top = circle(f, top, z_top, n);
  } else {
    const int k = divisions(p.top_width, e);
    l_out = square(p.outlet_width, 0, k);
    l_base = square(p.top_width, z_up, k);
    l_top = square(p.top_width, z_top, k);
  }
  const double slant = std::hypot(top - out, z_up);
  band(hopper, l_out, l_base, divisions(slant, e), true, Radial::Inward);
  band(hopper, l_base, l_top, divisions(p.upper_height, e), true, Radial::Inward);
  cap(gate, l_out, f.origin, divisions(out, e), true, Axial::Plus);

  // Chute: the lower half of a cylinder about the axis s0 + h t.
  Frame fc;
  fc.origin = s0;
  fc.axis = t;
  fc.e1 = {0, 1, 0};
  fc.e2 = cross(t, fc.e1);  // = u, up from the axis; e1 x e2 = t
  const int half = std::max(4, n / 2);
  const Loop a0 = arc(fc, p.chute_radius, 0, std::numbers::pi, 2 * std::numbers::pi, half);
  const Loop a1 = arc(fc, p.chute_radius, p.chute_length, std::numbers::pi, 2 * std::numbers::pi, half);
  MeshBuilder chute;
  band(chute, a0, a1, divisions(p.chute_length, e), false, Radial::Inward);
  cap(chute, a0, s0, divisions(p.chute_radius, e), false, Axial::Plus);

  // Bin.
  const double xb = s1.x + p.bin_offset;
  const Vec3 blo{xb - 0.5 * p.bin_length, -0.5 * p.bin_width, floor_z};
  const Vec3 bhi{xb + 0.5 * p.bin_length, 0.5 * p.bin_width, floor_z + p.bin_height};
  MeshBuilder bin;
  BoxFaces open_top;
  open_top.z_hi = false;
  box(bin, blo, bhi, open_top, true, e);

  Device d;
  d.name = "hopper_chute_bin";
  d.walls.push_back({"hopper", hopper.take(), "body", {}, {}, {}});
  d.walls.push_back({"gate", gate.take(), "gate", {}, {}, {}});
  d.walls.push_back({"chute", chute.take(), "body", {}, {}, {}});
  d.walls.push_back({"bin", bin.take(), "body", {}, {}, {}});
  if (round) {
    d.fill.is_box = false;
    d.fill.base = {0, 0, z_up};
    d.fill.radius = top * std::cos(std::numbers::pi / n);
    d.fill.height = p.upper_height;
  } else {
    d.fill.is_box = true;
    d.fill.lo = {-top, -top, z_up};
    d.fill.hi = {top, top, z_top};
  }
  d.outlet = OutletPlane{f.origin, {0, 0, -1}, p.outlet_width};
  d.enclosures.push_back({"hopper", {"hopper", "gate"}, {{"top", l_top}}, {0, 0, 0.5 * (z_up + z_top)}, true});
  d.enclosures.push_back({"chute",
                          {"chute"},
                          {{"top", {a0.front(), a1.front(), a1.back(), a0.back()}}, {"lower_end", a1}},
                          s0 + t * (0.5 * p.chute_length) - u * (0.5 * p.chute_radius),
                          true});
  d.enclosures.push_back({"bin",
                          {"bin"},
                          {{"top", {{blo.x, blo.y, bhi.z}, {bhi.x, blo.y, bhi.z}, bhi, {blo.x, bhi.y, bhi.z}}}},
                          (blo + bhi) * 0.5,
                          true});
  return d;
}

std::vector<DeviceWall> walls(const HopperChuteBin& p) { return build(p).walls; }

}  // namespace demix::devices
