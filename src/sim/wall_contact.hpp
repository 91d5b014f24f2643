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

// `normal`, `point` in the wall's local frame; `cp` returns the world contact point.
[[gnu::always_inline]] inline ContactGeometry wall_geometry(const WallPoseView& w, const Particles& p, std::size_t i,
                                                            Vec3 normal, Vec3 point, double overlap, Vec3& cp) {
  const double ri = p.radius[i];
  ContactGeometry g;
  g.normal = w.identity ? normal : w.wall.dir_to_world(normal);
  g.overlap = overlap;
  g.r_eff = ri;
  g.m_eff = p.mass[i];
  // Lever arm R, the rigid-body convention of LAMMPS and LIGGGHTS wall
  // contacts, which the analytic rolling and oblique-impact results assume;
  // a wall absorbs angular momentum anyway.
  g.arm_i = ri;
  g.arm_j = 0;
  g.inertia_roll = p.inertia[i] + p.mass[i] * ri * ri;
  cp = w.identity ? point : w.wall.to_world(point);
  // Wall material velocity at the contact point; a conveyor's surface speed
  // counts only in the tangent plane.
  const Pose& pose = w.wall.pose;
  const Vec3 vw = pose.velocity + cross(pose.angular_velocity, cp - w.ref) + (w.sv - g.normal * dot(w.sv, g.normal));
  g.v_rel = p.v[i] - cross(p.omega[i] * g.arm_i, g.normal) - vw;
  g.omega_rel = p.omega[i] - pose.angular_velocity;
  return g;
}

}  // namespace demix
