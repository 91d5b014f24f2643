// Coefficient of restitution of a normal impact, for the two normal laws.
//
// (a) Linear spring-dashpot (Cundall & Strack 1979). The overlap obeys
//     m* d'' + g_n d' + k_n d = 0, d(0) = 0, d'(0) = v,
// a damped oscillator, so d(t) = (v / w) exp(-g t) sin(w t) with
// g = g_n / (2 m*) and w^2 = k_n / m* - g^2. The contact ends at d = 0, i.e. at
// t_c = pi / w, with d' = -v exp(-g pi / w). The engine's choice
//     g_n = -2 ln e sqrt(m* k_n / (pi^2 + ln^2 e))
// makes exp(-g pi / w) = e exactly and t_c^2 = m* (pi^2 + ln^2 e) / k_n
// (Schwager & Poeschel 2007, "Coefficient of restitution and linear-dashpot
// model revisited", Granular Matter 9; the force is not clamped at the end of
// the contact, which is what makes e exact).
//
// (b) Hertz with the Tsuji et al. (1992) / EDEM / LIGGGHTS damping,
//     m* d'' = -4/3 E* sqrt(R*) d^1.5 - g_n(d) d',
//     g_n(d) = -2 sqrt(5/6) beta sqrt(2 E* sqrt(R* d) m*),  beta = ln e / sqrt(ln^2 e + pi^2).
// Scaling d = D x, t = T s with T^2 = m* / (k D^0.5), D^2.5 = v^2 m* / k
// (k = 4/3 E* sqrt(R*)) turns it into x'' = -x^1.5 - a x^0.25 x', a = sqrt(5) |beta|,
// x(0) = 0, x'(0) = 1: the rebound restitution is a function of beta alone,
// independent of speed, size and material (Chung & Ooi 2011, Granular Matter 13,
// test 3, discuss how codes differ here). The test integrates that ODE
// independently (RK4) and compares the engine with it.
//
// What that function is: with p = x' and u = x^(5/4), p dp/dx = -x^1.5 - a x^0.25 p
// becomes p dp/du = -(4/5) u - (4/5) a p, the phase-plane equation of the linear
// oscillator u'' + (4a/5) u' + (4/5) u = 0. Its trajectory from (u, p) = (0, 1)
// back to u = 0 ends at p = -exp(-pi zeta / sqrt(1 - zeta^2)) with
// zeta^2 = (2a/5)^2 / (4/5) = a^2 / 5 = beta^2, i.e. at p = -e: with the constant
// 2 sqrt(5/6) the rebound restitution is exactly the input e (the analytical
// solution of Antypov & Elliott 2011, EPL 94, 50004). So the "deviation from the
// input e" that Chung & Ooi's test 3 looks for is zero for this law (it is the
// unclamped force, ending the contact at d = 0, that makes it so); the test
// prints it and asserts it is zero to the ODE's accuracy.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>

#include "test_support.hpp"

namespace demix {
namespace {

constexpr double kPi = std::numbers::pi;

double sphere_mass(double rho, double r) { return rho * 4.0 / 3.0 * kPi * r * r * r; }

struct Rebound {
  double e = 0;         // rebound normal speed / approach normal speed
  double duration = 0;  // contact duration, crossing times interpolated
};

// Interpolated time at which a sampled overlap crosses zero between two steps.
double crossing(double t0, double o0, double t1, double o1) { return t0 + (t1 - t0) * (-o0) / (o1 - o0); }

// A sphere hitting the plane z = 0 at speed v, no gravity.
// `phase` sets where inside a step the contact begins.
Rebound wall_impact(const Species& s, const Species& wall_species, const PairInput& pi, double r, double v,
                    double dt, double phase = 0.75) {
  Simulation sim = testing::make_sim(s, wall_species, pi, dt);
  Wall floor;
  floor.species = 1;
  floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  sim.add_wall(floor);
  // Start (1 - phase) of a step above the plane so the first step enters contact.
  sim.add_particle(0, r, {0, 0, r + (1 - phase) * v * dt}, {0, 0, -v});
  sim.compute_forces();
  Rebound out;
  double t_start = -1, prev_o = r - sim.particles().x[0].z, prev_t = 0;
  for (long k = 0; k < 100000000; ++k) {
    sim.step();
    const double o = r - sim.particles().x[0].z;
    if (o > 0 && t_start < 0) t_start = crossing(prev_t, prev_o, sim.time(), o);
    if (o <= 0 && t_start >= 0) {
      out.duration = crossing(prev_t, prev_o, sim.time(), o) - t_start;
      break;
    }
    prev_o = o;
    prev_t = sim.time();
  }
  out.e = sim.particles().v[0].z / v;
  return out;
}

// Two spheres of radii r1, r2 approaching head-on, each at speed v (relative 2v).
Rebound pair_impact(const Species& s, const PairInput& pi, double r1, double r2, double v, double dt) {
  Simulation sim = testing::make_sim(s, pi, dt);
  const double gap = 0.5 * v * dt;  // contact begins inside the first step
  sim.add_particle(0, r1, {-r1 - 0.5 * gap, 0, 0}, {v, 0, 0});
  sim.add_particle(0, r2, {r2 + 0.5 * gap, 0, 0}, {-v, 0, 0});
  sim.compute_forces();
  auto overlap = [&] { return r1 + r2 - norm(sim.particles().x[1] - sim.particles().x[0]); };
  Rebound out;
  double t_start = -1, prev_o = overlap(), prev_t = 0;
  for (long k = 0; k < 100000000; ++k) {
    sim.step();
    const double o = overlap();
    if (o > 0 && t_start < 0) t_start = crossing(prev_t, prev_o, sim.time(), o);
    if (o <= 0 && t_start >= 0) {
      out.duration = crossing(prev_t, prev_o, sim.time(), o) - t_start;
      break;
    }
    prev_o = o;
    prev_t = sim.time();
  }
  const auto& p = sim.particles();
  out.e = (p.v[1].x - p.v[0].x) / (2 * v);
  return out;
}

const Species kGlass{"glass", 2500, 1.0e9, 0.25};
const Species kRigid{"rigid", 0, 1.0e15, 0.25};

// Linear law, the duration formula t_c = sqrt(m* (pi^2 + ln^2 e) / k_n).
double linear_duration(double m_eff, double k, double e) {
  return std::sqrt(m_eff * (kPi * kPi + std::log(e) * std::log(e)) / k);
}

// Time-step errors. Two first-order effects, both ~ dt / t_c: the engine
// evaluates the dashpot with the half-step velocity of velocity Verlet (about
// 0.35 dt / t_c here, halving with dt), and the unclamped linear dashpot force
// jumps by g_n v at both ends of the contact, so whether the step that crosses
// d = 0 carries it or not changes e by up to 2 |ln e| e dt / t_c <= 0.74 dt / t_c
// (depends on where the crossing falls inside the step). The tolerance on e is
// therefore 2 dt / t_c, 1e-4 with 20000 steps per contact. A wrong damping
// constant, a wrong effective mass or a clamped force shifts e by 1e-3 to 1e-1
// and fails it. The duration is interpolated at both ends; its error is below
// one step, tolerance 2 dt / t_c.
constexpr double kStepsPerContact = 20000;
constexpr double kTolE = 2.0 / kStepsPerContact;
constexpr double kTolDuration = 2.0 / kStepsPerContact;

TEST(LinearRestitution, StiffnessWallAndSpherePairsGiveInputRestitution) {
  const double r = 0.005, v = 1.0, k = 1.0e5;
  const double m = sphere_mass(kGlass.density, r);
  for (int i = 1; i <= 9; ++i) {
    const double e = 0.1 * i;
    PairInput pi;
    pi.law = NormalLaw::Linear;
    pi.restitution = e;
    pi.friction = 0;
    pi.stiffness = k;
    {
      const double tc = linear_duration(m, k, e), dt = tc / kStepsPerContact;
      const Rebound got = wall_impact(kGlass, kRigid, pi, r, v, dt);
      EXPECT_NEAR(got.e, e, kTolE) << "wall, e = " << e;
      EXPECT_NEAR(got.duration / tc, 1.0, kTolDuration) << "wall, e = " << e;
    }
    {
      // Unequal spheres: m* = m1 m2 / (m1 + m2) must be the mass that enters.
      const double r2 = 2 * r, m2 = sphere_mass(kGlass.density, r2);
      const double tc = linear_duration(m * m2 / (m + m2), k, e), dt = tc / kStepsPerContact;
      const Rebound got = pair_impact(kGlass, pi, r, r2, v, dt);
      EXPECT_NEAR(got.e, e, kTolE) << "pair, e = " << e;
      EXPECT_NEAR(got.duration / tc, 1.0, kTolDuration) << "pair, e = " << e;
    }
  }
}

TEST(LinearRestitution, CollisionTimeGivesInputRestitutionAndDuration) {
  const double r = 0.005, v = 1.0, tc = 1.0e-4, dt = tc / kStepsPerContact;
  for (int i = 1; i <= 9; ++i) {
    const double e = 0.1 * i;
    PairInput pi;
    pi.law = NormalLaw::Linear;
    pi.restitution = e;
    pi.friction = 0;
    pi.collision_time = tc;
    for (double phase : {0.05, 0.5, 0.95}) {
      const Rebound w = wall_impact(kGlass, kRigid, pi, r, v, dt, phase);
      EXPECT_NEAR(w.e, e, kTolE) << "wall, e = " << e << ", phase " << phase;
      EXPECT_NEAR(w.duration / tc, 1.0, kTolDuration) << "wall, e = " << e << ", phase " << phase;
    }
    // Equal and unequal pairs: each contact derives k_n from its own m*, so the
    // duration is t_c whatever the masses.
    for (double ratio : {1.0, 3.0}) {
      const Rebound p = pair_impact(kGlass, pi, r, ratio * r, v, dt);
      EXPECT_NEAR(p.e, e, kTolE) << "pair ratio " << ratio << ", e = " << e;
      EXPECT_NEAR(p.duration / tc, 1.0, kTolDuration) << "pair ratio " << ratio << ", e = " << e;
    }
  }
}

// ---------------------------------------------------------------------------
// Hertz with Tsuji damping: reference by RK4 on the one-degree-of-freedom law.

struct OdeRebound {
  double e = 0, duration = 0;
};

// The one-degree-of-freedom law, written from the formulas (not the engine's code):
//   F = -(4/3 E* sqrt(R*) d^1.5) - g_n(d) d',  g_n(d) = -2 sqrt(5/6) beta sqrt(2 E* sqrt(R* d) m).
OdeRebound hertz_ode(double e_in, double e_star, double r_eff, double m, double v, int steps,
                      double damping_scale = 1.0) {
  const double le = std::log(e_in);
  const double beta = le / std::sqrt(le * le + kPi * kPi);
  const double c = damping_scale * 2 * std::sqrt(5.0 / 6.0);
  auto acc = [&](double d, double dv) {
    const double dp = d > 0 ? d : 0;
    const double gn = -c * beta * std::sqrt(2 * e_star * std::sqrt(r_eff * dp) * m);
    return (-(4.0 / 3.0) * e_star * std::sqrt(r_eff) * dp * std::sqrt(dp) - gn * dv) / m;
  };
  // Time scale: the elastic Hertz contact duration (Johnson 1985), 2 * 1.4716 d_max / v.
  const double dmax = std::pow(15 * m * v * v / (16 * e_star * std::sqrt(r_eff)), 0.4);
  const double h = 2 * 1.4716 * dmax / v / steps;
  double d = 0, dv = v, t = 0;
  for (long k = 0; k < 100L * steps; ++k) {
    const double k1x = dv, k1v = acc(d, dv);
    const double k2x = dv + 0.5 * h * k1v, k2v = acc(d + 0.5 * h * k1x, dv + 0.5 * h * k1v);
    const double k3x = dv + 0.5 * h * k2v, k3v = acc(d + 0.5 * h * k2x, dv + 0.5 * h * k2v);
    const double k4x = dv + h * k3v, k4v = acc(d + h * k3x, dv + h * k3v);
    const double dn = d + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = dv + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (t > 0 && dn <= 0) {
      // Linear interpolation to d = 0 inside the last step.
      const double f = d / (d - dn);
      return {-(dv + f * (vn - dv)) / v, t + f * h};
    }
    d = dn;
    dv = vn;
    t += h;
  }
  return {};
}

const Species kAlumina{"alumina", 4000, 3.8e11, 0.23};
const Species kRigidAlumina{"rigid", 0, 3.8e17, 0.23};

// The reference itself: converged in its step, a function of beta alone, and
// equal to the input e as derived in the header.
TEST(HertzRestitution, ReferenceOdeGivesInputRestitution) {
  const double m = sphere_mass(4000, 0.0025);
  const double es = effective_youngs(kAlumina, kRigidAlumina);
  std::ostringstream report;
  report << std::setprecision(9)
         << "Hertz + Tsuji damping (2 sqrt(5/6) beta), RK4: rebound e vs input e (Chung & Ooi 2011 test 3)\n";
  for (int i = 1; i <= 9; ++i) {
    const double e = 0.1 * i;
    const double a = hertz_ode(e, es, 0.0025, m, 1.0, 200000).e;
    EXPECT_NEAR(hertz_ode(e, es, 0.0025, m, 1.0, 400000).e, a, 1e-7) << e;
    EXPECT_NEAR(hertz_ode(e, es, 0.0025, m, 10.0, 200000).e, a, 1e-7) << e;
    EXPECT_NEAR(hertz_ode(e, 0.1 * es, 0.01, 7 * m, 0.3, 200000).e, a, 1e-7) << e;
    // Antypov & Elliott (2011): exactly e. The RK4 error here is ~3e-8.
    EXPECT_NEAR(a, e, 1e-6) << e;
    report << "  e_in = " << e << "  e_out = " << a << "  e_out - e_in = " << a - e << "\n";
    ::testing::Test::RecordProperty("deviation_e_in_0" + std::to_string(i), std::to_string(a - e));
  }
  // With no damping the ODE must give back the elastic rebound; with a damping
  // constant 10% off it must not give back e (the reference can tell).
  EXPECT_NEAR(hertz_ode(1.0, es, 0.0025, m, 1.0, 200000).e, 1.0, 1e-9);
  EXPECT_GT(std::fabs(hertz_ode(0.5, es, 0.0025, m, 1.0, 200000, 1.1).e - 0.5), 0.02);
  std::cout << report.str();
}

// Engine restitution, on a rigid plane (two speeds a factor 10 apart) and
// between two spheres, against the ODE.
TEST(HertzRestitution, EngineMatchesReferenceOdeAndIsSpeedIndependent) {
  const double r = 0.0025, m = sphere_mass(kAlumina.density, r);
  const double es_wall = effective_youngs(kAlumina, kRigidAlumina);
  const double es_pair = effective_youngs(kAlumina, kAlumina);
  for (int i = 1; i <= 9; ++i) {
    const double e = 0.1 * i;
    PairInput pi;
    pi.restitution = e;
    pi.friction = 0;
    double e_at_speed[2];
    int k = 0;
    for (double v : {0.5, 5.0}) {
      const OdeRebound ref = hertz_ode(e, es_wall, r, m, v, 200000);
      const double dt = ref.duration / kStepsPerContact;
      const Rebound got = wall_impact(kAlumina, kRigidAlumina, pi, r, v, dt);
      EXPECT_NEAR(got.e, ref.e, kTolE) << "wall, e = " << e << ", v = " << v;
      EXPECT_NEAR(got.duration / ref.duration, 1.0, kTolDuration) << "wall, e = " << e << ", v = " << v;
      e_at_speed[k++] = got.e;
    }
    EXPECT_NEAR(e_at_speed[0], e_at_speed[1], kTolE) << "speed dependence, e = " << e;
    {
      const double v = 1.0;  // each, relative 2 m/s
      const OdeRebound ref = hertz_ode(e, es_pair, r / 2, m / 2, 2 * v, 200000);
      const Rebound got = pair_impact(kAlumina, pi, r, r, v, ref.duration / kStepsPerContact);
      EXPECT_NEAR(got.e, ref.e, kTolE) << "pair, e = " << e;
      EXPECT_NEAR(got.duration / ref.duration, 1.0, kTolDuration) << "pair, e = " << e;
    }
  }
}

}  // namespace
}  // namespace demix
