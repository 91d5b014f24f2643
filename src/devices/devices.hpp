#pragma once
// Built-in parametric devices (SPEC section 3), so the five studies need no CAD.
//
// Each device is a plain parameter struct (SI units: metres, degrees where the
// name says _deg) and `build()` returns its walls as triangle meshes together
// with where to fill it, where its outlet is, and which walls enclose which
// particle region. `walls()` returns the walls only.
//
// Normals: every triangle's normal (b - a) x (c - a) points INTO the region
// where particles live (devices/mesh_builder.hpp). Vertices are shared within
// each wall, and where two walls meet (a gate in its outlet, a cap on its
// cylinder) they meet along the same vertices, so the union of an enclosure's
// walls is watertight except at its listed openings.
//
// Roles of the walls:
//   "body"      fixed walls;
//   "gate"      a wall a stage removes or slides away (closes an outlet);
//   "belt"      a conveyor surface; `belt_direction` is its tangential direction
//               of motion (unit);
//   "rotor"     the drum's parts, rotating together about `axis` through
//               `axis_point` (unit axis; rotation speed is the scenario's);
//   "container" the vibrated cylinder (the scenario moves it).
//
// Coordinates: z is up (gravity along -z). Each device's section in
// docs/devices.md gives its origin; translate() moves a whole device.
//
// Study 000's lengths (its Fig. 2 gives L1 = 14, L2 = 220, L3 = 28, L4 = 200 mm
// and theta = 50 degrees without saying which is which). demix reads them as
//   L2 = 220 mm  width of the vertical upper section,
//   L4 = 200 mm  height of the vertical upper section,
//   L3 =  28 mm  outlet width (4.7 large or 9.3 small diameters; 3 and 6 mm
//                spheres discharge; L1 = 14 mm = 2.3 large diameters as an
//                outlet would arch at once),
//   L1 =  14 mm  height of a short vertical throat of width L3 below the
//                inclined walls,
//   theta = 50 degrees: inclined walls from the horizontal.
// The thickness (front to back plate) is not given; the default 40 mm
// (6.7 large diameters) keeps the flow quasi-2D (0.18 of the width) while
// no arch can span the depth. Setting thickness = 0.014 and throat_height = 0
// gives the other plausible reading (L1 as the depth).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec3.hpp"
#include "fill/region.hpp"
#include "walls/triangle_mesh.hpp"

namespace demix::devices {

// Resolution of the tessellation.
struct Tessellation {
  int segments = 96;      // facets around a full circle (a 96-gon's chord sits 5.4e-4 R inside the circle)
  double max_edge = 0.02; // m; flat faces and long bands are split so no edge exceeds this (<= 0: no split)
};

struct DeviceWall {
  std::string name;
  TriangleMesh mesh;
  std::string role;        // "body", "gate", "belt", "rotor" or "container"
  Vec3 belt_direction{};   // belt only: unit tangential direction of motion
  Vec3 axis_point{};       // rotor only: a point on the rotation axis
  Vec3 axis{};             // rotor only: unit rotation axis
};

// A region to fill: a box (lo, hi) or a cylinder (base = centre of its bottom
// face, unit axis, radius, height).
struct FillRegion {
  bool is_box = true;
  Vec3 lo, hi;
  Vec3 base, axis{0, 0, 1};
  double radius = 0, height = 0;

  Vec3 centre() const;
  Region to_region() const;  // the insertion region (fill/region.hpp)
};

// An outlet: a point at its centre in the outlet plane and the unit normal
// pointing out of the device (the direction of discharge), and its size
// (diameter of a round outlet, width of a slot or a square).
struct OutletPlane {
  Vec3 point, normal;
  double size = 0;
};

// An intended opening of an enclosure: a closed planar polygon (ordered, not
// repeated) whose sides carry the walls' boundary edges there.
struct Opening {
  std::string name;
  std::vector<Vec3> rim;
};

// Walls that together enclose one particle region, apart from its openings.
// particles_inside = false marks a solid (a lifter) with particles outside.
struct Enclosure {
  std::string name;
  std::vector<std::string> walls;
  std::vector<Opening> openings;
  Vec3 interior_point;  // a point inside the enclosed region (inside the solid)
  bool particles_inside = true;
};

struct Device {
  std::string name;
  std::vector<DeviceWall> walls;
  FillRegion fill;                  // where the initial bed is inserted
  std::optional<FillRegion> feed;   // a feed region above the device (silo)
  std::optional<OutletPlane> outlet;
  std::vector<Enclosure> enclosures;

  const DeviceWall* wall(std::string_view name) const;  // nullptr when absent
};

// Move every wall, region, axis point, outlet and opening by `offset`.
void translate(Device& device, const Vec3& offset);

// ---------------------------------------------------------------- study 000
// Quasi-2D wedge hopper. Origin: centre of the outlet slot (x across the
// width, y through the thickness, z up). Profile from the bottom: throat
// |x| <= outlet_width/2 for 0 <= z <= throat_height; inclined walls at
// wall_angle_deg from the horizontal up to |x| = upper_width/2; vertical walls
// for upper_height more. Front and back plates at y = +-thickness/2. Top open.
// Walls: "left", "right" (throat, inclined and vertical parts of one side),
// "front", "back" (body), "gate" (the outlet slot at z = 0, normal +z).
struct WedgeHopper {
  double upper_width = 0.220;    // m, L2
  double upper_height = 0.200;   // m, L4
  double outlet_width = 0.028;   // m, L3
  double throat_height = 0.014;  // m, L1 (0: no throat)
  double wall_angle_deg = 50;    // theta, from the horizontal
  double thickness = 0.040;      // m, front to back plate (not in the study)
  Tessellation mesh{96, 0.01};
};
Device build(const WedgeHopper& p);
std::vector<DeviceWall> walls(const WedgeHopper& p);
double wedge_height(const WedgeHopper& p);  // height of the inclined section, m

// ---------------------------------------------------------------- study 001
// Silo on a belt conveyor. Origin: centre of the outlet (z = 0 is the outlet
// plane), axis z. Flat: cylinder from z = 0 to height over an annular floor
// with a central outlet. Conical: a cone (half-angle from the vertical) from
// the outlet up to the cylinder, which then rises `height`. Top open; the feed
// region sits above it. Walls: "cylinder", "floor" or "cone" (body), "gate"
// (disk in the outlet, normal +z), "belt" (rectangle belt_gap below the outlet,
// normal +z, moving along belt_direction).
struct Silo {
  enum class Bottom { Flat, Conical };
  Bottom bottom = Bottom::Conical;
  double diameter = 0.30;              // m, inner diameter of the cylinder
  double height = 0.60;                // m, cylindrical section
  double outlet_diameter = 0.04;       // m
  double hopper_half_angle_deg = 30;   // conical: from the vertical
  double belt_gap = 0.03;              // m, outlet plane to belt surface
  double belt_length = 0.60;           // m, along belt_direction
  double belt_upstream = 0.10;         // m, of belt_length, behind the outlet centre
  double belt_width = 0.15;            // m
  Vec3 belt_direction{1, 0, 0};        // horizontal unit vector
  double feed_diameter = 0.05;         // m, feed region (cylinder) on the axis
  double feed_height = 0.05;           // m
  double feed_gap = 0.05;              // m, top rim to the feed region's bottom
  Tessellation mesh{};
};
Device build(const Silo& p);
std::vector<DeviceWall> walls(const Silo& p);

// ---------------------------------------------------------------- study 002
// Rotating drum. Origin: centre of the drum; axis y (horizontal). Walls:
// "shell" (cylinder, radius), "cap_minus" and "cap_plus" (end caps at
// y = -+length/2) and "lifter_0".. (rectangular ridges on the inner wall,
// lifter_height radially inwards, lifter_width wide, along the whole length;
// each a closed prism embedded in the shell and through the caps). All role
// "rotor" with axis_point = origin, axis = +y.
struct Drum {
  double radius = 0.05;           // m, inner radius R
  double length = 0.05;           // m, between the end caps
  int lifters = 0;                // number of ridges (0: smooth wall)
  double lifter_height = 0.003;   // m, radial
  double lifter_width = 0.003;    // m, tangential
  double lifter_phase_deg = 0;    // angle of lifter_0 from +z about +y
  Tessellation mesh{};
};
Device build(const Drum& p);
std::vector<DeviceWall> walls(const Drum& p);
// Froude number Fr = omega^2 R / g (study 002). omega in rad/s, speeds in rpm.
double rpm_from_froude(double froude, double radius, double g = 9.81);
double froude_from_rpm(double rpm, double radius, double g = 9.81);
double omega_from_rpm(double rpm);  // rad/s

// ---------------------------------------------------------------- study 003
// Hopper, chute and receiving bin. Origin: centre of the hopper outlet, axis
// z. Hopper: conical (round) or pyramidal (square) converging section at
// half-angle from the vertical, from the outlet up to the vertical section of
// width top_width, upper_height high; top open. The chute: a half-cylinder
// trough (radius chute_radius, axis in the x-z plane descending along +x at
// chute_inclination_deg), closed at its upper end by a half-disk; its axis
// passes chute_drop below the outlet centre, chute_upstream down the axis from
// the upper end. The bin: an open box (bin_length along x, bin_width along y,
// bin_height), its floor bin_drop below the chute's lower end on the axis, its
// centre bin_offset along x beyond it. Walls: "hopper" (body), "gate" (outlet,
// normal +z), "chute" (body), "bin" (body).
struct HopperChuteBin {
  enum class Shape { Conical, Pyramidal };
  Shape hopper_shape = Shape::Conical;
  double top_width = 0.30;              // m, diameter (conical) or side (pyramidal)
  double upper_height = 0.20;           // m, vertical section
  double outlet_width = 0.10;           // m, diameter or side
  double hopper_half_angle_deg = 45;    // from the vertical (core flow)
  double chute_radius = 0.10;           // m
  double chute_length = 1.00;           // m, along the axis
  double chute_inclination_deg = 30;    // from the horizontal
  double chute_drop = 0.15;             // m, outlet plane to the chute axis below it
  double chute_upstream = 0.10;         // m, upper end to the point below the outlet
  double bin_length = 0.80;             // m, x
  double bin_width = 0.60;              // m, y
  double bin_height = 0.30;             // m
  double bin_drop = 0.50;               // m, chute axis at its lower end to the bin floor
  double bin_offset = 0.30;             // m, chute lower end to the bin centre, along x
  Tessellation mesh{96, 0.03};
};
Device build(const HopperChuteBin& p);
std::vector<DeviceWall> walls(const HopperChuteBin& p);
Vec3 chute_direction(const HopperChuteBin& p);  // unit, down the chute
Vec3 chute_start(const HopperChuteBin& p);      // axis point at the upper end

// ---------------------------------------------------------------- study 004
// Vibrated cylindrical container. Origin: centre of the floor, axis z. Walls:
// "container" (side wall and floor as one mesh, role "container"). Top open.
struct VibratedCylinder {
  double inner_diameter = 0.150;  // m
  double height = 0.25;           // m (study 004: bed ~ 20 d = 0.1 m; room for expansion)
  Tessellation mesh{};
};
Device build(const VibratedCylinder& p);
std::vector<DeviceWall> walls(const VibratedCylinder& p);

}  // namespace demix::devices
