#pragma once
// The contact law: a composition of a normal part (Hertz or linear spring),
// its damping, a tangential part (Mindlin no-slip or linear spring, both with
// Coulomb truncation) and a rolling part (none, constant torque, or the
// elastic-plastic spring-dashpot). The same function serves particle-particle
// and particle-wall contacts. Everything is inline so the pair loop compiles
// into one monomorphic, branch-predictable kernel.
#include <cmath>
#include <numbers>

#include "contact/contact_geometry.hpp"
#include "material/material_table.hpp"

namespace demix {

struct NormalResponse {
  double kn;      // secant stiffness: elastic force = kn * delta
  double gn;      // damping coefficient: damping force = -gn * v_n
  double kt;      // tangential spring stiffness
  double gt;      // tangential damping coefficient
};

// Hertz-Mindlin no-slip with restitution-based damping, exactly the form of
// EDEM and LIGGGHTS (study 004 eqs. 3-10; Tsuji et al. 1992):
//   F_n = 4/3 E* sqrt(R*) d^1.5            S_n = 2 E* sqrt(R* d)
//   F_n^d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n
//   S_t = 8 G* sqrt(R* d)                  F_t^d = -2 sqrt(5/6) beta sqrt(S_t m*) v_t
// (Study 004's eq. 10 prints v_t inside the square root; that is a typesetting
// slip: the damping must be linear in the velocity, as in eq. 6 and in EDEM.)
[[gnu::always_inline]] inline NormalResponse hertz_mindlin_response(const PairParams& p, const ContactGeometry& g) {
  const double sqrt_rd = std::sqrt(g.r_eff * g.overlap);
  const double sn = 2.0 * p.e_star * sqrt_rd;
  const double st = 8.0 * p.g_star * sqrt_rd;
  constexpr double c = 1.8257418583505538;  // 2 sqrt(5/6)
  const double gn = -c * p.beta * std::sqrt(sn * g.m_eff);
  // sqrt(S_t m*) = sqrt(S_n m*) sqrt(4 G* / E*): one square root fewer.
  return {4.0 / 3.0 * p.e_star * sqrt_rd, gn, st, gn * p.gt_over_gn};
}

// Linear spring-dashpot (Cundall & Strack 1979). With a collision time t_c the
// stiffness follows from the contact's own effective mass,
// k_n = m* (pi^2 + ln^2 e) / t_c^2, so every contact lasts t_c; the damping
// coefficient g_n = -2 ln e sqrt(m* k_n) / sqrt(pi^2 + ln^2 e) gives the
// restitution e exactly (e.g. Schwager & Poeschel 2007).
[[gnu::always_inline]] inline NormalResponse linear_response(const PairParams& p, const ContactGeometry& g) {
  const double l2 = p.log_e * p.log_e + std::numbers::pi * std::numbers::pi;
  const double kn = p.collision_time > 0 ? g.m_eff * l2 / (p.collision_time * p.collision_time) : p.stiffness;
  const double gn = -2.0 * p.log_e * std::sqrt(g.m_eff * kn / l2);
  return {kn, gn, p.kt_ratio * kn, 0.0};
}

// Rotate a history vector into the current tangent plane, keeping its length
// (as LIGGGHTS and LAMMPS do), so that a rotating contact pair does not lose or
// gain stored elastic energy.
[[gnu::always_inline]] inline Vec3 project_keep_length(const Vec3& h, const Vec3& n) {
  const double len2 = norm2(h);
  if (len2 == 0) return h;
  Vec3 t = h - n * dot(h, n);
  const double t2 = norm2(t);
  if (t2 == 0) return {};
  return t * std::sqrt(len2 / t2);
}

[[gnu::always_inline]] inline ContactResult evaluate_contact(const PairParams& p, const ContactGeometry& g, ContactHistory& h,
                                      double dt) {
  const NormalResponse r =
      p.law == NormalLaw::HertzMindlin ? hertz_mindlin_response(p, g) : linear_response(p, g);
  const Vec3& n = g.normal;
  const double vn = dot(g.v_rel, n);
  const double fn = r.kn * g.overlap - r.gn * vn;  // not clamped: the EDEM/LIGGGHTS form
  const Vec3 vt = g.v_rel - n * vn;

  // Tangential: spring on the accumulated displacement plus dashpot, truncated
  // at mu_s |F_n| (Cundall & Strack 1979). On truncation the stored spring is
  // reset so that spring plus dashpot equals the Coulomb limit (as LAMMPS's
  // granular pair styles do).
  Vec3 xi = project_keep_length(h.tangential, n) + vt * dt;
  Vec3 ft = -(xi * r.kt) - vt * r.gt;
  const double ft_max = p.friction * std::fabs(fn);
  const double ft2 = norm2(ft);
  if (ft2 > ft_max * ft_max) {
    const double ftm = std::sqrt(ft2);
    ft *= ft_max / ftm;
    xi = r.kt > 0 ? -(ft + vt * r.gt) / r.kt : Vec3{};
  }
  h.tangential = xi;

  ContactResult out;
  out.normal_force = fn;
  out.force = n * fn + ft;
  // Torque from the tangential force at the contact point: the point sits at
  // -arm_i n from i's centre and +arm_j n from j's, so both get -arm n x F_t.
  const Vec3 nxft = cross(n, ft);
  out.torque_i = -(nxft * g.arm_i);
  out.torque_j = -(nxft * g.arm_j);

  if (p.rolling == RollingLaw::ConstantTorque) {
    // Type A, constant directional torque (Sakaguchi et al. 1993; Ai et al.
    // 2011 model A; EDEM's standard rolling friction):
    //   M_r = -mu_r R* |F_n| omega_rel / |omega_rel|.
    const double w = norm(g.omega_rel);
    if (w > 1e-12) {
      const Vec3 m = g.omega_rel * (-p.rolling_friction * g.r_eff * std::fabs(fn) / w);
      out.torque_i += m;
      out.torque_j -= m;
    }
  } else if (p.rolling == RollingLaw::Epsd) {
    // Type C, elastic-plastic spring-dashpot (Ai et al. 2011 model C, eqs. 10-15):
    //   k_r = 2.25 k_n mu_r^2 R*^2, M_r^k += -k_r omega_r dt, |M_r^k| <= mu_r R* |F_n|,
    //   M_r^d = -eta_r 2 sqrt(I_r k_r) omega_r, switched off at full mobilisation.
    // omega_r excludes the twisting component about the normal.
    const Vec3 wr = g.omega_rel - n * dot(g.omega_rel, n);
    const double kr = 2.25 * r.kn * p.rolling_friction * p.rolling_friction * g.r_eff * g.r_eff;
    Vec3 mk = project_keep_length(h.rolling, n) - wr * (kr * dt);
    const double mmax = p.rolling_friction * g.r_eff * std::fabs(fn);
    Vec3 m = mk;
    const double mk2 = norm2(mk);
    if (mk2 > mmax * mmax) {
      mk *= mmax / std::sqrt(mk2);
      m = mk;
    } else {
      m = mk - wr * (p.rolling_damping * 2.0 * std::sqrt(g.inertia_roll * kr));
    }
    h.rolling = mk;
    out.torque_i += m;
    out.torque_j -= m;
  }
  return out;
}

}  // namespace demix
