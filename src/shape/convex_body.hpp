#pragma once
// Convex bodies as the superquadric contact kernels see them, in the world
// frame: each gives its centre (the point it is scaled about), its gauge g
// (g < 1 inside, g = 1 on the surface, g(c + s v) = s g(c + v)) with world
// gradient and Hessian, and its support function about the centre. Plain
// structs with inline members, so the solvers are templates with no virtual
// calls.
#include <cmath>

#include "core/mat3.hpp"
#include "core/quaternion.hpp"
#include "shape/superquadric.hpp"

namespace demix {

struct WorldGauge {
  double value = 0;
  Vec3 grad;
  Mat3 hess;
};

// A superquadric at a pose: rotation maps body vectors to the world.
struct PlacedSuperquadric {
  const Superquadric* shape = nullptr;
  Vec3 centre;
  Mat3 rotation = Mat3::identity();

  double bounding_radius() const { return shape->bounding_radius; }
  WorldGauge gauge_at(const Vec3& x) const {
    const GaugeDerivatives d = gauge_derivatives(*shape, transpose_times(rotation, x - centre));
    return {d.value, rotation * d.grad, rotation * d.hess * transpose(rotation)};
  }
  double gauge_value(const Vec3& x) const { return gauge(*shape, transpose_times(rotation, x - centre)); }
  // h0(u) = max over the body of u . (x - centre), and the point x reaching it.
  double support_about_centre(const Vec3& u) const { return support(*shape, transpose_times(rotation, u)); }
  Vec3 support_point_world(const Vec3& u) const {
    return centre + rotation * demix::support_point(*shape, transpose_times(rotation, u));
  }
  // Both at once: the same numbers as the two calls above, half the powers.
  double support_and_point_world(const Vec3& u, Vec3& point) const {
    Vec3 body;
    const double h = support_and_point(*shape, transpose_times(rotation, u), body);
    point = centre + rotation * body;
    return h;
  }
};

// A superquadric in its own body frame (centre 0, no rotation): the first
// body of a pair, in whose frame the pair solver works, so its gauge needs no
// rotation.
struct LocalSuperquadric {
  const Superquadric* shape = nullptr;
  Vec3 centre;  // always 0

  double bounding_radius() const { return shape->bounding_radius; }
  WorldGauge gauge_at(const Vec3& x) const {
    const GaugeDerivatives d = gauge_derivatives(*shape, x);
    return {d.value, d.grad, d.hess};
  }
  double gauge_value(const Vec3& x) const { return gauge(*shape, x); }
  double support_about_centre(const Vec3& u) const { return support(*shape, u); }
  Vec3 support_point_world(const Vec3& u) const { return demix::support_point(*shape, u); }
};

// Body b seen in the frame of superquadric a (for the pair solver).
inline PlacedSuperquadric in_frame_of(const PlacedSuperquadric& a, const PlacedSuperquadric& b) {
  return {b.shape, transpose_times(a.rotation, b.centre - a.centre), transpose(a.rotation) * b.rotation};
}

inline PlacedSuperquadric place(const Superquadric& s, const Vec3& centre, const Quaternion& orientation) {
  return {&s, centre, to_matrix(orientation)};
}

struct PlacedSphere {
  Vec3 centre;
  double radius = 0;

  double bounding_radius() const { return radius; }
  WorldGauge gauge_at(const Vec3& x) const {
    const Vec3 v = x - centre;
    const double l = norm(v);
    const Vec3 u = v / l;
    return {l / radius, u / radius, (Mat3::identity() - outer(u, u)) * (1 / (radius * l))};
  }
  double gauge_value(const Vec3& x) const { return norm(x - centre) / radius; }
  double support_about_centre(const Vec3& u) const { return radius * norm(u); }
  Vec3 support_point_world(const Vec3& u) const { return centre + normalized(u) * radius; }
};

// The solid infinite cylinder around an axis (a pillar seen from outside):
// g = distance from the axis / radius, homogeneous about any axis point.
// `centre` is the axis point the other body's centre projects to.
struct PlacedPillar {
  Vec3 centre;
  Vec3 axis;  // unit
  double radius = 0;

  double bounding_radius() const { return 1e300; }
  Vec3 radial(const Vec3& x) const {
    const Vec3 r = x - centre;
    return r - axis * dot(r, axis);
  }
  WorldGauge gauge_at(const Vec3& x) const {
    const Vec3 w = radial(x);
    const double rho = norm(w);
    const Vec3 e = w / rho;
    return {rho / radius, e / radius, (Mat3::identity() - outer(axis, axis) - outer(e, e)) * (1 / (radius * rho))};
  }
  double gauge_value(const Vec3& x) const { return norm(radial(x)) / radius; }
  // Infinite along the axis: a direction with an axial component has no
  // finite support (so no separating-axis test on it can succeed).
  double support_about_centre(const Vec3& u) const {
    const double along = dot(u, axis);
    if (std::fabs(along) > 1e-12 * norm(u)) return 1e300;
    return radius * norm(u - axis * along);
  }
  // The support set is a line along the axis; this is its point at the axial
  // position of `centre`.
  Vec3 support_point_world(const Vec3& u) const { return centre + normalized(u - axis * dot(u, axis)) * radius; }
};

inline PlacedSphere in_frame_of(const PlacedSuperquadric& a, const PlacedSphere& b) {
  return {transpose_times(a.rotation, b.centre - a.centre), b.radius};
}
inline PlacedPillar in_frame_of(const PlacedSuperquadric& a, const PlacedPillar& b) {
  return {transpose_times(a.rotation, b.centre - a.centre), transpose_times(a.rotation, b.axis), b.radius};
}

}  // namespace demix
