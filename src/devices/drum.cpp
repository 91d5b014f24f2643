// Study 002: a rotating drum (horizontal axis) with end caps and optional
// lifter ridges; every part is a "rotor" turning about the same axis.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "devices/devices.hpp"
#include "devices/mesh_builder.hpp"

namespace demix::devices {

double omega_from_rpm(double rpm) { return rpm * 2 * std::numbers::pi / 60; }

double froude_from_rpm(double rpm, double radius, double g) {
  const double w = omega_from_rpm(rpm);
  return w * w * radius / g;
}

double rpm_from_froude(double froude, double radius, double g) {
  return std::sqrt(froude * g / radius) * 60 / (2 * std::numbers::pi);
}

Device build(const Drum& p) {
  const char* me = "drum";
  check_parameter(p.radius > 0 && p.length > 0, me, "radius and length must be > 0");
  check_parameter(p.mesh.segments >= 8, me, "mesh.segments must be >= 8");
  check_parameter(p.lifters >= 0, me, "lifters must be >= 0");
  if (p.lifters > 0) {
    check_parameter(p.lifter_height > 0 && p.lifter_height < 0.5 * p.radius, me,
                    "lifter_height must lie in (0, radius/2)");
    check_parameter(p.lifter_width > 0 && p.lifters * p.lifter_width < std::numbers::pi * p.radius, me,
                    "lifter_width must be > 0 and the lifters may cover at most half the circumference");
  }

  const int n = p.mesh.segments;
  const double e = p.mesh.max_edge, r = p.radius, hl = 0.5 * p.length;
  // Axis +y; angles from +z towards +x (e1 x e2 = z x x = y).
  Frame f;
  f.e1 = {0, 0, 1};
  f.e2 = {1, 0, 0};
  f.axis = {0, 1, 0};
  const Loop minus = circle(f, r, -hl, n), plus = circle(f, r, hl, n);

  MeshBuilder shell, cap_minus, cap_plus;
  band(shell, minus, plus, divisions(p.length, e), true, Radial::Inward);
  cap(cap_minus, minus, f.at(0, 0, -hl), divisions(r, e), true, Axial::Plus);
  cap(cap_plus, plus, f.at(0, 0, hl), divisions(r, e), true, Axial::Minus);

  Device d;
  d.name = "drum";
  auto rotor = [&](std::string name, TriangleMesh mesh) {
    d.walls.push_back({std::move(name), std::move(mesh), "rotor", {}, f.origin, f.axis});
  };
  rotor("shell", shell.take());
  rotor("cap_minus", cap_minus.take());
  rotor("cap_plus", cap_plus.take());
  d.enclosures.push_back({"drum", {"shell", "cap_minus", "cap_plus"}, {}, f.origin, true});

  // Lifters: closed prisms, normals outwards. Each reaches `embed` into the
  // shell (outside the circle, so no gap under it whatever the facets) and
  // through both caps (so its end faces lie where no particle goes).
  const double embed = 0.5 * std::max(p.lifter_height, p.lifter_width);
  for (int k = 0; k < p.lifters; ++k) {
    const double phi = p.lifter_phase_deg * std::numbers::pi / 180 + 2 * std::numbers::pi * k / p.lifters;
    const Vec3 er = f.e1 * std::cos(phi) + f.e2 * std::sin(phi);
    const Vec3 et = f.e2 * std::cos(phi) - f.e1 * std::sin(phi);  // er x et = axis
    const Vec3 lo{r - p.lifter_height, -0.5 * p.lifter_width, -hl - embed};
    const Vec3 hi{r + embed, 0.5 * p.lifter_width, hl + embed};
    MeshBuilder local;
    box(local, lo, hi, {}, false, e);
    TriangleMesh m = local.take();
    for (auto& v : m.vertices) v = er * v.x + et * v.y + f.axis * v.z;  // rotation: orientation kept
    const std::string name = "lifter_" + std::to_string(k);
    rotor(name, std::move(m));
    const Vec3 c = (lo + hi) * 0.5;
    d.enclosures.push_back({name, {name}, {}, er * c.x + et * c.y + f.axis * c.z, false});
  }

  const double clear = p.lifters > 0 ? r - p.lifter_height : r;
  d.fill.is_box = false;
  d.fill.base = f.at(0, 0, -hl);
  d.fill.axis = f.axis;
  d.fill.radius = clear * std::cos(std::numbers::pi / n);
  d.fill.height = p.length;
  return d;
}

std::vector<DeviceWall> walls(const Drum& p) { return build(p).walls; }

}  // namespace demix::devices
