#pragma once
// The growth-distance solver behind the superquadric contacts
// (shape/superquadric_contact.hpp explains the definition and the method):
// min over X of max(g_a(X), g_b(X)) for a superquadric a and a convex body b
// (superquadric, sphere, pillar) of shape/convex_body.hpp. A template so each
// pair of body types gets its own inlined code.
#include <algorithm>
#include <cmath>

#include "shape/convex_body.hpp"
#include "shape/local_contact.hpp"
#include "shape/superquadric_contact.hpp"

namespace demix::growth {

inline constexpr int kMaxNewton = 40;        // Newton iterations before the fallback
inline constexpr int kMaxHalvings = 4;       // line-search halvings per step (and per regularisation)
inline constexpr int kMaxEllipsoid = 800;    // ellipsoid-method steps (3D: 8 steps per e-fold of volume)
inline constexpr int kMaxPolish = 10;        // Newton iterations after the fallback
inline constexpr double kTolAngle = 1e-11;   // |mu grad g_a + (1-mu) grad g_b| / (mu |grad g_a| + (1-mu) |grad g_b|)
inline constexpr double kTolEqual = 1e-13;   // |g_a - g_b| / max(g_a, g_b)

struct State {
  Vec3 x;
  double mu = 0.5;
  WorldGauge a, b;
  double merit = 0;
  bool converged = false;
};

// The residual of the optimality conditions at s (gauges already evaluated).
inline void measure(State& s) {
  const Vec3 r = s.a.grad * s.mu + s.b.grad * (1 - s.mu);
  const double sg = s.mu * norm(s.a.grad) + (1 - s.mu) * norm(s.b.grad);
  const double gmax = std::max(s.a.value, s.b.value);
  const double angle = norm(r) / sg, equal = (s.a.value - s.b.value) / gmax;
  s.merit = angle * angle + equal * equal;
  s.converged = angle <= kTolAngle && std::fabs(equal) <= kTolEqual;
}

template <class A, class B>
void evaluate(const A& a, const B& b, State& s, NarrowPhaseCounts& counts) {
  s.a = a.gauge_at(s.x);
  s.b = b.gauge_at(s.x);
  counts.evaluations += 2;
  measure(s);
}

// The multiplier that best balances the two gradients at x (least squares).
inline double balance(const Vec3& ga, const Vec3& gb) {
  const Vec3 d = ga - gb;
  const double dd = norm2(d);
  if (!(dd > 0)) return 0.5;
  return std::clamp(-dot(gb, d) / dd, 1e-9, 1 - 1e-9);
}

// Unit normal from b towards a at the current point: the two scaled
// surfaces' normals, averaged (they are opposite at the solution).
inline Vec3 normal_of(const State& s) {
  return normalized(s.b.grad / norm(s.b.grad) - s.a.grad / norm(s.a.grad));
}

// Solves the 4x4 system m x = rhs by Gaussian elimination with partial
// pivoting. False if singular.
inline bool solve4(double m[4][4], double rhs[4], double x[4]) {
  for (int c = 0; c < 4; ++c) {
    int p = c;
    for (int i = c + 1; i < 4; ++i)
      if (std::fabs(m[i][c]) > std::fabs(m[p][c])) p = i;
    if (!(std::fabs(m[p][c]) > 0)) return false;
    if (p != c) {
      for (int j = 0; j < 4; ++j) std::swap(m[c][j], m[p][j]);
      std::swap(rhs[c], rhs[p]);
    }
    for (int i = c + 1; i < 4; ++i) {
      const double f = m[i][c] / m[c][c];
      for (int j = c; j < 4; ++j) m[i][j] -= f * m[c][j];
      rhs[i] -= f * rhs[c];
    }
  }
  for (int i = 3; i >= 0; --i) {
    double v = rhs[i];
    for (int j = i + 1; j < 4; ++j) v -= m[i][j] * x[j];
    x[i] = v / m[i][i];
  }
  return std::isfinite(x[0] + x[1] + x[2] + x[3]);
}

// Newton iterations from s; returns true when converged. `cap` bounds a
// step, `length` scales positions against the multiplier.
//
// The residual F = (mu grad g_a + (1 - mu) grad g_b, g_a - g_b), weighted to
// the dimensionless (angle, equal) of measure(), has the symmetric Jacobian
// J = [[mu H_a + (1 - mu) H_b, d], [d^T, 0]], d = grad g_a - grad g_b. The
// step solves (J^T J + lambda I) dz = -J^T F (Levenberg-Marquardt on the
// squared residual): with lambda ~ 0 it is Newton's step, and as lambda grows
// it turns into a short step down the residual's gradient, which always
// lowers it: the fallback when the Newton step does not (along a nearly flat
// face the quadratic model is poor).
template <class A, class B>
bool newton(const A& a, const B& b, State& s, int max_iterations, double cap, NarrowPhaseCounts& counts,
            bool& separated) {
  const double length = cap;
  for (int it = 0; it < max_iterations; ++it) {
    if (s.converged) return true;
    // A proof of separation ends the search: on the current normal the
    // projections do not overlap.
    if (std::max(s.a.value, s.b.value) > 1) {
      const Vec3 n = normal_of(s);
      counts.evaluations += 2;
      const double hsum = a.support_about_centre(-n) + b.support_about_centre(n), gap = dot(n, a.centre - b.centre);
      if (hsum <= gap) {
        separated = true;
        s.a.value = s.b.value = gap / hsum;  // report the lower bound on sigma* this axis proves
        return false;
      }
    }
    ++counts.iterations;
    // Weighted residual and Jacobian (rows by 1/sg and 1/gmax, position columns by length).
    const double sg = s.mu * norm(s.a.grad) + (1 - s.mu) * norm(s.b.grad);
    const double gmax = std::max(s.a.value, s.b.value);
    const Mat3 h = s.a.hess * s.mu + s.b.hess * (1 - s.mu);
    const Vec3 d = s.a.grad - s.b.grad;
    const Vec3 r = s.a.grad * s.mu + s.b.grad * (1 - s.mu);
    double jac[4][4], f[4];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) jac[i][j] = h(i, j) * length / sg;
      jac[i][3] = d[i] / sg;
      jac[3][i] = d[i] * length / gmax;
      f[i] = r[i] / sg;
    }
    jac[3][3] = 0;
    f[3] = (s.a.value - s.b.value) / gmax;
    double jtj[4][4], jtf[4], trace_jtj = 0;
    for (int i = 0; i < 4; ++i) {
      jtf[i] = 0;
      for (int k = 0; k < 4; ++k) jtf[i] += jac[k][i] * f[k];
      for (int j = 0; j < 4; ++j) {
        jtj[i][j] = 0;
        for (int k = 0; k < 4; ++k) jtj[i][j] += jac[k][i] * jac[k][j];
      }
      trace_jtj += jtj[i][i];
    }
    bool accepted = false;
    for (double lambda = 1e-14 * trace_jtj; !accepted && lambda < 1e3 * trace_jtj; lambda *= 100) {
      double m[4][4], rhs[4], dz[4];
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) m[i][j] = jtj[i][j];
        m[i][i] += lambda;
        rhs[i] = -jtf[i];
      }
      if (!solve4(m, rhs, dz)) continue;
      Vec3 dx = Vec3{dz[0], dz[1], dz[2]} * length;
      double dmu = dz[3];
      const double len = norm(dx);
      if (len > cap) {
        dx *= cap / len;
        dmu *= cap / len;
      }
      double t = 1;
      for (int k = 0; k <= kMaxHalvings && !accepted; ++k, t *= 0.5) {
        State trial;
        trial.x = s.x + dx * t;
        trial.mu = std::clamp(s.mu + dmu * t, 1e-9, 1 - 1e-9);
        evaluate(a, b, trial, counts);
        // The squared residual with this iteration's weights (the quantity
        // the step is a descent direction for).
        const Vec3 rt = trial.a.grad * trial.mu + trial.b.grad * (1 - trial.mu);
        const double et = (trial.a.value - trial.b.value) / gmax;
        if (norm2(rt) / (sg * sg) + et * et < s.merit || trial.converged) {
          s = trial;
          accepted = true;
        }
      }
    }
    if (!accepted) return false;
  }
  return s.converged;
}

// The ellipsoid method on the convex max(g_a, g_b), from a ball that holds
// the minimiser; keeps the best point in s.
template <class A, class B>
void ellipsoid(const A& a, const B& b, State& s, const Vec3& centre, double radius, NarrowPhaseCounts& counts) {
  Vec3 xc = centre;
  Mat3 p = Mat3::identity() * (radius * radius);
  State best = s;
  double best_value = std::max(s.a.value, s.b.value);
  for (int it = 0; it < kMaxEllipsoid; ++it) {
    ++counts.fallback_iterations;
    const double ga = a.gauge_value(xc), gb = b.gauge_value(xc);
    counts.evaluations += 2;
    const double value = std::max(ga, gb);
    if (value < best_value) {
      best_value = value;
      best.x = xc;
    }
    const Vec3 sub = ga >= gb ? a.gauge_at(xc).grad : b.gauge_at(xc).grad;
    ++counts.evaluations;
    const Vec3 ps = p * sub;
    const double width = std::sqrt(std::max(0.0, dot(sub, ps)));
    if (!(width > 1e-13 * value)) break;  // max(g) at xc is within width of the minimum
    const Vec3 gt = ps / width;           // P g / sqrt(g^T P g)
    xc -= gt * 0.25;                       // 1 / (n + 1), n = 3
    p = (p - outer(gt, gt) * 0.5) * (9.0 / 8.0);
  }
  best.a = a.gauge_at(best.x);
  best.b = b.gauge_at(best.x);
  counts.evaluations += 2;
  best.mu = balance(best.a.grad, best.b.grad);
  s = best;
}

// The pair proved apart on the axis n (a's frame; hsum <= gap, as solve()
// and separation_on_lanes test it): not touching, the normal, and gap / hsum
// as the lower bound on sigma* it proves; the warm start keeps the axis.
inline void apart_on_axis(const Mat3& rot, const Vec3& n, double hsum, double gap, PairWarmStart* warm,
                          PairContact& out) {
  out.normal = rot * n;
  out.growth = gap / hsum;
  if (warm) {
    warm->normal_in_i = n;
    warm->has_normal = true;
    warm->growth = out.growth;
    warm->forget_drift();
    warm->apart_reach = 0;  // the lanes' caller records its own proofs
  }
}

// The warm start after a solution (x the midway point, mu the multiplier, n
// the normal, all in a's frame; sigma sigma*): the next call starts there,
// moved on by this call's change when the pair touched at both (drift).
inline void remember_solution(const Vec3& x, double mu, const Vec3& n, double sigma, bool touching,
                              PairWarmStart& warm) {
  const bool continued = warm.has_midway && warm.growth < 1 && touching;
  const Vec3 d = continued ? x - warm.midway_in_i : Vec3{};
  for (int k = 0; k < 3; ++k) warm.drift[k] = static_cast<float>(d[k]);
  warm.mu_drift = continued ? static_cast<float>(mu - warm.mu) : 0.0f;
  warm.has_midway = warm.has_normal = true;
  warm.apart_reach = 0;
  warm.midway_in_i = x;
  warm.normal_in_i = n;
  warm.mu = mu;
  warm.growth = sigma;
}

// The contact from local_contact()'s c at the midway point x (a's frame) in
// the world; the warm start keeps the solution.
inline void place_contact(const PlacedSuperquadric& a_world, const Vec3& x, double mu, const LocalContactT<double>& c,
                          bool separated, PairWarmStart* warm, PairContact& out) {
  const Mat3& rot = a_world.rotation;
  const Vec3& n = c.normal;
  const double sigma = c.sigma;
  out.normal = rot * n;
  out.midway = a_world.centre + rot * x;
  out.growth = sigma;
  out.gauge_slope = c.slope;
  out.touching = !separated && sigma < 1;
  out.point_i = a_world.centre + rot * c.pa;
  out.point_j = a_world.centre + rot * c.pb;
  out.overlap = c.overlap;
  out.point = a_world.centre + rot * c.point;
  if (warm) remember_solution(x, mu, n, sigma, out.touching, *warm);
}

// The contact from a solution in the body frame of superquadric a_world
// (x the midway point, mu the multiplier, the gauges' values and gradients
// there, b_centre b's centre in that frame), in the world; the warm start
// keeps the solution.
inline void contact_at(const PlacedSuperquadric& a_world, const Vec3& b_centre, const Vec3& x, double mu,
                       double value_a, double value_b, const Vec3& grad_a, const Vec3& grad_b, bool separated,
                       PairWarmStart* warm, PairContact& out) {
  const LocalContactT<double> c = local_contact<double>(b_centre, x, value_a, value_b, grad_a, grad_b);
  place_contact(a_world, x, mu, c, separated, warm, out);
}

// The pair solver, in the body frame of superquadric a_world (b moved there),
// results back in the world.
template <class B>
PairContact solve(const PlacedSuperquadric& a_world, const B& b_world, PairWarmStart* warm) {
  const LocalSuperquadric a{a_world.shape, {}};
  const B b = in_frame_of(a_world, b_world);
  const Mat3& rot = a_world.rotation;
  PairContact out;
  NarrowPhaseCounts& counts = out.counts;
  const Vec3 delta = b.centre;  // from a's centre (the origin) to b's
  const double dist = norm(delta);
  // A quick proof of separation on the warm normal or the line of centres,
  // unless the pair touched last time.
  if (!(warm && warm->has_midway && warm->growth < 1)) {
    Vec3 n = dist > 0 ? -delta / dist : Vec3{0, 0, 1};
    if (warm && warm->has_normal) n = warm->normal_in_i;
    counts.evaluations += 2;
    const double hsum = a.support_about_centre(-n) + b.support_about_centre(n);
    const double gap = -dot(n, b.centre);  // n . (c_a - c_b)
    if (hsum <= gap) {
      apart_on_axis(rot, n, hsum, gap, warm, out);
      return out;
    }
  }
  State s;
  const bool warm_point = warm && warm->has_midway && dist > 0;
  if (warm_point) {
    s.x = warm->midway_in_i;
    s.mu = warm->mu;
  } else if (dist > 0) {
    // The solution on the segment between the centres: g_a = w alpha and
    // g_b = (1 - w) beta there, equal at w = beta / (alpha + beta) (exact for spheres).
    const double alpha = a.gauge_value(b.centre), beta = b.gauge_value(a.centre);
    counts.evaluations += 2;
    s.x = delta * (beta / (alpha + beta));
  } else {
    s.x = Vec3{0, 0, 1e-9 * a.bounding_radius()};  // coincident centres: any direction
  }
  evaluate(a, b, s, counts);
  if (!warm_point) {
    s.mu = balance(s.a.grad, s.b.grad);
    measure(s);
  }
  const double size = std::min(a.bounding_radius(), b.bounding_radius());
  bool separated = false;
  bool ok = newton(a, b, s, kMaxNewton, 0.25 * size, counts, separated);
  if (!ok && !separated) {
    // The minimiser lies in both bodies scaled by the best max(g) so far, so
    // in the ball about a's centre of radius max(g) times a's bounding radius.
    const double g = std::max(s.a.value, s.b.value);
    const bool use_a = a.bounding_radius() <= b.bounding_radius();
    ellipsoid(a, b, s, use_a ? a.centre : b.centre, g * (use_a ? a.bounding_radius() : b.bounding_radius()),
              counts);
    ok = newton(a, b, s, kMaxPolish, 0.25 * size, counts, separated) || s.converged;
  }
  counts.converged = ok || separated;
  contact_at(a_world, b.centre, s.x, s.mu, s.a.value, s.b.value, s.a.grad, s.b.grad, separated, warm, out);
  return out;
}

}  // namespace demix::growth
