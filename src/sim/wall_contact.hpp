#pragma once
// The geometry of one particle-wall contact, shared by the force loops
// (wall_forces.cpp) and the contact census (contact_census.cpp) so that both
// see the same contact.
#include "contact/contact_geometry.hpp"
#include "state/particles.hpp"
#include "walls/wall.hpp"

namespace demix {

// Where a wall is this step: `identity` when its pose is the rest pose, so
// local and world coordinates agree; `ref` its reference point; `sv` its
// conveyor surface velocity.
struct WallPoseView {
  const Wall& wall;
  bool identity;
  Vec3 ref, sv;
  explicit WallPoseView(const Wall& w)
      : wall(w),
        identity(w.pose.angle == 0 && w.pose.displacement == Vec3{}),
        ref(w.reference_point()),
        sv(w.pose.surface_velocity) {}
  Vec3 local(Vec3 x) const { return identity ? x : wall.to_local(x); }
};

// A particle against a wall, one contact per lane: what the wall's pose gave
// (world normal, wall velocity at the contact point) and the particle's state.
template <class T>
struct WallBodies {
  Vec3T<T> normal, wall_velocity, wall_omega;
  T overlap, radius, mass, inertia;
  Vec3T<T> v, omega;
};

// The rest of the geometry, on any lane type: one source for the one-contact
// path below and the batched wall loop (wall_batch.hpp), so both give the same bits.
template <class T>
[[gnu::always_inline]] inline ContactGeometryT<T> wall_body_geometry(const WallBodies<T>& b) {
  ContactGeometryT<T> g;
  g.normal = b.normal;
  g.overlap = b.overlap;
  g.r_eff = b.radius;
  g.m_eff = b.mass;
  // Lever arm R, the rigid-body convention of LAMMPS and LIGGGHTS wall
  // contacts, which the analytic rolling and oblique-impact results assume;
  // a wall absorbs angular momentum anyway.
  g.arm_i = b.radius;
  g.arm_j = 0.0;
  g.inertia_roll = b.inertia + b.mass * b.radius * b.radius;
  g.v_rel = b.v - cross(b.omega * g.arm_i, g.normal) - b.wall_velocity;
  g.omega_rel = b.omega - b.wall_omega;
  return g;
}

// The wall's side of a contact: world normal, world contact point `cp`, and
// the wall material's velocity there; a conveyor's surface speed counts only
// in the tangent plane. `normal`, `point` in the wall's local frame.
[[gnu::always_inline]] inline void wall_side(const WallPoseView& w, Vec3 normal, Vec3 point, Vec3& world_normal,
                                             Vec3& cp, Vec3& wall_velocity) {
  world_normal = w.identity ? normal : w.wall.dir_to_world(normal);
  cp = w.identity ? point : w.wall.to_world(point);
  const Pose& pose = w.wall.pose;
  wall_velocity = pose.velocity + cross(pose.angular_velocity, cp - w.ref) +
                  (w.sv - world_normal * dot(w.sv, world_normal));
}

// `normal`, `point` in the wall's local frame; `cp` returns the world contact point.
[[gnu::always_inline]] inline ContactGeometry wall_geometry(const WallPoseView& w, const Particles& p, std::size_t i,
                                                            Vec3 normal, Vec3 point, double overlap, Vec3& cp) {
  WallBodies<double> b;
  wall_side(w, normal, point, b.normal, cp, b.wall_velocity);
  b.wall_omega = w.wall.pose.angular_velocity;
  b.overlap = overlap;
  b.radius = p.radius[i];
  b.mass = p.mass[i];
  b.inertia = p.inertia[i];
  b.v = p.v[i];
  b.omega = p.omega[i];
  return wall_body_geometry(b);
}

}  // namespace demix
