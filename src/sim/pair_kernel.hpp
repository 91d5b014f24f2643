#pragma once
// One particle-particle contact: geometry from the two particles' state, then
// the contact law. `pair_geometry` is a template over the lane type, so the
// batched pair loop (SIMD, pair_forces.cpp) and the one-contact path (the
// census, tests) run the same source and give the same bits.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "contact/contact_law.hpp"
#include "state/particles.hpp"

namespace demix {

// The two particles of a contact, one contact per lane.
template <class T>
struct PairBodies {
  Vec3T<T> d;  // x_i - x_j
  T dist2;     // |d|^2, already known to be below (r_i + r_j)^2
  T ri, rj, mi, mj, inertia_i, inertia_j;
  Vec3T<T> vi, vj, wi, wj;
};

template <class T>
[[gnu::always_inline]] inline ContactGeometryT<T> pair_geometry(const PairBodies<T>& b,
                                                                const Mask<T>& needs_roll_inertia, T& smaller_radius) {
  const T rsum = b.ri + b.rj;
  const T dist = lane_sqrt(b.dist2);
  ContactGeometryT<T> g;
  g.normal = b.d * (1.0 / dist);
  g.overlap = rsum - dist;
  // R* = ri rj / (ri + rj) and m* = mi mj / (mi + mj) with one division.
  const T inv = 1.0 / (rsum * (b.mi + b.mj));
  g.r_eff = b.ri * b.rj * (b.mi + b.mj) * inv;
  g.m_eff = b.mi * b.mj * rsum * inv;
  // The contact point is the middle of the overlap, at r - delta/2 from each
  // centre (as LAMMPS pair granular): one point for both bodies, so the
  // tangential force's torques conserve angular momentum.
  g.arm_i = b.ri - 0.5 * g.overlap;
  g.arm_j = b.rj - 0.5 * g.overlap;
  g.inertia_roll = 0.0;
  if (any_lane(needs_roll_inertia)) {  // only rolling model C needs it
    const T ii = b.inertia_i + b.mi * b.ri * b.ri, ij = b.inertia_j + b.mj * b.rj * b.rj;
    g.inertia_roll = select(needs_roll_inertia, ii * ij / (ii + ij), T(0.0));
  }
  // Contact-point velocities: v_i + w_i x (-arm_i n) minus v_j + w_j x (arm_j n).
  g.v_rel = b.vi - b.vj - cross(b.wi * g.arm_i + b.wj * g.arm_j, g.normal);
  g.omega_rel = b.wi - b.wj;
  smaller_radius = lane_min(b.ri, b.rj);  // the overlap ratio's reference
  return g;
}

// The law parameters of kLanes contacts, pp[l] for lane l: broadcast when all
// lanes share one pair of species (the common case), gathered otherwise.
inline LawParams<Lanes> lane_law(const PairParams* const (&pp)[kLanes]) {
  bool same = true;
  for (std::size_t l = 1; l < kLanes; ++l) same = same && pp[l] == pp[0];
  if (same) {
    const LawParams<double> s = law_params(*pp[0]);
    return {LaneMask(s.hertz),
            LaneMask(s.rolling_constant),
            LaneMask(s.rolling_epsd),
            s.e_star,
            s.g_star,
            s.beta,
            s.gt_over_gn,
            s.friction,
            s.rolling_friction,
            s.rolling_damping,
            s.stiffness,
            s.collision_time,
            s.kt_ratio,
            s.log_e};
  }
  bool hertz[kLanes], constant[kLanes], epsd[kLanes];
  for (std::size_t l = 0; l < kLanes; ++l) {
    hertz[l] = pp[l]->law == NormalLaw::HertzMindlin;
    constant[l] = pp[l]->rolling == RollingLaw::ConstantTorque;
    epsd[l] = pp[l]->rolling == RollingLaw::Epsd;
  }
  auto field = [&](double PairParams::*f) { return Lanes([&](auto l) { return pp[l]->*f; }); };
  return {LaneMask(hertz, stdx::element_aligned),
          LaneMask(constant, stdx::element_aligned),
          LaneMask(epsd, stdx::element_aligned),
          field(&PairParams::e_star),
          field(&PairParams::g_star),
          field(&PairParams::beta),
          field(&PairParams::gt_over_gn),
          field(&PairParams::friction),
          field(&PairParams::rolling_friction),
          field(&PairParams::rolling_damping),
          field(&PairParams::stiffness),
          field(&PairParams::collision_time),
          field(&PairParams::kt_ratio),
          field(&PairParams::log_e)};
}

// One law on every lane (every contact of the batch has pair parameters p).
inline LawParams<Lanes> lane_law(const PairParams& p) {
  const PairParams* pp[kLanes];
  std::fill(pp, pp + kLanes, &p);
  return lane_law(pp);
}

// The laws of a group of kLanes contacts whose law ids (MaterialTable::law_id)
// are id(0) .. id(kLanes - 1): the last broadcast law again when every lane
// has its id (in a mixture of several materials most groups are of one pair
// of species), a new broadcast when they share another, else gathered lane
// by lane. For the pair and wall batches; the reference is valid until the
// next call.
class GroupLaws {
 public:
  template <class Id>
  const LawParams<Lanes>& of(const MaterialTable& materials, Id id_of) {
    int id[kLanes];
    bool same = true;
    for (std::size_t l = 0; l < kLanes; ++l) {
      id[l] = id_of(l);
      same = same && id[l] == id[0];
    }
    if (same) {
      if (id[0] != last_id_) {
        last_ = lane_law(materials.law(id[0]));
        last_id_ = id[0];
      }
      return last_;
    }
    const PairParams* pp[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) pp[l] = &materials.law(id[l]);
    mixed_ = lane_law(pp);
    return mixed_;
  }

 private:
  LawParams<Lanes> last_, mixed_;
  int last_id_ = -1;
};

// Returns false, and forgets the pair's history, when i and j do not touch.
[[gnu::always_inline]] inline bool pair_contact(const Particles& p, const MaterialTable& materials, std::size_t i,
                                                std::size_t j, ContactHistory& hist, std::uint8_t& touching,
                                                double history_dt, ContactResult& out, double& overlap_ratio) {
  const Vec3 d = p.x[i] - p.x[j];
  const double rsum = p.radius[i] + p.radius[j];
  const double dist2 = norm2(d);
  if (dist2 >= rsum * rsum) {
    if (touching) {  // the contact ended: forget its history
      hist = ContactHistory{};
      touching = 0;
    }
    return false;
  }
  touching = 1;
  const LawParams<double> params = law_params(materials.pair(p.species[i], p.species[j]));
  const PairBodies<double> b{d,      dist2,  p.radius[i], p.radius[j], p.mass[i], p.mass[j], p.inertia[i], p.inertia[j],
                             p.v[i], p.v[j], p.omega[i],  p.omega[j]};
  double smaller_radius;
  const ContactGeometry g = pair_geometry(b, params.rolling_epsd, smaller_radius);
  overlap_ratio = g.overlap / smaller_radius;
  out = evaluate_contact(params, g, hist, history_dt);
  return true;
}

}  // namespace demix
