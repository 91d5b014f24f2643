// Walls and motions of a scenario file (docs/scenario.md, sections [[wall]] and motion).
#include <cmath>
#include <filesystem>
#include <numbers>

#include "fmt/format.h"
#include "io/stl.hpp"
#include "scenario/parse_parts.hpp"

namespace demix::parse {

int species_ref(const TomlReader& t, const std::string& key, const MaterialTable& m) {
  const std::string name = t.string(key);
  const int i = m.find(name);
  if (i < 0) {
    std::vector<std::string> names;
    for (int k = 0; k < m.count(); ++k) names.push_back(m.species(k).name);
    t.fail(key, fmt::format("no species named \"{}\"; defined species are: {}", name,
                            names.empty() ? std::string("(none)") : fmt::format("{}", fmt::join(names, ", "))));
  }
  return i;
}

// A direction: required when there is no sensible default (fallback zero).
static Vec3 unit(const TomlReader& t, const std::string& key, Vec3 fallback) {
  const Vec3 v = norm(fallback) == 0 ? t.vec3(key) : t.vec3(key, fallback);
  if (norm(v) == 0) t.fail(key, "must be a non-zero vector");
  return normalized(v);
}

Motion motion(const TomlReader& t, Vec3 default_pivot) {
  Motion m;
  const std::string type =
      t.choice("type", {"fixed", "translation", "rotation", "vibration", "conveyor"}, "");
  if (type == "fixed") {
    m.type = MotionType::Fixed;
  } else if (type == "translation") {
    m.type = MotionType::Translation;
    m.velocity = t.vec3("velocity");
  } else if (type == "rotation") {
    m.type = MotionType::Rotation;
    m.axis = unit(t, "axis", {0, 0, 1});
    m.pivot = t.vec3("point", default_pivot);
    const bool has_omega = t.has("omega"), has_rpm = t.has("rpm");
    if (has_omega == has_rpm) t.fail_here("give exactly one of 'omega' (rad/s) or 'rpm'");
    m.omega = has_omega ? t.number("omega") : t.number("rpm") * 2 * std::numbers::pi / 60;
  } else if (type == "vibration") {
    m.type = MotionType::Vibration;
    m.axis = unit(t, "direction", {0, 0, 1});
    m.frequency = t.number("frequency");
    t.positive("frequency", m.frequency);
    const bool has_a = t.has("amplitude"), has_g = t.has("gamma");
    if (has_a == has_g) t.fail_here("give exactly one of 'amplitude' (m) or 'gamma' (= 4 pi^2 A f^2 / g)");
    if (has_a) {
      m.amplitude = t.number("amplitude");
      t.non_negative("amplitude", m.amplitude);
    } else {
      const double gamma = t.number("gamma");
      t.non_negative("gamma", gamma);
      const double g = t.number("g", 9.81);
      t.positive("g", g);
      m.amplitude = Motion::amplitude_from_gamma(gamma, m.frequency, g);
    }
  } else {
    m.type = MotionType::Conveyor;
    m.velocity = t.vec3("velocity");
  }
  t.finish();
  return m;
}

// A mesh wall from an STL file (ASCII or binary), with a unit scale and a
// rotation and translation applied in that order.
static void mesh_wall(const TomlReader& t, Wall& w, Vec3& pivot, std::vector<std::string>& warnings) {
  namespace fs = std::filesystem;
  const std::string file = t.string("file");
  const fs::path base = fs::path(t.file()).parent_path();
  const std::string path = fs::path(file).is_absolute() ? file : (base / file).lexically_normal().string();
  if (!fs::exists(path)) t.fail("file", fmt::format("STL file \"{}\" does not exist", path));
  StlTransform tr;
  tr.scale = t.number("scale", 1.0);
  t.positive("scale", tr.scale);
  if (auto rot = t.table("rotate")) {
    tr.rotate_axis = rot->vec3("axis");
    if (norm(tr.rotate_axis) == 0) rot->fail("axis", "must be a non-zero vector");
    tr.rotate_degrees = rot->number("degrees");
    rot->finish();
  }
  tr.translate = t.vec3("translate", {});
  StlReadResult r = read_stl(path, tr);
  if (r.mesh.triangles.empty()) t.fail("file", fmt::format("STL file \"{}\" holds no usable triangle", path));
  for (const auto& wmsg : r.warnings) warnings.push_back(fmt::format("wall '{}': {}", w.name, wmsg));
  w.mesh = std::make_shared<const MeshSurface>(std::move(r.mesh));
  pivot = (w.mesh->lo() + w.mesh->hi()) * 0.5;
}

Wall wall(const TomlReader& t, const MaterialTable& m, std::vector<std::string>& warnings) {
  Wall w;
  w.name = t.string("name");
  w.species = species_ref(t, "species", m);
  const std::string type = t.choice("type", {"plane", "rectangle", "disk", "cylinder", "cone", "box", "mesh"}, "");
  Vec3 pivot;
  if (type == "mesh") {
    mesh_wall(t, w, pivot, warnings);
  } else if (type == "plane") {
    pivot = t.vec3("point");
    w.primitives.push_back(make_plane(pivot, unit(t, "normal", {})));
  } else if (type == "rectangle") {
    pivot = t.vec3("center");
    const Vec3 n = unit(t, "normal", {});
    const Vec3 u = unit(t, "u", any_perpendicular(n));
    if (std::fabs(dot(u, n)) > 0.999) t.fail("u", "must not be parallel to the normal");
    const std::vector<double> size = t.numbers("size");
    if (size.size() != 2 || !(size[0] > 0) || !(size[1] > 0))
      t.fail("size", "expected two positive lengths [along u, across u] in m");
    w.primitives.push_back(make_rectangle(pivot, n, u, size[0] / 2, size[1] / 2));
  } else if (type == "disk") {
    pivot = t.vec3("center");
    const double r = t.number("radius");
    t.positive("radius", r);
    w.primitives.push_back(make_disk(pivot, unit(t, "normal", {}), r));
  } else if (type == "cylinder") {
    pivot = t.vec3("base");
    const Vec3 axis = unit(t, "axis", {0, 0, 1});
    const double r = t.number("radius");
    t.positive("radius", r);
    const double len = t.number("length", 0);
    t.non_negative("length", len);
    const bool inside = t.boolean("inside", true);
    w.primitives.push_back(make_cylinder(pivot, axis, r, len > 0 ? 0 : -1e300, len > 0 ? len : 1e300, inside));
  } else if (type == "cone") {
    pivot = t.vec3("base");
    const Vec3 axis = unit(t, "axis", {0, 0, 1});
    const double r0 = t.number("radius_base"), r1 = t.number("radius_top"), h = t.number("height");
    t.non_negative("radius_base", r0);
    t.non_negative("radius_top", r1);
    t.positive("height", h);
    if (r0 == 0 && r1 == 0) t.fail("radius_top", "a cone needs a non-zero radius at one end at least");
    w.primitives.push_back(make_cone(pivot, axis, 0, r0, h, r1));
  } else {
    const Vec3 lo = t.vec3("min"), hi = t.vec3("max");
    for (int d = 0; d < 3; ++d)
      if (!(hi[d] > lo[d])) t.fail("max", "must be larger than 'min' in every coordinate");
    std::vector<std::string> open;
    if (t.has("open")) open = t.strings("open");
    for (const auto& f : open)
      if (f != "-x" && f != "+x" && f != "-y" && f != "+y" && f != "-z" && f != "+z")
        t.fail("open", fmt::format("\"{}\" is not a face; faces are -x, +x, -y, +y, -z, +z", f));
    pivot = (lo + hi) * 0.5;
    w.primitives = make_box(lo, hi, open);
  }
  w.motion.pivot = pivot;
  if (auto mt = t.table("motion")) {
    w.motion = motion(*mt, pivot);
    if (w.motion.type != MotionType::Rotation) w.motion.pivot = pivot;
  }
  w.active = t.boolean("active", true);
  t.finish();
  return w;
}

}  // namespace demix::parse
