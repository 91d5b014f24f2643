#include "shape/growth_lanes.hpp"

#include <algorithm>
#include <utility>

#include "core/lane_math.hpp"
#include "shape/growth_distance.hpp"

namespace demix::growth {
namespace {

using V3 = Vec3T<Lanes>;

// A gauge with its gradient, and what its Hessian is made of: the Hessian
// itself is needed only where another Newton step follows, and most calls
// end at the first trial point (body types' hessian(), below, build it from
// these with the same operations in the same order, so the same bits).
struct GaugeLanes {
  Lanes value;
  V3 grad;
  LaneMask undefined;  // the gauge's point was the body's centre
  // Superquadric: f = (p - 1) / N, the signed scaled gradient gs and the
  // diagonal terms w2 (scaled_gauge). Sphere: f = 1 / (r |v|), gs = v / |v|.
  Lanes f;
  Lanes gs[3], w2[3];
  // Superquadric: the powers behind the value, from which the next point's
  // are taken by series (scaled_gauge's `near`): the two components other
  // than the largest (o1, o2 in index order) as t = o / m with h = t^(p-2),
  // the sum of the t^p and its root sum^(1/p).
  Lanes t1, t2, h1, h2, sum, root;
};

// A Newton step's trial point takes its powers by series from its start's
// (core/lane_math.hpp, BinomialSeries): on the settled superquadric bed the
// step moves the components by 1e-6 to 1e-4 of themselves and their sum by
// less, and a series of multiply-adds costs a fraction of an exp(e log t)
// (two of a gauge's three powers and its root, for half of a touching pair's
// gauge evaluations).
// The components' h = t^(p-2) to d^9, within binomial9_reach(p - 2) (2^-6
// up to n = 11, 2^-9 up to n = 20); the root sum^(1/p) to d^6 within 2^-10.
using PowerSeries = BinomialSeries<9>;
using RootSeries = BinomialSeries<6>;

// A body's exponents with their series: p - 2 for the components' h, 1 / p
// for the root.
struct Exponents {
  Lanes p, inv_p;
  PowerSeries of_h;
  RootSeries of_root;
  Lanes power_reach;  // binomial9_reach(p - 2), per lane
  // Kept per thread and per body (`which`) from the last batch: a bed's
  // batches mostly repeat the exponents of the one before (one blocky
  // species), and the series' coefficients are a few dozen operations. The
  // reference holds until this thread's next call with the same `which` (one
  // first body and one second body are loaded per batch, one batch at a time).
  static const Exponents& of(const Lanes& p, int which) {
    thread_local Exponents kept[2];
    thread_local bool filled[2] = {false, false};
    Exponents& e = kept[which];
    if (!filled[which] || !all_lanes(e.p == p)) {
      e.p = p;
      e.inv_p = 1 / p;
      e.of_h = PowerSeries::of(p - 2);
      e.of_root = RootSeries::of(e.inv_p);
      e.power_reach = binomial9_reach(p - 2);
      filled[which] = true;
    }
    return e;
  }
};

// The Hessian of scaled_gauge's gauge, in the body frame: D (f (W2 - gs gs^T)) D.
void scaled_hessian(const GaugeLanes& g, const V3& inv_axes, Lanes hess[3][3]) {
  const Lanes ia[3] = {inv_axes.x, inv_axes.y, inv_axes.z};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Lanes h = -g.f * g.gs[i] * g.gs[j];
      if (i == j) h += g.f * g.w2[i];
      hess[i][j] = h * ia[i] * ia[j];
    }
}

// The equal-exponent gauge N_p(v) of shape/lp_norm.hpp at the scaled point
// v = (x/a, y/b, z/c), then back to the body frame's coordinates (grad by
// D = diag(1/a, 1/b, 1/c); the Hessian's parts for scaled_hessian). The same
// formulas as lp_norm<3> (the components divided by the largest m before the
// powers), arranged to take few divisions (a division of eight lanes costs as
// much as several multiplications): with t_i = |v_i| / m the power taken is
// h_i = t_i^(p-2), and t_i^(p-1) = h_i t_i and t_i^p = h_i t_i t_i follow from
// it, so the gradient's |v_i|^(p-1) / |v_i| needs no 1 / |v_i|; 1 / sum and
// 1 / N come from one reciprocal; inv_p is 1 / p, taken once per batch.
GaugeLanes scaled_gauge(const V3& x, const V3& inv_axes, const Exponents& ex, const GaugeLanes* near) {
  const Lanes& p = ex.p;
  GaugeLanes r;
  const Lanes v[3] = {x.x * inv_axes.x, x.y * inv_axes.y, x.z * inv_axes.z};
  Lanes av[3];
  for (int i = 0; i < 3; ++i) av[i] = lane_abs(v[i]);
  const Lanes m = stdx::max(av[0], stdx::max(av[1], av[2]));
  r.undefined = !(m > 0);
  const Lanes inv_m = 1 / select(r.undefined, Lanes(1), m);
  // The largest component's powers are 1: only the other two are taken (two
  // logarithms and exponentials of three), o1 and o2 in index order. Its
  // t = |v_i| (1/m) can be 1 - 2^-53; exactly 1 is the exact value, and a
  // component tied with it gets exactly 1 too (equal components, equal powers).
  const LaneMask is0 = av[0] >= av[1] && av[0] >= av[2];
  const LaneMask is2 = !is0 && av[2] > av[1];
  const LaneMask is1 = !is0 && !is2;
  const Lanes o1 = select(is0, av[1], av[0]), o2 = select(is2, av[1], av[2]);
  const LaneMask round = p == 2;  // t^0 = 1, also at t = 0 (where (p - 2) log t is NaN)
  const Lanes t1 = select(o1 == m, Lanes(1), o1 * inv_m), t2 = select(o2 == m, Lanes(1), o2 * inv_m);
  auto exact_h = [&](const Lanes& o, const Lanes& t) {  // (o / m)^(p-2)
    return select(o == m || round, Lanes(1), lane_exp((p - 2) * lane_log(t)));
  };
  Lanes h1, h2;
  Lanes inv_sum_old(0.0);
  if (near) {
    // A point near one whose powers are known (a Newton step's trial from its
    // start): t = t_old (1 + d), h = h_old (1 + d)^(p-2) where |d| is within
    // the lane's power_reach (h is a function of t alone, so this holds whichever
    // component is now the largest); a lane outside takes the exact powers
    // (computed only when some lane needs them, so a lane's numbers never
    // depend on the others'). One reciprocal serves the two components and
    // the sum.
    const GaugeLanes& g = *near;
    const Lanes inv = 1 / (g.t1 * g.t2 * g.sum);
    const Lanes d1 = (t1 - g.t1) * (inv * g.t2 * g.sum), d2 = (t2 - g.t2) * (inv * g.t1 * g.sum);
    const LaneMask ok1 = lane_abs(d1) <= ex.power_reach, ok2 = lane_abs(d2) <= ex.power_reach;
    h1 = select(o1 == m || round, Lanes(1), g.h1 + g.h1 * ex.of_h.minus_one(d1));
    h2 = select(o2 == m || round, Lanes(1), g.h2 + g.h2 * ex.of_h.minus_one(d2));
    if (!all_lanes(ok1)) h1 = select(ok1, h1, exact_h(o1, t1));
    if (!all_lanes(ok2)) h2 = select(ok2, h2, exact_h(o2, t2));
    inv_sum_old = inv * g.t1 * g.t2;
  } else {
    h1 = exact_h(o1, t1);
    h2 = exact_h(o2, t2);
  }
  const Lanes e1 = h1 * t1, e2 = h2 * t2;  // t^(p-1)
  const Lanes pw1 = e1 * t1, pw2 = e2 * t2;  // t^p
  Lanes h[3], e[3];
  h[0] = select(is0, Lanes(1), h1);
  h[1] = select(is1, Lanes(1), select(is0, h1, h2));
  h[2] = select(is2, Lanes(1), h2);
  e[0] = select(is0, Lanes(1), e1);
  e[1] = select(is1, Lanes(1), select(is0, e1, e2));
  e[2] = select(is2, Lanes(1), e2);
  const Lanes sum = (1 + pw1) + pw2;
  Lanes root;  // sum^(1/p)
  if (near) {
    const Lanes d = (sum - near->sum) * inv_sum_old;  // sum = sum_old (1 + d)
    const LaneMask ok = lane_abs(d) <= kBinomial6RootReach;
    root = near->root + near->root * ex.of_root.minus_one(d);
    if (!all_lanes(ok)) root = select(ok, root, lane_exp(lane_log(sum) * ex.inv_p));
  } else {
    root = lane_exp(lane_log(sum) * ex.inv_p);
  }
  r.t1 = t1;
  r.t2 = t2;
  r.h1 = h1;
  r.h2 = h2;
  r.sum = sum;
  r.root = root;
  const Lanes value = m * root;
  r.value = value;
  const Lanes inv_rs = 1 / (root * sum);  // 1 / sum = root inv_rs, 1 / root = sum inv_rs
  const Lanes n_over_sum = value * root * inv_rs;
  const Lanes f = (p - 1) * inv_m * (sum * inv_rs);
  // dN/d|v_i| = t_i^(p-1) N / sum; the Hessian's diagonal part q_i^(p-2) =
  // h_i N^2 / (sum m^2), q_i = |v_i| / N (0 where the power underflowed or
  // v_i = 0 above p = 2).
  const Lanes g_scale = n_over_sum * inv_m, w_scale = g_scale * value * inv_m;
  for (int i = 0; i < 3; ++i) {
    const Lanes g = e[i] * g_scale;
    r.gs[i] = select(v[i] < 0, -g, g);
    r.w2[i] = h[i] * w_scale;
  }
  r.grad = {r.gs[0] * inv_axes.x, r.gs[1] * inv_axes.y, r.gs[2] * inv_axes.z};
  r.f = f;
  return r;
}

template <class F>
Lanes lanes_of(int count, F f) {
  return Lanes([&](auto l) { return f(std::min(static_cast<int>(l), count - 1)); });  // padding repeats the last pair
}

inline Lanes norm_lanes(const V3& v) { return lane_sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

// The support function about the centre, h(u) = N_q(a u_x, b u_y, c u_z),
// q = n / (n - 1), as support() of shape/superquadric.cpp (body frame).
Lanes support_lanes(const V3& u, const V3& half_axes, const Lanes& q) {
  const Lanes av[3] = {lane_abs(u.x * half_axes.x), lane_abs(u.y * half_axes.y), lane_abs(u.z * half_axes.z)};
  const Lanes m = stdx::max(av[0], stdx::max(av[1], av[2]));
  const Lanes inv_m = 1 / select(m > 0, m, Lanes(1));
  const Lanes sum = lane_pow_unit(av[0] * inv_m, q) + lane_pow_unit(av[1] * inv_m, q) + lane_pow_unit(av[2] * inv_m, q);
  return select(m > 0, m * lane_exp(lane_log(sum) / q), Lanes(0));
}

// Body a: a superquadric in its own frame.
struct LocalLanes {
  V3 inv_axes, half_axes;
  const Exponents* ex;  // n, 1 / n and their series (Exponents::of's, kept per thread)
  Lanes q;       // n / (n - 1)
  static LocalLanes load(const LanePair* pairs, int count) {
    LocalLanes a;
    for (int i = 0; i < 3; ++i) {
      a.inv_axes[i] = lanes_of(count, [&](int l) { return pairs[l].a->inv_half_axes[i]; });
      a.half_axes[i] = lanes_of(count, [&](int l) { return pairs[l].a->half_axes[i]; });
    }
    a.ex = &Exponents::of(lanes_of(count, [&](int l) { return pairs[l].a->n1; }), 0);
    a.q = lanes_of(count, [&](int l) { return pairs[l].a->q1; });
    return a;
  }
  // near: the gauge at a nearby point, whose powers seed this one's (scaled_gauge).
  GaugeLanes gauge(const V3& x, const GaugeLanes* near = nullptr) const {
    return scaled_gauge(x, inv_axes, *ex, near);
  }
  void hessian(const GaugeLanes& g, Lanes hess[3][3]) const { scaled_hessian(g, inv_axes, hess); }
  Lanes support(const V3& u) const { return support_lanes(u, half_axes, q); }
};

// Body b, a superquadric placed in a's frame: its centre and axes there
// (rot[i][j]: body axis j's component i).
struct PlacedLanes {
  V3 centre, inv_axes, half_axes;
  const Exponents* ex;
  Lanes q;
  Lanes rot[3][3];
  static PlacedLanes load(const LanePair* pairs, int count) {
    PlacedLanes b;
    for (int i = 0; i < 3; ++i) {
      b.inv_axes[i] = lanes_of(count, [&](int l) { return pairs[l].b->inv_half_axes[i]; });
      b.half_axes[i] = lanes_of(count, [&](int l) { return pairs[l].b->half_axes[i]; });
      b.centre[i] = lanes_of(count, [&](int l) { return pairs[l].b_centre[i]; });
      for (int j = 0; j < 3; ++j) b.rot[i][j] = lanes_of(count, [&](int l) { return pairs[l].b_rotation(i, j); });
    }
    b.ex = &Exponents::of(lanes_of(count, [&](int l) { return pairs[l].b->n1; }), 1);
    b.q = lanes_of(count, [&](int l) { return pairs[l].b->q1; });
    return b;
  }
  V3 to_body(const V3& v) const {
    V3 y;
    for (int j = 0; j < 3; ++j) y[j] = rot[0][j] * v.x + rot[1][j] * v.y + rot[2][j] * v.z;
    return y;
  }
  // The gauge at the a-frame point x: into b's body frame, then the gradient
  // back (R g); the Hessian's parts stay in b's frame.
  GaugeLanes gauge(const V3& x, const GaugeLanes* near = nullptr) const {
    GaugeLanes r = scaled_gauge(to_body(x - centre), inv_axes, *ex, near);
    const V3 body = r.grad;
    for (int i = 0; i < 3; ++i) r.grad[i] = rot[i][0] * body.x + rot[i][1] * body.y + rot[i][2] * body.z;
    return r;
  }
  // The Hessian in a's frame, R H R^T.
  void hessian(const GaugeLanes& g, Lanes hess[3][3]) const {
    Lanes body[3][3];
    scaled_hessian(g, inv_axes, body);
    Lanes rh[3][3];  // R H
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        rh[i][j] = rot[i][0] * body[0][j] + rot[i][1] * body[1][j] + rot[i][2] * body[2][j];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) hess[i][j] = rh[i][0] * rot[j][0] + rh[i][1] * rot[j][1] + rh[i][2] * rot[j][2];
  }
  Lanes support(const V3& u) const { return support_lanes(to_body(u), half_axes, q); }
};

// Body b, a sphere: PlacedSphere's gauge |x - c| / r (convex_body.hpp).
struct SphereLanes {
  V3 centre;
  Lanes radius;
  static SphereLanes load(const LanePair* pairs, int count) {
    SphereLanes b;
    for (int i = 0; i < 3; ++i) b.centre[i] = lanes_of(count, [&](int l) { return pairs[l].b_centre[i]; });
    b.radius = lanes_of(count, [&](int l) { return pairs[l].b_radius; });
    return b;
  }
  GaugeLanes gauge(const V3& x, const GaugeLanes* = nullptr) const {
    const V3 v = x - centre;
    const Lanes len = norm_lanes(v);
    GaugeLanes r;
    r.undefined = !(len > 0);
    const V3 u = v / select(r.undefined, Lanes(1), len);
    r.value = len / radius;
    r.grad = u / radius;
    r.f = 1 / (radius * len);
    for (int i = 0; i < 3; ++i) {
      r.gs[i] = u[i];
      r.w2[i] = Lanes(0);  // unused by a sphere
    }
    r.t1 = r.t2 = r.h1 = r.h2 = r.sum = r.root = Lanes(0);  // unused by a sphere
    return r;
  }
  void hessian(const GaugeLanes& g, Lanes hess[3][3]) const {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) hess[i][j] = ((i == j ? Lanes(1) : Lanes(0)) - g.gs[i] * g.gs[j]) * g.f;
  }
  Lanes support(const V3& u) const { return radius * norm_lanes(u); }
};

struct StateLanes {
  V3 x;
  Lanes mu;
  GaugeLanes a, b;
  Lanes merit;
  LaneMask converged, undefined;
};

// measure() of growth_distance.hpp on every lane.
void measure_lanes(StateLanes& s) {
  const V3 r = s.a.grad * s.mu + s.b.grad * (1 - s.mu);
  const Lanes sg = s.mu * norm_lanes(s.a.grad) + (1 - s.mu) * norm_lanes(s.b.grad);
  const Lanes gmax = stdx::max(s.a.value, s.b.value);
  const Lanes angle = norm_lanes(r) / sg, equal = (s.a.value - s.b.value) / gmax;
  s.merit = angle * angle + equal * equal;
  s.converged = angle <= kTolAngle && lane_abs(equal) <= kTolEqual;
}

// near: a state at a nearby point (a Newton step's start, for its trial),
// whose gauges' powers seed these (scaled_gauge).
template <class B>
void evaluate_lanes(const LocalLanes& a, const B& b, StateLanes& s, const StateLanes* near = nullptr) {
  s.a = a.gauge(s.x, near ? &near->a : nullptr);
  s.b = b.gauge(s.x, near ? &near->b : nullptr);
  s.undefined = s.a.undefined || s.b.undefined;
  measure_lanes(s);
}

// Solves m z = rhs for the symmetric positive definite 4x4 m (lower triangle
// used) by Cholesky's factorisation; a lane whose m is not numerically
// positive definite gets NaN.
void cholesky_solve4(const Lanes m[4][4], const Lanes rhs[4], Lanes z[4]) {
  Lanes l[4][4], inv[4];
  for (int j = 0; j < 4; ++j) {
    Lanes d = m[j][j];
    for (int k = 0; k < j; ++k) d -= l[j][k] * l[j][k];
    l[j][j] = lane_sqrt(select(d > 0, d, Lanes(std::nan(""))));
    inv[j] = 1 / l[j][j];
    for (int i = j + 1; i < 4; ++i) {
      Lanes s = m[i][j];
      for (int k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
      l[i][j] = s * inv[j];
    }
  }
  // The substitutions multiply by the diagonal's reciprocals (eight divisions fewer).
  Lanes y[4];
  for (int i = 0; i < 4; ++i) {
    Lanes s = rhs[i];
    for (int k = 0; k < i; ++k) s -= l[i][k] * y[k];
    y[i] = s * inv[i];
  }
  for (int i = 3; i >= 0; --i) {
    Lanes s = y[i];
    for (int k = i + 1; k < 4; ++k) s -= l[k][i] * z[k];
    z[i] = s * inv[i];
  }
}

// b's bounding radius (a sphere's radius).
double b_bound(const LanePair& p) { return p.b_radius > 0 ? p.b_radius : p.b->bounding_radius; }

template <class B>
void separation_impl(const LanePair* pairs, const Vec3* normals, int count, double* hsum, double* gap) {
  const LocalLanes a = LocalLanes::load(pairs, count);
  const B b = B::load(pairs, count);
  V3 n;
  for (int i = 0; i < 3; ++i) n[i] = lanes_of(count, [&](int l) { return normals[l][i]; });
  const Lanes h = a.support(-n) + b.support(n);
  const Lanes g = -(n.x * b.centre.x + n.y * b.centre.y + n.z * b.centre.z);
  for (int l = 0; l < count; ++l) {
    hsum[l] = h[l];
    gap[l] = g[l];
  }
}

template <class B>
void solve_impl(const LanePair* pairs, int count, LaneSolutions& out) {
  const LocalLanes a = LocalLanes::load(pairs, count);
  const B b = B::load(pairs, count);
  // The step cap and the positions' scale against the multiplier, as in solve().
  const Lanes length =
      lanes_of(count, [&](int l) { return 0.25 * std::min(pairs[l].a->bounding_radius, b_bound(pairs[l])); });
  StateLanes s;
  for (int i = 0; i < 3; ++i) s.x[i] = lanes_of(count, [&](int l) { return pairs[l].midway[i]; });
  s.mu = lanes_of(count, [&](int l) { return pairs[l].mu; });
  evaluate_lanes(a, b, s);
  LaneMask failed = s.undefined;
  LaneMask active = !s.converged && !failed;
  Lanes iterations(0), evaluations(2);
  for (int it = 0; it < kLaneIterations && any_lane(active); ++it) {
    // The scalar solver tries a separation proof here; the lanes leave it to it.
    failed = failed || (active && stdx::max(s.a.value, s.b.value) > 1);
    active = active && !failed;
    iterations += select(active, Lanes(1), Lanes(0));
    Lanes hess_a[3][3], hess_b[3][3];
    a.hessian(s.a, hess_a);
    b.hessian(s.b, hess_b);
    // Weighted residual and Jacobian, as newton() builds them.
    const Lanes sg = s.mu * norm_lanes(s.a.grad) + (1 - s.mu) * norm_lanes(s.b.grad);
    const Lanes gmax = stdx::max(s.a.value, s.b.value);
    const Lanes inv_sg = 1 / sg, inv_gmax = 1 / gmax;
    Lanes jac[4][4], f[4];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) jac[i][j] = (hess_a[i][j] * s.mu + hess_b[i][j] * (1 - s.mu)) * length * inv_sg;
      const Lanes d = s.a.grad[i] - s.b.grad[i];
      jac[i][3] = d * inv_sg;
      jac[3][i] = d * length * inv_gmax;
      f[i] = (s.a.grad[i] * s.mu + s.b.grad[i] * (1 - s.mu)) * inv_sg;
    }
    jac[3][3] = Lanes(0);
    f[3] = (s.a.value - s.b.value) * inv_gmax;
    Lanes m[4][4], rhs[4], trace(0);
    for (int i = 0; i < 4; ++i) {
      Lanes jtf(0);
      for (int k = 0; k < 4; ++k) jtf += jac[k][i] * f[k];
      rhs[i] = -jtf;
      for (int j = 0; j <= i; ++j) {
        Lanes v(0);
        for (int k = 0; k < 4; ++k) v += jac[k][i] * jac[k][j];
        m[i][j] = v;
      }
      trace += m[i][i];
    }
    const Lanes lambda = 1e-14 * trace;
    for (int i = 0; i < 4; ++i) m[i][i] += lambda;
    Lanes dz[4];
    cholesky_solve4(m, rhs, dz);
    V3 dx{dz[0] * length, dz[1] * length, dz[2] * length};
    Lanes dmu = dz[3];
    const Lanes len = norm_lanes(dx);
    const Lanes shrink = select(len > length, length / len, Lanes(1));
    dx *= shrink;
    dmu *= shrink;
    StateLanes trial;
    trial.x = s.x + dx;
    trial.mu = stdx::clamp(s.mu + dmu, Lanes(1e-9), Lanes(1 - 1e-9));
    evaluate_lanes(a, b, trial, &s);
    evaluations += select(active, Lanes(2), Lanes(0));
    const V3 rt = trial.a.grad * trial.mu + trial.b.grad * (1 - trial.mu);
    const Lanes et = (trial.a.value - trial.b.value) * inv_gmax;
    const Lanes merit = (rt.x * rt.x + rt.y * rt.y + rt.z * rt.z) * (inv_sg * inv_sg) + et * et;
    // A NaN anywhere (a failed factorisation, an undefined gauge) fails the test.
    const LaneMask accepted = active && !trial.undefined && (merit < s.merit || trial.converged) && merit == merit;
    failed = failed || (active && !accepted);
    // The accepted lanes move on; the others keep their state.
    s.x = select(accepted, trial.x, s.x);
    s.mu = select(accepted, trial.mu, s.mu);
    s.a.value = select(accepted, trial.a.value, s.a.value);
    s.b.value = select(accepted, trial.b.value, s.b.value);
    s.a.grad = select(accepted, trial.a.grad, s.a.grad);
    s.b.grad = select(accepted, trial.b.grad, s.b.grad);
    s.a.f = select(accepted, trial.a.f, s.a.f);
    s.b.f = select(accepted, trial.b.f, s.b.f);
    for (int i = 0; i < 3; ++i) {
      s.a.gs[i] = select(accepted, trial.a.gs[i], s.a.gs[i]);
      s.b.gs[i] = select(accepted, trial.b.gs[i], s.b.gs[i]);
      s.a.w2[i] = select(accepted, trial.a.w2[i], s.a.w2[i]);
      s.b.w2[i] = select(accepted, trial.b.w2[i], s.b.w2[i]);
    }
    // The powers, for the next iteration's trial.
    for (auto [to, from] : {std::pair{&s.a, &trial.a}, std::pair{&s.b, &trial.b}}) {
      to->t1 = select(accepted, from->t1, to->t1);
      to->t2 = select(accepted, from->t2, to->t2);
      to->h1 = select(accepted, from->h1, to->h1);
      to->h2 = select(accepted, from->h2, to->h2);
      to->sum = select(accepted, from->sum, to->sum);
      to->root = select(accepted, from->root, to->root);
    }
    s.merit = select(accepted, trial.merit, s.merit);
    s.converged = (accepted && trial.converged) || (!accepted && s.converged);
    active = active && accepted && !s.converged;
  }
  out.solved = s.converged && !failed;
  out.x = s.x;
  out.mu = s.mu;
  // The contact's normal, witness points and point on the lanes (the lanes
  // that did not solve get numbers that are placed and dropped, never
  // applied): one pair at a time, its chain of square roots and divisions
  // was 8 % of the settled bed's time.
  out.local = local_contact<Lanes>(b.centre, s.x, s.a.value, s.b.value, s.a.grad, s.b.grad);
  out.iterations = iterations;
  out.evaluations = evaluations;
}

}  // namespace

void separation_on_lanes(const LanePair* pairs, const Vec3* normals, int count, double* hsum, double* gap) {
  if (pairs[0].b_radius > 0)
    separation_impl<SphereLanes>(pairs, normals, count, hsum, gap);
  else
    separation_impl<PlacedLanes>(pairs, normals, count, hsum, gap);
}

void solve_on_lanes(const LanePair* pairs, int count, LaneSolutions& out) {
  if (pairs[0].b_radius > 0)
    solve_impl<SphereLanes>(pairs, count, out);
  else
    solve_impl<PlacedLanes>(pairs, count, out);
}

}  // namespace demix::growth
