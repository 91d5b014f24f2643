// Study 000: the quasi-2D wedge hopper with a bottom gate. The reading of the
// study's lengths L1..L4 is in devices.hpp and docs/devices.md.
#include <cmath>
#include <numbers>

#include "devices/devices.hpp"
#include "devices/mesh_builder.hpp"

namespace demix::devices {

double wedge_height(const WedgeHopper& p) {
  return 0.5 * (p.upper_width - p.outlet_width) * std::tan(p.wall_angle_deg * std::numbers::pi / 180);
}

Device build(const WedgeHopper& p) {
  const char* me = "wedge hopper";
  check_parameter(p.outlet_width > 0, me, "outlet_width must be > 0");
  check_parameter(p.upper_width > p.outlet_width, me, "upper_width must exceed outlet_width");
  check_parameter(p.upper_height > 0, me, "upper_height must be > 0");
  check_parameter(p.throat_height >= 0, me, "throat_height must be >= 0");
  check_parameter(p.wall_angle_deg > 0 && p.wall_angle_deg < 90, me, "wall_angle_deg must lie in (0, 90)");
  check_parameter(p.thickness > 0, me, "thickness must be > 0");

  const double e = p.mesh.max_edge;
  const double xo = 0.5 * p.outlet_width, xu = 0.5 * p.upper_width, yt = 0.5 * p.thickness;
  const double hw = wedge_height(p);
  // Profile of the right side from the outlet up: (x, z) corners.
  struct Corner {
    double x, z;
  };
  std::vector<Corner> prof;
  prof.push_back({xo, 0});
  if (p.throat_height > 0) prof.push_back({xo, p.throat_height});
  prof.push_back({xu, p.throat_height + hw});
  prof.push_back({xu, p.throat_height + hw + p.upper_height});
  const double z_top = prof.back().z, z_wedge_top = p.throat_height + hw;

  // Divisions: across the width one count for the whole plate (so sections
  // meet on the same points), along each profile side by its own length.
  const int nu = divisions(p.upper_width, e), nt = divisions(p.thickness, e);
  std::vector<int> nv;
  for (std::size_t k = 0; k + 1 < prof.size(); ++k)
    nv.push_back(divisions(std::hypot(prof[k + 1].x - prof[k].x, prof[k + 1].z - prof[k].z), e));

  MeshBuilder left, right, front, back, gate;
  for (std::size_t k = 0; k + 1 < prof.size(); ++k) {
    const Corner lo = prof[k], hi = prof[k + 1];
    const Vec3 lb{-lo.x, -yt, lo.z}, rb{lo.x, -yt, lo.z}, rt{hi.x, -yt, hi.z}, lt{-hi.x, -yt, hi.z};
    const Vec3 dy{0, 2 * yt, 0};
    // Front plate (y = -t/2): normal +y = z x x.
    front.quad_grid(lb, lt, rt, rb, nv[k], nu);
    // Back plate (y = +t/2): normal -y = x x z.
    back.quad_grid(lb + dy, rb + dy, rt + dy, lt + dy, nu, nv[k]);
    // Right wall: normal (up the profile) x (+y), towards -x.
    right.quad_grid(rb, rt, rt + dy, rb + dy, nv[k], nt);
    // Left wall: normal (+y) x (up the profile), towards +x.
    left.quad_grid(lb, lb + dy, lt + dy, lt, nt, nv[k]);
  }
  // Gate in the outlet slot (z = 0): normal +z = x x y.
  gate.quad_grid({-xo, -yt, 0}, {xo, -yt, 0}, {xo, yt, 0}, {-xo, yt, 0}, nu, nt);

  Device d;
  d.name = "wedge_hopper";
  d.walls.push_back({"left", left.take(), "body", {}, {}, {}});
  d.walls.push_back({"right", right.take(), "body", {}, {}, {}});
  d.walls.push_back({"front", front.take(), "body", {}, {}, {}});
  d.walls.push_back({"back", back.take(), "body", {}, {}, {}});
  d.walls.push_back({"gate", gate.take(), "gate", {}, {}, {}});
  d.fill.is_box = true;
  d.fill.lo = {-xu, -yt, z_wedge_top};
  d.fill.hi = {xu, yt, z_top};
  d.outlet = OutletPlane{{0, 0, 0}, {0, 0, -1}, p.outlet_width};
  const Opening top{"top", {{-xu, -yt, z_top}, {xu, -yt, z_top}, {xu, yt, z_top}, {-xu, yt, z_top}}};
  d.enclosures.push_back(
      {"hopper", {"left", "right", "front", "back", "gate"}, {top}, {0, 0, 0.5 * (z_wedge_top + z_top)}, true});
  return d;
}

std::vector<DeviceWall> walls(const WedgeHopper& p) { return build(p).walls; }

}  // namespace demix::devices
