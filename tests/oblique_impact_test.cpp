// Oblique impact of a sphere on a rigid plane (Chung & Ooi 2011, Granular
// Matter 13, test 4: aluminium oxide sphere, R = 2.5 mm, 3.9 m/s, mu = 0.092;
// the experiments are Kharaz, Gorham & Salman 2001).
//
// Rigid-body impulse theory with Coulomb friction (e.g. Maw, Barber & Fawcett
// 1976; Wu, Thornton & Li 2003; Chung & Ooi 2011 eqs. for test 4). Let v_n, v_t
// be the incident normal and tangential speeds, tan(theta) = v_t / v_n (theta from
// the normal). The normal impulse is J_n = m (1 + e) v_n. If the contact slides
// during the whole impact the tangential impulse is J_t = mu J_n, so
//   v_t,out = v_t - mu (1 + e) v_n        -> e_t = v_t,out / v_t = 1 - mu (1 + e) / tan(theta)
//   I omega = R J_t, I = 2/5 m R^2        -> omega = 5 mu (1 + e) v_n / (2 R).
// The contact point still slips forwards at the end, v_t,out - omega R > 0, iff
//   v_t - 7/2 mu (1 + e) v_n > 0, i.e. tan(theta) > 3.5 mu (1 + e)   (gross sliding).
//
// Why the engine should reproduce this closely:
//  * The Mindlin spring is saturated from the first step: its ratio to the
//    Coulomb limit at small overlap is 8 G* d v_t / (mu 4/3 E* d v_n)
//    = 6 (G*/E*) tan(theta) / mu, about 9 at the threshold angle for this
//    material (G*/E* = (1 - nu) / (2 (2 - nu)) = 0.218 on a rigid plane).
//  * The friction limit is mu |F_n| and the normal force (unclamped) turns
//    slightly attractive at the end of the contact, so the engine's friction
//    impulse is mu (J_n + 2 |attractive impulse|). For the Tsuji damping at
//    e = 0.98 the attractive impulse is 4e-5 of J_n (integrated from the scaled
//    law of restitution_test.cpp), so 1 - e_t and omega are high by ~8e-5.
//  * The damping uses the half-step velocity: a first-order error ~ dt / t_c,
//    below 1e-4 with 5000 steps per contact (see restitution_test.cpp).
// So the friction impulse (1 - e_t, omega) is checked to 2e-4 relative, and the
// normal restitution to 1e-4 (Tsuji damping gives e exactly: Antypov & Elliott
// 2011). That catches a friction limit taken from the wrong force, a torque with
// the wrong lever arm or sign (the spin feeds back into the slip), a tangential
// force that is not saturated, or a wrong effective mass.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_support.hpp"

namespace demix {
namespace {

constexpr double kPi = std::numbers::pi;

struct Oblique {
  double e_n = 0, e_t = 0, omega = 0, slip_out = 0;
};

const Species kAlumina{"alumina", 4000, 3.8e11, 0.23};
const Species kRigid{"rigid", 0, 3.8e17, 0.23};
constexpr double kR = 0.0025, kV = 3.9, kMu = 0.092, kE = 0.98;

Oblique impact(double theta_deg) {
  const double th = theta_deg * kPi / 180;
  const double vn = kV * std::cos(th), vt = kV * std::sin(th);
  const double m = kAlumina.density * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double es = effective_youngs(kAlumina, kRigid);
  // Hertz contact duration (Johnson 1985) for the time step.
  const double dmax = std::pow(15 * m * vn * vn / (16 * es * std::sqrt(kR)), 0.4);
  const double tc = 2 * 1.4716 * dmax / vn;
  const double dt = tc / 5000;
  PairInput pi;
  pi.restitution = kE;
  pi.friction = kMu;
  Simulation sim = testing::make_sim(kAlumina, kRigid, pi, dt);
  Wall floor;
  floor.species = 1;
  floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  sim.add_wall(floor);
  sim.add_particle(0, kR, {0, 0, kR + 0.25 * vn * dt}, {vt, 0, -vn});
  sim.compute_forces();
  bool started = false;
  for (long k = 0; k < 10 * 5000; ++k) {
    sim.step();
    const double o = kR - sim.particles().x[0].z;
    if (o > 0) started = true;
    if (started && o <= 0) break;
  }
  EXPECT_TRUE(started);
  const auto& p = sim.particles();
  Oblique out;
  out.e_n = p.v[0].z / vn;
  out.e_t = p.v[0].x / vt;
  // Sphere moving +x on the floor: friction along -x, torque (-R z) x (-F x) = +R F y.
  out.omega = p.omega[0].y;
  out.slip_out = p.v[0].x - p.omega[0].y * kR;  // contact-point velocity, x
  return out;
}

TEST(ObliqueImpact, ChungOoiTest4GrossSlidingRegime) {
  const double threshold = 3.5 * kMu * (1 + kE);
  const double theta_c = std::atan(threshold) * 180 / kPi;  // 32.5 degrees
  for (double theta : {35.0, 40.0, 45.0, 50.0, 60.0, 70.0, 80.0, 85.0}) {
    ASSERT_GT(theta, theta_c);
    const double th = theta * kPi / 180;
    const double vn = kV * std::cos(th);
    const Oblique got = impact(theta);
    EXPECT_NEAR(got.e_n, kE, 1e-4) << theta;
    const double friction_drop = kMu * (1 + kE) / std::tan(th);  // 1 - e_t
    EXPECT_NEAR((1 - got.e_t) / friction_drop, 1.0, 2e-4) << "theta = " << theta;
    const double omega = 5 * kMu * (1 + kE) * vn / (2 * kR);
    EXPECT_NEAR(got.omega / omega, 1.0, 2e-4) << "theta = " << theta;
    // Still sliding at the end (the premise of the formulas).
    EXPECT_GT(got.slip_out, 0) << theta;
  }
}

// At any angle the Coulomb limit bounds the tangential impulse,
// |J_t| <= mu (J_n + attractive part), so |1 - e_t| tan(theta) <= mu (1 + e) and
// |omega| <= 5 mu (1 + e) v_n / (2R), with equality in gross sliding. (Below the
// threshold the Mindlin spring sticks and recoils, e.g. Maw, Barber & Fawcett
// 1976; no closed form is asserted there.)
TEST(ObliqueImpact, CoulombBoundsTangentialImpulseAtAllAngles) {
  for (double theta : {5.0, 10.0, 20.0, 25.0, 30.0}) {
    const double th = theta * kPi / 180;
    const double vn = kV * std::cos(th);
    const Oblique got = impact(theta);
    EXPECT_NEAR(got.e_n, kE, 1e-4) << theta;
    const double sliding_omega = 5 * kMu * (1 + kE) * vn / (2 * kR);
    EXPECT_LE(std::fabs(got.omega), sliding_omega * (1 + 2e-4)) << theta;
    EXPECT_LE(std::fabs(1 - got.e_t) * std::tan(th), kMu * (1 + kE) * (1 + 2e-4)) << theta;
  }
}

}  // namespace
}  // namespace demix
