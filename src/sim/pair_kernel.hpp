#pragma once
// One particle-particle contact: geometry from the two particles' state, then
// the contact law. Shared by the serial and the threaded pair loops so both
// compute exactly the same numbers.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "contact/contact_law.hpp"
#include "state/particles.hpp"

namespace demix {

// Returns false, and forgets the pair's history, when i and j do not touch.
[[gnu::always_inline]] inline bool pair_contact(const Particles& p, const MaterialTable& materials, std::size_t i,
                                                std::size_t j, ContactHistory& hist, std::uint8_t& touching,
                                                double history_dt, ContactResult& out, double& overlap_ratio) {
  const Vec3 d = p.x[i] - p.x[j];
  const double ri = p.radius[i], rj = p.radius[j];
  const double rsum = ri + rj;
  const double dist2 = norm2(d);
  if (dist2 >= rsum * rsum) {
    if (touching) {  // the contact ended: forget its history
      hist = ContactHistory{};
      touching = 0;
    }
    return false;
  }
  touching = 1;
  const double dist = std::sqrt(dist2);
  ContactGeometry g;
  g.normal = d * (1.0 / dist);
  g.overlap = rsum - dist;
  const double mi = p.mass[i], mj = p.mass[j];
  // R* = ri rj / (ri + rj) and m* = mi mj / (mi + mj) with one division.
  const double inv = 1.0 / (rsum * (mi + mj));
  g.r_eff = ri * rj * (mi + mj) * inv;
  g.m_eff = mi * mj * rsum * inv;
  // The contact point is the middle of the overlap, at r - delta/2 from each
  // centre (as LAMMPS pair granular): one point for both bodies, so the
  // tangential force's torques conserve angular momentum.
  g.arm_i = ri - 0.5 * g.overlap;
  g.arm_j = rj - 0.5 * g.overlap;
  const PairParams& params = materials.pair(p.species[i], p.species[j]);
  g.inertia_roll = 0;
  if (params.rolling == RollingLaw::Epsd) {  // only model C needs it
    const double ii = p.inertia[i] + mi * ri * ri, ij = p.inertia[j] + mj * rj * rj;
    g.inertia_roll = ii * ij / (ii + ij);
  }
  // Contact-point velocities: v_i + w_i x (-arm_i n) minus v_j + w_j x (arm_j n).
  g.v_rel = p.v[i] - p.v[j] - cross(p.omega[i] * g.arm_i + p.omega[j] * g.arm_j, g.normal);
  g.omega_rel = p.omega[i] - p.omega[j];
  out = evaluate_contact(params, g, hist, history_dt);
  overlap_ratio = g.overlap / std::min(ri, rj);
  return true;
}

}  // namespace demix
