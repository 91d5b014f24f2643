// Rolling and sliding of a single sphere on a plane, against rigid-body
// mechanics (e.g. Kleppner & Kolenkow, An Introduction to Mechanics, ch. 7; the
// textbook cases are also those used by Ai, Chen, Rotter &
// Ooi 2011, Powder Technol. 206, for rolling resistance models).
//
// A sphere of mass m, radius R, I = 2/5 m R^2 on a plane inclined at theta
// (here: a floor z = 0 with gravity tilted by theta about y, so "down the
// slope" is +x). With friction force f up the slope and a rolling-resistance
// torque M opposing the spin:
//   m a = m g sin(theta) - f,   I alpha = f R - M.
// Rolling without slip (a = alpha R):
//   a = (g sin(theta) - M / (m R)) / (1 + I / (m R^2)) = 5/7 (g sin(theta) - M / (m R)),
//   f = m g sin(theta) - m a.
//  * No resistance (M = 0): a = 5/7 g sin(theta), f = 2/7 m g sin(theta); this
//    needs f <= mu N = mu m g cos(theta), i.e. tan(theta) <= 7/2 mu. Otherwise
//    the sphere slides: a = g (sin(theta) - mu cos(theta)), and the friction
//    torque spins it up at alpha = mu m g cos(theta) R / I = 5 mu g cos(theta) / (2 R).
//  * Type A, constant torque M = mu_r R N (Ai et al. 2011 model A): on a flat
//    floor (theta = 0, N = m g), a = -5/7 mu_r g.
//  * Type C, elastic-plastic spring-dashpot, |M| <= mu_r R N (Ai et al. 2011
//    model C): at rest, f = m g sin(theta) and M = f R, which the spring can hold
//    iff m g sin(theta) R <= mu_r R m g cos(theta), i.e. tan(theta) <= mu_r. Above
//    that the torque is saturated at mu_r R N and a = 5/7 g (sin(theta) - mu_r cos(theta)).
// A sphere launched sliding at v0 with no spin on a flat floor: friction acts at
// the contact point, so the angular momentum about that point,
// L = m v R + I omega, is conserved; pure rolling (omega R = v) is reached at
// v = m v0 R / (m R + I / R) = 5/7 v0, after t = 2 v0 / (7 mu g).
//
// The engine uses lever arm R (not R - overlap) both for the contact-point
// velocity and for the torque, so these rigid-body results hold for it exactly
// once the elastic transients of the contact springs have rung down (a few ms
// with e = 0.5); the fits start after 0.05-0.1 s. The tolerance, 1e-3, is the
// size of the modelling ambiguity: the static overlap is 2e-3 R, and an engine
// taking the lever arm as R - overlap/2 (also legitimate) would shift 5/7 by
// ~(2/7) 1e-3. Wrong inertia, torque sign, lever arm or friction limit give
// errors of several per cent.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "test_support.hpp"

namespace demix {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;
constexpr double kR = 0.01;
// A soft sphere keeps the time step large; the rigid-body results do not
// depend on the stiffness. Overlap under its own weight: 2e-3 R.
const Species kBall{"ball", 2500, 1.0e7, 0.25};
const Species kFloor{"floor", 0, 1.0e13, 0.25};
constexpr double kDt = 2e-5;  // ~350 steps per normal contact oscillation

struct Sample {
  double t;
  Vec3 x, v, omega;
};

// Sphere at rest on z = 0 with gravity tilted by theta about y (down-slope +x),
// placed at its static overlap so that the normal contact starts in equilibrium.
Simulation make_slope(const PairInput& pi, double theta) {
  const Vec3 g{kG * std::sin(theta), 0, -kG * std::cos(theta)};
  Simulation sim = testing::make_sim(kBall, kFloor, pi, kDt, g);
  Wall floor;
  floor.name = "floor";
  floor.species = 1;
  floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  sim.add_wall(floor);
  const double m = kBall.density * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double es = effective_youngs(kBall, kFloor);
  const double d = std::pow(m * kG * std::cos(theta) / (4.0 / 3.0 * es * std::sqrt(kR)), 2.0 / 3.0);
  sim.add_particle(0, kR, {0, 0, kR - d});
  return sim;
}

std::vector<Sample> run(Simulation& sim, double t_end, double every = 1e-3) {
  std::vector<Sample> out;
  sim.compute_forces();
  double next = 0;
  while (sim.time() < t_end - 0.5 * kDt) {
    sim.step();
    if (sim.time() >= next) {
      const auto& p = sim.particles();
      out.push_back({sim.time(), p.x[0], p.v[0], p.omega[0]});
      next += every;
    }
  }
  return out;
}

// Least-squares slope of y(t) over samples with t in [t0, t1].
template <class F>
double slope(const std::vector<Sample>& s, double t0, double t1, F y) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (const Sample& q : s) {
    if (q.t < t0 || q.t > t1) continue;
    const double v = y(q);
    n += 1;
    st += q.t;
    sy += v;
    stt += q.t * q.t;
    sty += q.t * v;
  }
  return (n * sty - st * sy) / (n * stt - st * st);
}

PairInput friction_only(double mu) {
  PairInput pi;
  pi.restitution = 0.5;
  pi.friction = mu;
  return pi;
}

// (a) Incline, no rolling resistance.
TEST(Rolling, InclineRollsWithoutSlipBelowCriticalAngle) {
  const double mu = 0.3;  // tan(theta_c) = 7/2 mu = 1.05, theta_c = 46.4 deg
  for (double deg : {5.0, 15.0, 25.0, 35.0}) {
    const double th = deg * kPi / 180;
    ASSERT_LT(std::tan(th), 3.5 * mu);
    Simulation sim = make_slope(friction_only(mu), th);
    const auto s = run(sim, 0.4);
    const double a = slope(s, 0.1, 0.4, [](const Sample& q) { return q.v.x; });
    EXPECT_NEAR(a / (5.0 / 7.0 * kG * std::sin(th)), 1.0, 1e-3) << deg;
    // No slip: the spin follows, omega_y R = v_x.
    const double alpha = slope(s, 0.1, 0.4, [](const Sample& q) { return q.omega.y; });
    EXPECT_NEAR(alpha * kR / a, 1.0, 1e-3) << deg;
    const Sample& last = s.back();
    EXPECT_NEAR(last.v.x - last.omega.y * kR, 0.0, 1e-3 * last.v.x) << deg;
  }
}

TEST(Rolling, InclineSlidesAboveCriticalAngle) {
  const double mu = 0.3;
  for (double deg : {50.0, 60.0, 70.0}) {
    const double th = deg * kPi / 180;
    ASSERT_GT(std::tan(th), 3.5 * mu);
    Simulation sim = make_slope(friction_only(mu), th);
    const auto s = run(sim, 0.3);
    const double a = slope(s, 0.05, 0.3, [](const Sample& q) { return q.v.x; });
    EXPECT_NEAR(a / (kG * (std::sin(th) - mu * std::cos(th))), 1.0, 1e-3) << deg;
    const double alpha = slope(s, 0.05, 0.3, [](const Sample& q) { return q.omega.y; });
    EXPECT_NEAR(alpha / (5 * mu * kG * std::cos(th) / (2 * kR)), 1.0, 1e-3) << deg;
  }
}

// (b) Launched sliding with no spin on a flat floor.
TEST(Rolling, SlidingSphereEndsRollingAtFiveSeventhsOfLaunchSpeed) {
  for (double mu : {0.1, 0.3, 0.8}) {
    const double v0 = 1.0;
    Simulation sim = make_slope(friction_only(mu), 0);
    sim.particles().v[0] = {v0, 0, 0};
    const double t_roll = 2 * v0 / (7 * mu * kG);
    const auto s = run(sim, t_roll + 0.15);
    // While sliding: v = v0 - mu g t.
    for (const Sample& q : s)
      if (q.t > 0.02 * t_roll && q.t < 0.9 * t_roll) {
        ASSERT_NEAR(q.v.x, v0 - mu * kG * q.t, 2e-3 * v0) << "mu = " << mu << ", t = " << q.t;
      }
    // Rolling: average over the last 0.1 s (the tangential spring rings down).
    double v = 0, w = 0;
    int n = 0;
    for (const Sample& q : s)
      if (q.t > t_roll + 0.05) {
        v += q.v.x;
        w += q.omega.y * kR;
        ++n;
      }
    v /= n;
    w /= n;
    EXPECT_NEAR(v / v0 / (5.0 / 7.0), 1.0, 1e-3) << mu;
    EXPECT_NEAR(w / v0 / (5.0 / 7.0), 1.0, 1e-3) << mu;
  }
}

// (c) Type A rolling resistance on a flat floor: a = -5/7 mu_r g.
TEST(Rolling, ConstantTorqueResistanceDeceleratesAtFiveSeventhsMuRG) {
  for (double mu_r : {0.02, 0.05, 0.1}) {
    PairInput pi = friction_only(0.5);
    pi.rolling = RollingLaw::ConstantTorque;
    pi.rolling_friction = mu_r;
    Simulation sim = make_slope(pi, 0);
    const double v0 = 1.0;
    sim.particles().v[0] = {v0, 0, 0};
    sim.particles().omega[0] = {0, v0 / kR, 0};  // rolling: omega_y R = v_x
    const double a_expect = -5.0 / 7.0 * mu_r * kG;
    const double t_end = std::min(0.5, 0.8 * v0 / -a_expect);  // stop well before it halts
    const auto s = run(sim, t_end);
    const double a = slope(s, 0.05, t_end, [](const Sample& q) { return q.v.x; });
    EXPECT_NEAR(a / a_expect, 1.0, 1e-3) << mu_r;
    const Sample& last = s.back();
    EXPECT_NEAR(last.v.x - last.omega.y * kR, 0.0, 1e-3 * last.v.x) << mu_r;
  }
}

// (d) Type C rolling resistance on a slope: held below tan(theta) = mu_r,
// rolling with a = 5/7 g (sin - mu_r cos) above.
TEST(Rolling, EpsdResistanceHoldsBelowCriticalSlopeAndRollsAbove) {
  const double mu_r = 0.2, mu = 0.8;  // ample sliding friction: tan(theta) << mu
  PairInput pi = friction_only(mu);
  pi.rolling = RollingLaw::Epsd;
  pi.rolling_friction = mu_r;
  const double m = kBall.density * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double es = effective_youngs(kBall, kFloor), gs = effective_shear(kBall, kFloor);
  for (double ratio : {0.5, 0.7, 0.9}) {
    const double th = std::atan(ratio * mu_r);
    Simulation sim = make_slope(pi, th);
    const auto s = run(sim, 1.0);
    // Elastic deflection when held: tangential spring f / k_t with
    // f = m g sin, k_t = 8 G* sqrt(R d); rolling spring M / k_r with M = f R,
    // k_r = 2.25 k_n mu_r^2 R^2, k_n = 4/3 E* sqrt(R d) (Ai et al. 2011 eq. 10).
    const double n = m * kG * std::cos(th), f = m * kG * std::sin(th);
    const double d = std::pow(n / (4.0 / 3.0 * es * std::sqrt(kR)), 2.0 / 3.0);
    const double kt = 8 * gs * std::sqrt(kR * d), kn = 4.0 / 3.0 * es * std::sqrt(kR * d);
    const double kr = 2.25 * kn * mu_r * mu_r * kR * kR;
    const double x_elastic = f / kt + kR * f * kR / kr;
    const double x_free = 0.5 * 5.0 / 7.0 * kG * std::sin(th) * 1.0;  // rolling freely for 1 s
    const Sample& last = s.back();
    // Held: at rest after the transient, far from where a free sphere would be.
    EXPECT_LT(std::fabs(last.v.x), 1e-6 * kG * std::sin(th) * 1.0) << "ratio " << ratio;
    EXPECT_LT(std::fabs(last.x.x), 1e-3 * x_free) << "ratio " << ratio;
    if (ratio == 0.5) {
      // Even the dynamic overshoot of the start (damping ratio eta_r = 0.3, peak
      // ~1.4x static) stays below the limit: the sphere settles exactly at the
      // static deflection of the two springs. (At ratio 0.9 the overshoot
      // saturates the rolling spring briefly and it settles a little further.)
      EXPECT_NEAR(last.x.x / x_elastic, 1.0, 1e-3);
    }
  }
  for (double ratio : {1.5, 2.5}) {
    const double th = std::atan(ratio * mu_r);
    Simulation sim = make_slope(pi, th);
    const auto s = run(sim, 0.4);
    const double a = slope(s, 0.1, 0.4, [](const Sample& q) { return q.v.x; });
    EXPECT_NEAR(a / (5.0 / 7.0 * kG * (std::sin(th) - mu_r * std::cos(th))), 1.0, 1e-3) << "ratio " << ratio;
  }
}

}  // namespace
}  // namespace demix
