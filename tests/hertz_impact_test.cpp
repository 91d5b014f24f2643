// Normal elastic impacts against Hertz theory (Chung & Ooi 2011, tests 1 and 2).
//
// For an elastic Hertz contact with approach speed v, effective mass m* and
// effective radius R*, energy conservation gives (Johnson 1985, sec. 11.4):
//   delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)
//   F_max     = 4/3 E* sqrt(R*) delta_max^(3/2)
//   t_c       = 2 * 1.4716 delta_max / v     (1.4716 = int_0^1 dx / sqrt(1 - x^(5/2)))
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_support.hpp"

namespace demix {
namespace {

struct Impact {
  double peak_force = 0, max_overlap = 0, duration = 0, rebound_speed = 0;
};

double hertz_time_integral() {
  // int_0^1 dx / sqrt(1 - x^{5/2}); substitute x = 1 - u^2 to remove the endpoint singularity.
  const int n = 200000;
  double s = 0;
  for (int k = 0; k < n; ++k) {
    const double u = (k + 0.5) / n;
    const double x = 1 - u * u;
    s += 2 * u / std::sqrt(1 - std::pow(x, 2.5)) / n;
  }
  return s;
}

// Two identical spheres approaching each other at speed v each (relative 2v).
Impact sphere_sphere(const Species& s, double radius, double v, double dt) {
  PairInput pi;
  pi.restitution = 1.0;
  pi.friction = 0;
  Simulation sim = testing::make_sim(s, pi, dt);
  sim.add_particle(0, radius, {-radius - 1e-9, 0, 0}, {v, 0, 0});
  sim.add_particle(0, radius, {radius + 1e-9, 0, 0}, {-v, 0, 0});
  sim.compute_forces();
  Impact out;
  double t_start = -1, t_end = -1;
  for (int k = 0; k < 10000000 && t_end < 0; ++k) {
    sim.step();
    const auto& p = sim.particles();
    const double overlap = 2 * radius - norm(p.x[1] - p.x[0]);
    if (overlap > 0 && t_start < 0) t_start = sim.time() - dt;
    if (overlap <= 0 && t_start >= 0) t_end = sim.time();
    out.max_overlap = std::max(out.max_overlap, overlap);
    out.peak_force = std::max(out.peak_force, norm(p.force[0]));
  }
  out.duration = t_end - t_start;
  out.rebound_speed = -sim.particles().v[0].x;
  return out;
}

void expect_hertz(const Impact& got, double m_eff, double r_eff, double e_star, double v_rel, double dt) {
  const double dmax = std::pow(15 * m_eff * v_rel * v_rel / (16 * e_star * std::sqrt(r_eff)), 0.4);
  const double fmax = 4.0 / 3.0 * e_star * std::sqrt(r_eff) * std::pow(dmax, 1.5);
  const double tc = 2 * hertz_time_integral() * dmax / v_rel;
  EXPECT_NEAR(got.max_overlap / dmax, 1.0, 2e-3);
  EXPECT_NEAR(got.peak_force / fmax, 1.0, 3e-3);
  // The duration is resolved to one time step at each end.
  EXPECT_NEAR(got.duration, tc, 2.5 * dt);
  EXPECT_LT(2.5 * dt / tc, 0.02) << "time step too coarse for this check to mean anything";
}

TEST(HertzImpact, TimeIntegralIsJohnsonsConstant) { EXPECT_NEAR(hertz_time_integral(), 1.4716, 1e-4); }

// Chung & Ooi (2011) test 1: two identical spheres, R = 0.010 m, 10 m/s each,
// glass (E = 48 GPa, nu = 0.20, rho = 2800) and limestone (E = 20 GPa,
// nu = 0.25, rho = 2500).
TEST(HertzImpact, ChungOoiTest1GlassAndLimestoneSpheres) {
  for (const Species& s : {Species{"glass", 2800, 4.8e10, 0.20}, Species{"limestone", 2500, 2.0e10, 0.25}}) {
    const double r = 0.010, v = 10.0, dt = 2e-8;
    const Impact got = sphere_sphere(s, r, v, dt);
    const double m = s.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    expect_hertz(got, m / 2, r / 2, effective_youngs(s, s), 2 * v, dt);
    EXPECT_NEAR(got.rebound_speed / v, 1.0, 1e-4) << s.name;
  }
}

// Chung & Ooi (2011) test 2: a sphere, R = 0.10 m, hitting a rigid plane at
// 0.2 m/s; aluminium alloy (E = 70 GPa, nu = 0.33, rho = 2699) and magnesium
// alloy (E = 40 GPa, nu = 0.35, rho = 1800). The rigid plane is a wall
// species with a modulus 1e6 times larger, so E* is the sphere's within 1e-6.
TEST(HertzImpact, ChungOoiTest2AluminiumAndMagnesiumOnPlane) {
  for (const Species& s : {Species{"aluminium", 2699, 7.0e10, 0.33}, Species{"magnesium", 1800, 4.0e10, 0.35}}) {
    const Species rigid{"rigid", 0, s.youngs_modulus * 1e6, s.poisson_ratio};
    PairInput pi;
    pi.restitution = 1.0;
    pi.friction = 0;
    const double r = 0.10, v = 0.2, dt = 5e-8;
    Simulation sim = testing::make_sim(s, rigid, pi, dt);
    Wall floor;
    floor.species = 1;
    floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
    sim.add_wall(floor);
    sim.add_particle(0, r, {0, 0, r + 1e-12}, {0, 0, -v});
    sim.compute_forces();
    Impact got;
    double t_start = -1, t_end = -1;
    for (int k = 0; k < 10000000 && t_end < 0; ++k) {
      sim.step();
      const double overlap = r - sim.particles().x[0].z;
      if (overlap > 0 && t_start < 0) t_start = sim.time() - dt;
      if (overlap <= 0 && t_start >= 0) t_end = sim.time();
      got.max_overlap = std::max(got.max_overlap, overlap);
      got.peak_force = std::max(got.peak_force, norm(sim.particles().force[0]));
    }
    got.duration = t_end - t_start;
    const double m = s.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    expect_hertz(got, m, r, effective_youngs(s, rigid), v, dt);
    EXPECT_NEAR(sim.particles().v[0].z / v, 1.0, 1e-4) << s.name;
  }
}

}  // namespace
}  // namespace demix
