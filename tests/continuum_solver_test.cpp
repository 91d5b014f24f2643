// The continuum segregation solvers against the closed-form solutions of
// Gray & Thornton (2005), Gray & Chugunov (2006) and Gray & Ancey (2011);
// conservation, boundedness and the measured order of convergence
// (docs/continuum.md states the orders measured here).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numeric>

#include "continuum/flow.hpp"
#include "continuum/solver.hpp"

namespace demix::continuum {
namespace {

// A column z in [0, 1] of n cells, solid fraction 1, no bulk flow; species 0
// large (rising), 1 small, segregating at S (Gray & Thornton's flux
// S phi (1 - phi), phi the small species' concentration).
Solver column(int n, double S, double D, Scheme scheme, const std::function<double(double)>& small_at) {
  Grid g;
  g.nz = n;
  g.dz = 1.0 / n;
  Transport t;
  t.pairs = {{0, 1, S, 0}};
  t.diffusion = D;
  SolverOptions o;
  o.scheme = scheme;
  Solver s(g, Flow{}, t, o);
  std::vector<std::vector<double>> phi(2, std::vector<double>(n));
  for (int k = 0; k < n; ++k) {
    phi[1][k] = small_at(g.zc(k));
    phi[0][k] = 1 - phi[1][k];
  }
  s.set_state(phi);
  return s;
}

// Cell average of f over each cell of the column (midpoint rule on 64 points:
// exact for the piecewise-constant solutions to 1/64 of a jump per cell).
double l1_error(const Solver& s, const std::function<double(double)>& exact) {
  const Grid& g = s.grid();
  double e = 0;
  for (int k = 0; k < g.nz; ++k) {
    double avg = 0;
    for (int q = 0; q < 64; ++q) avg += exact(g.z_face(k) + (q + 0.5) / 64 * g.dz);
    e += std::fabs(s.concentration(1, k) - avg / 64) * g.dz;
  }
  return e;
}

// Gray & Thornton (2005): a homogeneous mixture phi0 without diffusion. A
// pure layer of small particles grows from the base behind the shock
// z = S phi0 t, a pure layer of large ones from the top behind
// z = 1 - S (1 - phi0) t; they meet at t = 1/S at z = phi0.
double homogeneous_exact(double z, double t, double S, double phi0) {
  if (t >= 1 / S) return z < phi0 ? 1.0 : 0.0;
  if (z < S * phi0 * t) return 1.0;
  if (z > 1 - S * (1 - phi0) * t) return 0.0;
  return phi0;
}

TEST(GrayThornton, HomogeneousStartFormsTwoShocksThatMeetAtOneOverS) {
  const double S = 1.0, phi0 = 0.3;
  for (Scheme scheme : {Scheme::Upwind, Scheme::Muscl}) {
    const int n = 400;
    const double h = 1.0 / n;
    Solver s = column(n, S, 0, scheme, [](double) { return 0.3; });
    for (double t : {0.2, 0.5, 0.8, 1.0, 1.5}) {
      s.advance_to(t / S);
      const double e = l1_error(s, [&](double z) { return homogeneous_exact(z, t / S, S, phi0); });
      // Each shock (jumps 1 - phi0 and phi0) is smeared over a few cells: L1 <= 3 h (sum of the jumps = 1).
      EXPECT_LT(e, 3 * h) << "t = " << t << (scheme == Scheme::Upwind ? " upwind" : " muscl");
    }
    // The interface after completion sits at z = phi0: the small particles' volume below it.
    double below = 0;
    for (int k = 0; k < n; ++k) below += s.concentration(1, k) * h * (s.grid().zc(k) < phi0);
    EXPECT_NEAR(below, phi0, 2 * h);
  }
}

// Gray & Thornton (2005), inverse grading: small particles (concentration
// 1) over large ones, the interface at z0 = 1 - phi0. A rarefaction fan
// phi = (1 + (z - z0)/(S t))/2 opens from z0; once its edges reach the top
// (t1 = phi0 / S) and the base (t2 = (1 - phi0)/S), shocks run back into it:
// z - z0 = -S t + 2 sqrt(phi0 S t) from the top, z - z0 = S t - 2 sqrt((1 -
// phi0) S t) from the base (Rankine-Hugoniot with the fan, from the shock's
// start). They meet at t = (1 + 2 sqrt(phi0 (1 - phi0)))/S, when segregation
// is complete.
double inverse_exact(double z, double t, double S, double phi0) {
  const double z0 = 1 - phi0, t1 = phi0 / S, t2 = (1 - phi0) / S;
  const double tc = (1 + 2 * std::sqrt(phi0 * (1 - phi0))) / S;
  if (t >= tc) return z < phi0 ? 1.0 : 0.0;
  // Above the fan: the initial small layer until the fan reaches the top,
  // then the large particles gathered there behind the top shock.
  const double top = t <= t1 ? z0 + S * t : z0 - S * t + 2 * std::sqrt(phi0 * S * t);
  if (z > top) return t <= t1 ? 1.0 : 0.0;
  // Below it: the initial large layer, then the small ones gathered at the base.
  const double base = t <= t2 ? z0 - S * t : z0 + S * t - 2 * std::sqrt((1 - phi0) * S * t);
  if (z < base) return t <= t2 ? 0.0 : 1.0;
  return 0.5 * (1 + (z - z0) / (S * t));
}

TEST(GrayThornton, InverseGradingOpensAFanAndCompletesAtTheClosedFormTime) {
  const double S = 2.0, phi0 = 0.35;
  const double tc = (1 + 2 * std::sqrt(phi0 * (1 - phi0))) / S;
  for (Scheme scheme : {Scheme::Upwind, Scheme::Muscl}) {
    const int n = 400;
    const double h = 1.0 / n;
    Solver s = column(n, S, 0, scheme, [&](double z) { return z > 1 - phi0 ? 1.0 : 0.0; });
    // Before the fan reaches the top (t1 = phi0 / S = 0.175) the profile is the
    // fan; later one or two shocks bound it; after tc it is two pure layers.
    for (double t : {0.1, 0.3, 0.5, 0.7, 0.95 * tc, 1.3 * tc}) {
      s.advance_to(t);
      const double e = l1_error(s, [&](double z) { return inverse_exact(z, t, S, phi0); });
      // Second order: the fan's corners and the shocks smear over about a
      // cell (measured L1 = 0.53 to 0.64 h for n = 100 to 1600): L1 <= h. First
      // order: a monotone scheme's error at a rarefaction's corners is
      // O(h log(1/h)) (measured 0.40 to 0.43 h log2(n)): L1 <= 0.5 h log2(n).
      const double bound = scheme == Scheme::Muscl ? h : 0.5 * h * std::log2(n);
      EXPECT_LT(e, bound) << "t = " << t << (scheme == Scheme::Upwind ? " upwind" : " muscl");
    }
  }
  // The completion time itself: small particles still above z = phi0 at 0.95 tc
  // as the closed form says, none (to the smeared shock) after tc.
  Solver s = column(800, S, 0, Scheme::Muscl, [&](double z) { return z > 1 - phi0 ? 1.0 : 0.0; });
  auto misplaced = [&]() {
    double m = 0;
    for (int k = 0; k < 800; ++k) m += s.concentration(1, k) * (s.grid().zc(k) > phi0) / 800.0;
    return m;
  };
  auto misplaced_exact = [&](double t) {
    double m = 0;
    for (int q = 0; q < 100000; ++q) {
      const double z = phi0 + (1 - phi0) * (q + 0.5) / 100000;
      m += inverse_exact(z, t, S, phi0) * (1 - phi0) / 100000;
    }
    return m;
  };
  s.advance_to(0.95 * tc);
  EXPECT_GT(misplaced_exact(0.95 * tc), 0.004);
  EXPECT_NEAR(misplaced(), misplaced_exact(0.95 * tc), 3.0 / 800);
  s.advance_to(1.05 * tc);
  EXPECT_LT(misplaced(), 2.0 / 800);
}

// Gray & Chugunov (2006): the steady balance of segregation and diffusion in
// a closed layer, Pe = S / D (depth 1), mean small concentration phi0:
// phi(z) = (1 - e^(-phi0 Pe)) / ((1 - e^(-phi0 Pe)) + (e^(-phi0 Pe) - e^(-Pe)) e^(Pe z)).
double steady_exact(double z, double phi0, double pe) {
  const double a = 1 - std::exp(-phi0 * pe), b = std::exp(-phi0 * pe) - std::exp(-pe);
  return a / (a + b * std::exp(pe * z));
}

TEST(GrayChugunov, ClosedFormGivesTheIssuesValues) {
  // For phi0 = 0.5, Pe = 10 the closed form gives phi(0) = 0.99331 and phi(1) = 0.006693.
  EXPECT_NEAR(steady_exact(0, 0.5, 10), 0.99331, 5e-6);
  EXPECT_NEAR(steady_exact(1, 0.5, 10), 0.006693, 5e-7);
}

double steady_error(int n, Scheme scheme, double* mean_small = nullptr) {
  const double S = 1.0, pe = 10, phi0 = 0.5;
  Solver s = column(n, S, S / pe, scheme, [&](double) { return phi0; });
  // Diffusive time 1/D = 10: relaxed to the steady state by t = 10 (the
  // change from t = 8 to t = 10 is below 1e-6, a tenth of the finest error).
  s.advance_to(10.0);
  double e = 0, m = 0;
  for (int k = 0; k < n; ++k) {
    // Cell average of the closed form (Gauss-Legendre, 3 points: exact to h^6).
    const double zc = s.grid().zc(k), hh = 0.5 / n, q = std::sqrt(0.6);
    const double avg = (5 * steady_exact(zc - q * hh, phi0, pe) + 8 * steady_exact(zc, phi0, pe) +
                        5 * steady_exact(zc + q * hh, phi0, pe)) / 18;
    e += std::fabs(s.concentration(1, k) - avg) / n;
    m += s.concentration(1, k) / n;
  }
  if (mean_small) *mean_small = m;
  return e;
}

TEST(GrayChugunov, SteadyStateConvergesAtTheStatedOrder) {
  for (Scheme scheme : {Scheme::Upwind, Scheme::Muscl}) {
    std::vector<double> errors;
    for (int n : {16, 32, 64, 128}) {
      double m = 0;
      errors.push_back(steady_error(n, scheme, &m));
      EXPECT_NEAR(m, 0.5, 1e-12);  // the small particles' volume is conserved to round-off
    }
    const double order = std::log2(errors[2] / errors[3]);
    std::printf("steady state %s: L1 errors %.3g %.3g %.3g %.3g, order %.2f\n",
                scheme == Scheme::Upwind ? "upwind" : "muscl", errors[0], errors[1], errors[2], errors[3], order);
    if (scheme == Scheme::Upwind) {
      EXPECT_GT(order, 0.9);
    } else {
      EXPECT_GT(order, 1.8);
    }
    EXPECT_LT(errors[3], errors[0]);
  }
}

// Gray & Ancey (2011): with one of three species absent the multi-component
// model is the binary one, to the last bit with the same steps.
TEST(GrayAncey, AbsentSpeciesReducesToTheBinaryModel) {
  const int n = 200;
  Grid g;
  g.nz = n;
  g.dz = 1.0 / n;
  SolverOptions o;
  o.scheme = Scheme::Muscl;
  o.fixed_dt = 1e-3;
  Transport two;
  two.species = 2;
  two.pairs = {{0, 1, 1.5, 0}};
  two.diffusion = 0.01;
  Transport three = two;
  three.species = 3;
  three.pairs = {{0, 1, 1.5, 0}, {0, 2, 0.7, 0}, {1, 2, 0.4, 0}};
  Solver a(g, Flow{}, two, o), b(g, Flow{}, three, o);
  std::vector<std::vector<double>> p2(2, std::vector<double>(n)), p3(3, std::vector<double>(n, 0.0));
  for (int k = 0; k < n; ++k) {
    p2[0][k] = p3[0][k] = 0.2 + 0.6 * g.zc(k) * g.zc(k);
    p2[1][k] = p3[1][k] = 1 - p2[0][k];
  }
  a.set_state(p2);
  b.set_state(p3);
  a.advance_to(0.5);
  b.advance_to(0.5);
  ASSERT_EQ(a.steps(), b.steps());
  for (int k = 0; k < n; ++k) {
    EXPECT_EQ(a.phi(0, k), b.phi(0, k));
    EXPECT_EQ(a.phi(1, k), b.phi(1, k));
    EXPECT_EQ(b.phi(2, k), 0.0);
  }
}

// Without diffusion three species sort into pure layers, the largest on top,
// each as thick as its share (Gray & Ancey 2011); the fractions sum to one to
// round-off throughout and stay in [0, 1].
TEST(GrayAncey, WithoutDiffusionThreeSpeciesFormPureLayersOrderedBySize) {
  const int n = 300;
  const double h = 1.0 / n;
  Grid g;
  g.nz = n;
  g.dz = h;
  Transport t;
  t.species = 3;  // 0 large, 1 medium, 2 small
  t.pairs = {{0, 1, 1.0, 0}, {0, 2, 2.0, 0}, {1, 2, 1.0, 0}};
  for (Scheme scheme : {Scheme::Upwind, Scheme::Muscl}) {
    SolverOptions o;
    o.scheme = scheme;
    Solver s(g, Flow{}, t, o);
    const double share[3] = {0.25, 0.35, 0.40};
    std::vector<std::vector<double>> p(3, std::vector<double>(n));
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < 3; ++j) p[j][k] = share[j];
    s.set_state(p);
    double worst_sum = 0, lo = 1, hi = 0;
    for (double time = 0.5; time <= 4.0; time += 0.5) {
      s.advance_to(time);
      for (int k = 0; k < n; ++k) {
        double sum = 0;
        for (int j = 0; j < 3; ++j) {
          sum += s.phi(j, k);
          lo = std::min(lo, s.phi(j, k));
          hi = std::max(hi, s.phi(j, k));
        }
        worst_sum = std::max(worst_sum, std::fabs(sum - 1));
      }
    }
    EXPECT_LT(worst_sum, 1e-13);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 1.0 + 1e-13);  // a fraction of 1 carries the round-off of the sum
    // Small at the bottom (z < 0.40), medium above (to 0.75), large on top.
    double e = 0;
    for (int k = 0; k < n; ++k) {
      const double z = s.grid().zc(k);
      const int expect = z < 0.40 ? 2 : z < 0.75 ? 1 : 0;
      for (int j = 0; j < 3; ++j) e += std::fabs(s.concentration(j, k) - (j == expect)) * h;
    }
    EXPECT_LT(e, 3 * 2 * h * 2);  // two interfaces, each smeared over a few cells, counted in both species
    auto v = s.volumes();
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(v[j], share[j], 1e-13);
  }
}

// Fan et al. (2014): w = S gamma_dot (1 - c), D = 0.042 gamma_dot dbar^2. With
// a uniform shear rate gamma and equal diameters d this is Gray & Thornton's
// model with S_GT = S gamma and D = 0.042 gamma d^2: the two solvers agree to
// round-off, and the steady state is Gray & Chugunov's with
// Pe = S / (0.042 d^2) whatever the shear rate.
TEST(FanShearDriven, UniformShearIsGrayThorntonWithSGammaAndItsPecletNumber) {
  const int n = 50;
  const double d = 1.0, S = 10 * 0.042 * d * d;  // Pe = 10 on a layer of depth 1
  for (double gamma : {0.5, 5.0}) {
    Grid g;
    g.nz = n;
    g.dz = 1.0 / n;
    Flow f;
    f.shear_rate.assign(n, gamma);
    Transport t;
    t.pairs = {{0, 1, 0, S}};
    t.diffusion_shear = 0.042;
    t.diameter = {d, d};
    Transport same;
    same.pairs = {{0, 1, S * gamma, 0}};
    same.diffusion = 0.042 * gamma * d * d;
    SolverOptions o;
    o.scheme = Scheme::Muscl;
    Solver fan(g, f, t, o), gt(g, Flow{}, same, o);
    std::vector<std::vector<double>> p(2, std::vector<double>(n, 0.5));
    fan.set_state(p);
    gt.set_state(p);
    const double t_diff = 1 / same.diffusion;  // diffusive time of the layer
    fan.advance_to(0.3 * t_diff);
    gt.advance_to(0.3 * t_diff);
    for (int k = 0; k < n; ++k) EXPECT_NEAR(fan.phi(1, k), gt.phi(1, k), 1e-13);
    fan.advance_to(8 * t_diff);
    double e = 0;
    for (int k = 0; k < n; ++k)
      e = std::max(e, std::fabs(fan.concentration(1, k) - steady_exact(fan.grid().zc(k), 0.5, 10)));
    // Second order at h = 0.02 (Pe h = 0.2): the GrayChugunov test measures
    // about 0.2 (Pe h)^2 at the steepest point of the profile.
    EXPECT_LT(e, 0.2 * 0.04) << "gamma " << gamma;
  }
}

// A chute (Gray & Thornton 2005): steady uniform flow u along x, a
// homogeneous mixture phi0 entering at x = 0. The steady field is the 1D
// solution with t = x / u: shocks at z = S phi0 x / u and z = H - S (1 - phi0) x / u.
TEST(GrayThornton, SteadyChuteFlowHasTheShockLinesOfTheColumn) {
  const int nx = 100, nz = 50;
  Grid g;
  g.nx = nx;
  g.nz = nz;
  g.dx = 2.0 / nx;  // x in [0, 2]
  g.dz = 1.0 / nz;  // depth 1
  const double u = 1.0, S = 0.8, phi0 = 0.4;
  Flow f = chute_flow(g, ChuteProfile::Uniform, u, u);
  Transport t;
  t.pairs = {{0, 1, S, 0}};
  SolverOptions o;
  o.scheme = Scheme::Muscl;
  Solver s(g, f, t, o);
  std::vector<std::vector<double>> p(2, std::vector<double>(g.cells()));
  for (int c = 0; c < g.cells(); ++c) {
    p[1][c] = phi0;
    p[0][c] = 1 - phi0;
  }
  s.set_state(p);
  s.set_inflow({1 - phi0, phi0});
  s.advance_to(3.0);  // one and a half transit times
  for (double x : {0.5, 1.0, 1.5}) {
    const int i = static_cast<int>(x / g.dx);
    double e = 0;
    for (int k = 0; k < nz; ++k)
      e += std::fabs(s.concentration(1, g.cell(i, k)) - homogeneous_exact(g.zc(k), g.xc(i) / u, S, phi0)) * g.dz;
    EXPECT_LT(e, 0.03) << "x = " << x;  // the two shocks smeared by the transverse numerical diffusion
  }
  // In steady state what enters leaves: inflow volume rate = outflow rate, per species.
  const auto in0 = s.inflowed(), out0 = s.outflow();
  s.advance_to(3.5);
  for (int j = 0; j < 2; ++j)
    EXPECT_NEAR((s.outflow()[j] - out0[j]) / (s.inflowed()[j] - in0[j]), 1.0, 1e-3);
}

TEST(Flow, StreamFunctionFacesAreDivergenceFreeInBothGeometries) {
  for (Geometry geo : {Geometry::Cartesian, Geometry::Axisymmetric}) {
    Grid g;
    g.geometry = geo;
    g.nx = 30;
    g.nz = 40;
    g.dx = 0.01;
    g.dz = 0.0125;
    Flow f = stream_function_flow(g, [](double x, double z) { return std::sin(3 * x) * std::cos(2 * z) * x * x; },
                                  FlowKind::Mixture);
    double worst = 0, scale = 0;
    const auto div = divergence(g, f);
    for (int c = 0; c < g.cells(); ++c) worst = std::max(worst, std::fabs(div[c]));
    for (double v : f.fz) scale = std::max(scale, std::fabs(v));
    EXPECT_LT(worst, 1e-14 * scale * 10);
  }
}

}  // namespace
}  // namespace demix::continuum

namespace demix::continuum {
namespace {

// Blocks of rows fixed whatever the thread count: 1 and 3 threads give the
// same bits (a silo discharge on rings, muscl, with segregation and diffusion).
TEST(ContinuumThreads, AnyThreadCountGivesTheSameBits) {
  Grid g;
  g.geometry = Geometry::Axisymmetric;
  g.nx = 12;
  g.nz = 30;
  g.dx = 0.005;
  g.dz = 0.005;
  SiloShape shape;
  shape.r_outlet = 0.015;
  shape.radius = 0.06;
  shape.hopper_half_angle_deg = 30;
  shape.top = 0.15;
  g.inside.assign(g.cells(), 0);
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) g.inside[g.cell(i, k)] = g.x_face(i) < shape.wall_radius(g.zc(k));
  const Flow f = nedderman_tuzun_flow(g, shape, 0.01, 2e-4);
  Transport t;
  t.pairs = {{1, 0, 0.01, 1e-3}};
  t.diffusion = 1e-6;
  std::vector<std::vector<double>> phi(2, std::vector<double>(g.cells(), 0.0));
  for (int c = 0; c < g.cells(); ++c)
    if (g.is_inside(c)) {
      phi[0][c] = 0.6 * (c % 7) / 7.0;
      phi[1][c] = 0.6 - phi[0][c];
    }
  std::vector<double> result[2];
  for (int run = 0; run < 2; ++run) {
    SolverOptions o;
    o.scheme = Scheme::Muscl;
    o.threads = run == 0 ? 1 : 3;
    Solver s(g, f, t, o);
    s.set_state(phi);
    s.advance_to(0.3);
    for (int c = 0; c < g.cells(); ++c) result[run].push_back(s.phi(0, c));
    result[run].push_back(s.outflow()[0]);
  }
  ASSERT_EQ(result[0].size(), result[1].size());
  for (std::size_t k = 0; k < result[0].size(); ++k) EXPECT_EQ(result[0][k], result[1][k]) << k;
}

}  // namespace
}  // namespace demix::continuum
