#pragma once
// The geometry of one contact, computed once and handed to the contact law.
// Convention: body i is a particle, body j another particle or a wall; the
// normal points from j to i, so a positive normal force pushes i away from j.
//
// Each type is a template over the component type T: double for one contact,
// Lanes (core/lanes.hpp) for a SIMD batch of contacts, one per lane.
#include "core/vec3.hpp"

namespace demix {

template <class T>
struct ContactGeometryT {
  Vec3T<T> normal;    // unit, from j towards i
  T overlap = 0;      // delta_n > 0
  T r_eff = 0;        // R* = R_i R_j / (R_i + R_j); R_i for a wall
  T m_eff = 0;        // m* = m_i m_j / (m_i + m_j); m_i for a wall
  T arm_i = 0;        // lever arm from centre of i to the contact point
  T arm_j = 0;        // same for j (0 for a wall)
  T inertia_roll = 0; // I_r of Ai et al. (2011) eq. 13, for rolling damping
  Vec3T<T> v_rel;     // velocity of i's contact point minus j's
  Vec3T<T> omega_rel; // omega_i - omega_j
};

// Per-contact memory carried across steps.
template <class T>
struct ContactHistoryT {
  Vec3T<T> tangential;  // accumulated tangential displacement (Mindlin spring)
  Vec3T<T> rolling;     // elastic rolling torque (Ai et al. model C)
};

template <class T>
struct ContactResultT {
  Vec3T<T> force;     // on i (j receives -force)
  Vec3T<T> torque_i;  // on i
  Vec3T<T> torque_j;  // on j
  T normal_force = 0; // signed scalar normal force
};

using ContactGeometry = ContactGeometryT<double>;
using ContactHistory = ContactHistoryT<double>;
using ContactResult = ContactResultT<double>;

}  // namespace demix
