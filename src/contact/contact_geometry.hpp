#pragma once
// The geometry of one contact, computed once and handed to the contact law.
// Convention: body i is a particle, body j another particle or a wall; the
// normal points from j to i, so a positive normal force pushes i away from j.
#include "core/vec3.hpp"

namespace demix {

struct ContactGeometry {
  Vec3 normal;       // unit, from j towards i
  double overlap;    // delta_n > 0
  double r_eff;      // R* = R_i R_j / (R_i + R_j); R_i for a wall
  double m_eff;      // m* = m_i m_j / (m_i + m_j); m_i for a wall
  double arm_i;      // lever arm from centre of i to the contact point
  double arm_j;      // same for j (0 for a wall)
  double inertia_roll;  // I_r of Ai et al. (2011) eq. 13, for rolling damping
  Vec3 v_rel;        // velocity of i's contact point minus j's
  Vec3 omega_rel;    // omega_i - omega_j
};

// Per-contact memory carried across steps.
struct ContactHistory {
  Vec3 tangential;  // accumulated tangential displacement (Mindlin spring)
  Vec3 rolling;     // elastic rolling torque (Ai et al. model C)
};

struct ContactResult {
  Vec3 force;      // on i (j receives -force)
  Vec3 torque_i;   // on i
  Vec3 torque_j;   // on j
  double normal_force;  // signed scalar normal force
};

}  // namespace demix
