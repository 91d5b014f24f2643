// Study 004: a cylindrical container, 150 mm inner diameter, flat floor,
// open top; the scenario vibrates it vertically (Z = A sin(2 pi f t)).
#include <cmath>
#include <numbers>

#include "devices/devices.hpp"
#include "devices/mesh_builder.hpp"

namespace demix::devices {

Device build(const VibratedCylinder& p) {
  const char* me = "vibrated cylinder";
  check_parameter(p.inner_diameter > 0, me, "inner_diameter must be > 0");
  check_parameter(p.height > 0, me, "height must be > 0");
  check_parameter(p.mesh.segments >= 8, me, "mesh.segments must be >= 8");

  const double r = 0.5 * p.inner_diameter;
  const int n = p.mesh.segments;
  const Frame f;  // origin at the floor centre, axis +z
  const Loop bottom = circle(f, r, 0, n), top = circle(f, r, p.height, n);

  MeshBuilder b;
  band(b, bottom, top, divisions(p.height, p.mesh.max_edge), true, Radial::Inward);
  cap(b, bottom, f.origin, divisions(r, p.mesh.max_edge), true, Axial::Plus);

  Device d;
  d.name = "vibrated_cylinder";
  d.walls.push_back({"container", b.take(), "container", {}, {}, {}});
  // Vertices lie on the nominal circle, so the facets sit up to
  // r (1 - cos(pi/n)) inside it: the fill region keeps to the inscribed radius.
  d.fill.is_box = false;
  d.fill.base = f.origin;
  d.fill.axis = f.axis;
  d.fill.radius = r * std::cos(std::numbers::pi / n);
  d.fill.height = p.height;
  d.enclosures.push_back({"container", {"container"}, {{"top", top}}, f.at(0, 0, 0.5 * p.height), true});
  return d;
}

std::vector<DeviceWall> walls(const VibratedCylinder& p) { return build(p).walls; }

}  // namespace demix::devices
