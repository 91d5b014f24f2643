#pragma once
// The contact law: a composition of a normal part (Hertz or linear spring),
// its damping, a tangential part (Mindlin no-slip or linear spring, both with
// Coulomb truncation) and a rolling part (none, constant torque, or the
// elastic-plastic spring-dashpot). The same function serves particle-particle
// and particle-wall contacts. Everything is inline so the pair loop compiles
// into one monomorphic, branch-predictable kernel.
//
// Every function is a template over the component type T (core/lanes.hpp):
// T = double evaluates one contact, T = Lanes a SIMD batch of contacts, one
// per lane, each lane with its own pair parameters. A choice that differs
// between lanes (the normal law, sliding or sticking, the rolling law) is
// taken by computing both sides and selecting per lane; when every lane takes
// the same side only that side is computed, so the scalar instantiation is the
// ordinary branching code. Both give the same bits for the same contact.
#include <cmath>
#include <numbers>

#include "contact/contact_geometry.hpp"
#include "core/lanes.hpp"
#include "material/material_table.hpp"

namespace demix {

// PairParams as lane values: the laws become masks.
template <class T>
struct LawParams {
  Mask<T> hertz{}, rolling_constant{}, rolling_epsd{};
  T e_star = 0, g_star = 0, beta = 0, gt_over_gn = 0;
  T friction = 0, rolling_friction = 0, rolling_damping = 0;
  T stiffness = 0, collision_time = 0, kt_ratio = 0, log_e = 0;
};

inline LawParams<double> law_params(const PairParams& p) {
  return {p.law == NormalLaw::HertzMindlin,
          p.rolling == RollingLaw::ConstantTorque,
          p.rolling == RollingLaw::Epsd,
          p.e_star, p.g_star, p.beta, p.gt_over_gn,
          p.friction, p.rolling_friction, p.rolling_damping,
          p.stiffness, p.collision_time, p.kt_ratio, p.log_e};
}

template <class T>
struct NormalResponse {
  T kn;  // secant stiffness: elastic force = kn * delta
  T gn;  // damping coefficient: damping force = -gn * v_n
  T kt;  // tangential spring stiffness
  T gt;  // tangential damping coefficient
};

// Hertz-Mindlin no-slip with restitution-based damping, exactly the form of
// EDEM and LIGGGHTS (study 004 eqs. 3-10; Tsuji et al. 1992):
//   F_n = 4/3 E* sqrt(R*) d^1.5            S_n = 2 E* sqrt(R* d)
//   F_n^d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n
//   S_t = 8 G* sqrt(R* d)                  F_t^d = -2 sqrt(5/6) beta sqrt(S_t m*) v_t
// (Study 004's eq. 10 prints v_t inside the square root; that is a typesetting
// slip: the damping must be linear in the velocity, as in eq. 6 and in EDEM.)
template <class T>
[[gnu::always_inline]] inline NormalResponse<T> hertz_mindlin_response(const LawParams<T>& p,
                                                                       const ContactGeometryT<T>& g) {
  const T sqrt_rd = lane_sqrt(g.r_eff * g.overlap);
  const T sn = 2.0 * p.e_star * sqrt_rd;
  const T st = 8.0 * p.g_star * sqrt_rd;
  constexpr double c = 1.8257418583505538;  // 2 sqrt(5/6)
  const T gn = -c * p.beta * lane_sqrt(sn * g.m_eff);
  // sqrt(S_t m*) = sqrt(S_n m*) sqrt(4 G* / E*): one square root fewer.
  return {4.0 / 3.0 * p.e_star * sqrt_rd, gn, st, gn * p.gt_over_gn};
}

// Linear spring-dashpot (Cundall & Strack 1979). With a collision time t_c the
// stiffness follows from the contact's own effective mass,
// k_n = m* (pi^2 + ln^2 e) / t_c^2, so every contact lasts t_c; the damping
// coefficient g_n = -2 ln e sqrt(m* k_n) / sqrt(pi^2 + ln^2 e) gives the
// restitution e exactly (e.g. Schwager & Poeschel 2007).
template <class T>
[[gnu::always_inline]] inline NormalResponse<T> linear_response(const LawParams<T>& p, const ContactGeometryT<T>& g) {
  const T l2 = p.log_e * p.log_e + std::numbers::pi * std::numbers::pi;
  const T kn = select(p.collision_time > 0.0, g.m_eff * l2 / (p.collision_time * p.collision_time), p.stiffness);
  const T gn = -2.0 * p.log_e * lane_sqrt(g.m_eff * kn / l2);
  return {kn, gn, p.kt_ratio * kn, T(0.0)};
}

template <class T>
[[gnu::always_inline]] inline NormalResponse<T> normal_response(const LawParams<T>& p, const ContactGeometryT<T>& g) {
  if (all_lanes(p.hertz)) return hertz_mindlin_response(p, g);
  if (!any_lane(p.hertz)) return linear_response(p, g);
  const NormalResponse<T> h = hertz_mindlin_response(p, g), l = linear_response(p, g);
  return {select(p.hertz, h.kn, l.kn), select(p.hertz, h.gn, l.gn), select(p.hertz, h.kt, l.kt),
          select(p.hertz, h.gt, l.gt)};
}

// Rotate a history vector into the current tangent plane, keeping its length
// (as LIGGGHTS and LAMMPS do), so that a rotating contact pair does not lose or
// gain stored elastic energy. A zero vector stays zero; one along the normal
// has no tangential direction to keep and becomes zero.
template <class T>
[[gnu::always_inline]] inline Vec3T<T> project_keep_length(const Vec3T<T>& h, const Vec3T<T>& n) {
  const T len2 = norm2(h);
  const Mask<T> empty = len2 == 0.0;
  if (all_lanes(empty)) return h;
  const Vec3T<T> t = h - n * dot(h, n);
  const T t2 = norm2(t);
  const Mask<T> normal_only = t2 == 0.0;
  Vec3T<T> out = t * lane_sqrt(len2 / t2);
  if (any_lane(empty || normal_only)) {
    out = select(normal_only, Vec3T<T>{}, out);
    out = select(empty, h, out);
  }
  return out;
}

template <class T>
[[gnu::always_inline]] inline ContactResultT<T> evaluate_contact(const LawParams<T>& p, const ContactGeometryT<T>& g,
                                                                 ContactHistoryT<T>& h, double dt) {
  const NormalResponse<T> r = normal_response(p, g);
  const Vec3T<T>& n = g.normal;
  const T vn = dot(g.v_rel, n);
  const T fn = r.kn * g.overlap - r.gn * vn;  // not clamped: the EDEM/LIGGGHTS form
  const Vec3T<T> vt = g.v_rel - n * vn;

  // Tangential: spring on the accumulated displacement plus dashpot, truncated
  // at mu_s |F_n| (Cundall & Strack 1979). On truncation the stored spring is
  // reset so that spring plus dashpot equals the Coulomb limit (as LAMMPS's
  // granular pair styles do).
  Vec3T<T> xi = project_keep_length(h.tangential, n) + vt * dt;
  Vec3T<T> ft = -(xi * r.kt) - vt * r.gt;
  const T ft_max = p.friction * lane_abs(fn);
  const T ft2 = norm2(ft);
  const Mask<T> sliding = ft2 > ft_max * ft_max;
  if (any_lane(sliding)) {
    const T ftm = lane_sqrt(ft2);
    const Vec3T<T> f_slide = ft * (ft_max / ftm);
    const Vec3T<T> xi_slide = select(r.kt > 0.0, -(f_slide + vt * r.gt) / r.kt, Vec3T<T>{});
    ft = select(sliding, f_slide, ft);
    xi = select(sliding, xi_slide, xi);
  }
  h.tangential = xi;

  ContactResultT<T> out;
  out.normal_force = fn;
  out.force = n * fn + ft;
  // Torque from the tangential force at the contact point: the point sits at
  // -arm_i n from i's centre and +arm_j n from j's, so both get -arm n x F_t.
  const Vec3T<T> nxft = cross(n, ft);
  out.torque_i = -(nxft * g.arm_i);
  out.torque_j = -(nxft * g.arm_j);

  if (any_lane(p.rolling_constant)) {
    // Type A, constant directional torque (Sakaguchi et al. 1993; Ai et al.
    // 2011 model A; EDEM's standard rolling friction):
    //   M_r = -mu_r R* |F_n| omega_rel / |omega_rel|.
    const T w = lane_sqrt(norm2(g.omega_rel));
    const Mask<T> on = p.rolling_constant && w > 1e-12;
    if (any_lane(on)) {
      const Vec3T<T> m = g.omega_rel * (-p.rolling_friction * g.r_eff * lane_abs(fn) / w);
      out.torque_i = select(on, out.torque_i + m, out.torque_i);
      out.torque_j = select(on, out.torque_j - m, out.torque_j);
    }
  }
  if (any_lane(p.rolling_epsd)) {
    // Type C, elastic-plastic spring-dashpot (Ai et al. 2011 model C, eqs. 10-15):
    //   k_r = 2.25 k_n mu_r^2 R*^2, M_r^k += -k_r omega_r dt, |M_r^k| <= mu_r R* |F_n|,
    //   M_r^d = -eta_r 2 sqrt(I_r k_r) omega_r, switched off at full mobilisation.
    // omega_r excludes the twisting component about the normal.
    const Mask<T>& on = p.rolling_epsd;
    const Vec3T<T> wr = g.omega_rel - n * dot(g.omega_rel, n);
    const T kr = 2.25 * r.kn * p.rolling_friction * p.rolling_friction * g.r_eff * g.r_eff;
    Vec3T<T> mk = project_keep_length(h.rolling, n) - wr * (kr * dt);
    const T mmax = p.rolling_friction * g.r_eff * lane_abs(fn);
    const T mk2 = norm2(mk);
    const Mask<T> full = mk2 > mmax * mmax;
    Vec3T<T> m = mk - wr * (p.rolling_damping * 2.0 * lane_sqrt(g.inertia_roll * kr));
    if (any_lane(full)) {
      const Vec3T<T> capped = mk * (mmax / lane_sqrt(mk2));
      mk = select(full, capped, mk);
      m = select(full, capped, m);
    }
    h.rolling = select(on, mk, h.rolling);
    out.torque_i = select(on, out.torque_i + m, out.torque_i);
    out.torque_j = select(on, out.torque_j - m, out.torque_j);
  }
  return out;
}

// One contact with the table's parameters (walls, the census, tests).
[[gnu::always_inline]] inline ContactResult evaluate_contact(const PairParams& p, const ContactGeometry& g,
                                                             ContactHistory& h, double dt) {
  return evaluate_contact(law_params(p), g, h, dt);
}

}  // namespace demix
