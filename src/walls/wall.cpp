#include "walls/wall.hpp"

#include <algorithm>
#include <cmath>

namespace demix {
namespace {

std::optional<WallContact> from_closest_point(const Vec3& x, double r, const Vec3& cp) {
  const Vec3 d = x - cp;
  const double dist2 = norm2(d);
  if (dist2 >= r * r || dist2 == 0) return std::nullopt;
  const double dist = std::sqrt(dist2);
  return WallContact{d / dist, r - dist, cp};
}

}  // namespace

std::optional<WallContact> touch(const Primitive& p, const Vec3& x, double r) {
  switch (p.kind) {
    case PrimitiveKind::Plane: {
      const double d = dot(x - p.point, p.normal);
      if (d >= r) return std::nullopt;
      return WallContact{p.normal, r - d, x - p.normal * d};
    }
    case PrimitiveKind::BoxFace: {
      const Vec3 rel = x - p.point;
      const double d = dot(rel, p.normal);
      if (d >= r) return std::nullopt;
      if (std::fabs(dot(rel, p.u)) > p.half_u + r || std::fabs(dot(rel, p.v)) > p.half_v + r) return std::nullopt;
      return WallContact{p.normal, r - d, x - p.normal * d};
    }
    case PrimitiveKind::Rectangle: {
      const Vec3 rel = x - p.point;
      const double a = std::clamp(dot(rel, p.u), -p.half_u, p.half_u);
      const double b = std::clamp(dot(rel, p.v), -p.half_v, p.half_v);
      return from_closest_point(x, r, p.point + p.u * a + p.v * b);
    }
    case PrimitiveKind::Disk: {
      const Vec3 rel = x - p.point;
      Vec3 inplane = rel - p.normal * dot(rel, p.normal);
      const double rho = norm(inplane);
      if (rho > p.radius) inplane *= p.radius / rho;
      return from_closest_point(x, r, p.point + inplane);
    }
    case PrimitiveKind::Cylinder: {
      const Vec3 rel = x - p.point;
      const double s = dot(rel, p.normal);
      if (s < p.s_min || s > p.s_max) return std::nullopt;
      const Vec3 radial = rel - p.normal * s;
      const double rho = norm(radial);
      if (rho == 0) return std::nullopt;
      const Vec3 e = radial / rho;
      const double gap = p.inside ? p.radius - rho : rho - p.radius;
      if (gap >= r) return std::nullopt;
      const Vec3 n = p.inside ? -e : e;
      return WallContact{n, r - gap, p.point + p.normal * s + e * p.radius};
    }
    case PrimitiveKind::Cone: {
      // Work in the meridional half-plane (s, rho) of the particle centre.
      const Vec3 rel = x - p.point;
      const double s = dot(rel, p.normal);
      const Vec3 radial = rel - p.normal * s;
      const double rho = norm(radial);
      const Vec3 e = rho > 0 ? radial / rho : any_perpendicular(p.normal);
      const double ds = p.s1 - p.s0, dr = p.r1 - p.r0;
      const double len2 = ds * ds + dr * dr;
      const double t = ((s - p.s0) * ds + (rho - p.r0) * dr) / len2;
      if (t >= 0 && t <= 1) {
        // Inward normal of the generator line, pointing towards the axis.
        const double len = std::sqrt(len2);
        const double ns = dr / len, nr = -ds / len;  // perpendicular to (ds, dr)
        const double sign = nr > 0 ? -1.0 : 1.0;     // inward: towards the axis (decreasing rho)
        const double nsi = ns * sign, nri = nr * sign;
        const double d = (s - p.s0) * nsi + (rho - p.r0) * nri;  // signed distance, + inside
        if (d >= r) return std::nullopt;
        const Vec3 n = p.normal * nsi + e * nri;
        const Vec3 cp = x - n * d;
        return WallContact{n, r - d, cp};
      }
      const double tc = std::clamp(t, 0.0, 1.0);
      const Vec3 cp = p.point + p.normal * (p.s0 + tc * ds) + e * (p.r0 + tc * dr);
      return from_closest_point(x, r, cp);
    }
  }
  return std::nullopt;
}

Vec3 Wall::dir_to_world(const Vec3& d) const {
  if (pose.angle == 0) return d;
  double co, si;
  angle_trig(co, si);
  return rotate(d, motion.axis, co, si);
}

Vec3 Wall::to_world(const Vec3& p) const {
  const Vec3 c = motion.pivot;
  return c + pose.displacement + dir_to_world(p - c);
}

void Wall::bake_pose() {
  for (Primitive& p : primitives) {
    p.point = to_world(p.point);
    p.normal = dir_to_world(p.normal);
    p.u = dir_to_world(p.u);
    p.v = dir_to_world(p.v);
  }
  if (mesh) {
    TriangleMesh moved = mesh->mesh();
    for (Vec3& v : moved.vertices) v = to_world(v);
    mesh = std::make_shared<const MeshSurface>(std::move(moved));
  }
  motion.pivot = motion.pivot + pose.displacement;
  set_pose(Pose{});
}

Vec3 Wall::velocity_at(const Vec3& p) const {
  return pose.velocity + cross(pose.angular_velocity, p - reference_point()) + pose.surface_velocity;
}

Primitive make_plane(Vec3 point, Vec3 normal) {
  Primitive p;
  p.kind = PrimitiveKind::Plane;
  p.point = point;
  p.normal = normalized(normal);
  return p;
}

Primitive make_rectangle(Vec3 centre, Vec3 normal, Vec3 u, double half_u, double half_v) {
  Primitive p;
  p.kind = PrimitiveKind::Rectangle;
  p.point = centre;
  p.normal = normalized(normal);
  p.u = normalized(u - p.normal * dot(u, p.normal));
  p.v = cross(p.normal, p.u);
  p.half_u = half_u;
  p.half_v = half_v;
  return p;
}

Primitive make_disk(Vec3 centre, Vec3 normal, double radius) {
  Primitive p;
  p.kind = PrimitiveKind::Disk;
  p.point = centre;
  p.normal = normalized(normal);
  p.radius = radius;
  return p;
}

Primitive make_cylinder(Vec3 axis_point, Vec3 axis, double radius, double s_min, double s_max, bool inside) {
  Primitive p;
  p.kind = PrimitiveKind::Cylinder;
  p.point = axis_point;
  p.normal = normalized(axis);
  p.radius = radius;
  p.s_min = s_min;
  p.s_max = s_max;
  p.inside = inside;
  return p;
}

Primitive make_cone(Vec3 axis_point, Vec3 axis, double s0, double r0, double s1, double r1) {
  Primitive p;
  p.kind = PrimitiveKind::Cone;
  p.point = axis_point;
  p.normal = normalized(axis);
  p.s0 = s0;
  p.r0 = r0;
  p.s1 = s1;
  p.r1 = r1;
  return p;
}

std::vector<Primitive> make_box(Vec3 lo, Vec3 hi, const std::vector<std::string>& open) {
  std::vector<Primitive> out;
  const Vec3 c = (lo + hi) * 0.5;
  const Vec3 h = (hi - lo) * 0.5;
  const char* names[3] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const std::string name = std::string(side == 0 ? "-" : "+") + names[d];
      if (std::find(open.begin(), open.end(), name) != open.end()) continue;
      Primitive p;
      p.kind = PrimitiveKind::BoxFace;
      Vec3 n{};
      n[d] = side == 0 ? 1.0 : -1.0;  // inward
      p.normal = n;
      p.point = c;
      p.point[d] = side == 0 ? lo[d] : hi[d];
      const int a = (d + 1) % 3, b = (d + 2) % 3;
      Vec3 u{}, v{};
      u[a] = 1;
      v[b] = 1;
      p.u = u;
      p.v = v;
      p.half_u = h[a];
      p.half_v = h[b];
      out.push_back(p);
    }
  return out;
}

}  // namespace demix
