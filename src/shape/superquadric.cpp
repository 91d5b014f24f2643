#include "shape/superquadric.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "shape/lp_norm.hpp"

namespace demix {
namespace {

double signed_pow(double t, double e) { return std::copysign(std::pow(std::fabs(t), e), t); }

// The largest |x| on the 2D or 3D superellipse sum |x_i / a_i|^n = 1. With
// s_i = |x_i / a_i|^n on the simplex, |x|^2 = sum a_i^2 s_i^(2/n) is concave
// for n >= 2, so its stationary point is the maximum: s_i proportional to
// a_i^(2n/(n-2)) (for n = 2, the largest a_i).
template <int K>
double superellipse_reach(const double* a, double n) {
  double amax = 0;
  for (int i = 0; i < K; ++i) amax = std::max(amax, a[i]);
  if (n - 2 < 1e-12) return amax;
  double w[K], sum = 0;
  for (int i = 0; i < K; ++i) {
    w[i] = std::pow(a[i] / amax, 2 * n / (n - 2));
    sum += w[i];
  }
  double r2 = 0;
  for (int i = 0; i < K; ++i) r2 += a[i] * a[i] * std::pow(w[i] / sum, 2 / n);
  return std::sqrt(r2);
}

// The xy part and the z part of the gauge for n1 != n2: g = N1(rho, zeta)
// with rho = N2(xi, eta), in scaled coordinates (xi, eta, zeta) = (x/a, y/b, z/c).
struct NestedGauge {
  LpNorm<2> inner, outer;
};

NestedGauge nested(const Superquadric& s, double xi, double eta, double zeta, bool hessian) {
  NestedGauge r;
  double v[2] = {xi, eta};
  if (xi == 0 && eta == 0 && hessian && s.n1 == 2) {
    // On the z axis with n1 = 2 the curvature has a finite limit that depends
    // on the direction of approach (for n2 != 2 the surface is not C2 there);
    // take the limit along the diagonal.
    v[0] = v[1] = 1e-150 * std::fabs(zeta);
  }
  r.inner = lp_norm<2>(v, s.n2, hessian);
  const double w[2] = {r.inner.value, zeta};
  r.outer = lp_norm<2>(w, s.n1, hessian);
  return r;
}

}  // namespace

std::string superquadric_problem(Vec3 h, double n1, double n2) {
  const char* names[3] = {"a", "b", "c"};
  for (int i = 0; i < 3; ++i)
    if (!(h[i] > 0) || !std::isfinite(h[i]))
      return fmt::format("half-axis {} = {} must be a positive number (m)", names[i], h[i]);
  const double n[2] = {n1, n2};
  for (int k = 0; k < 2; ++k)
    if (!(n[k] >= kSuperquadricMinExponent && n[k] <= kSuperquadricMaxExponent))
      return fmt::format("blockiness n{} = {} must lie in [{}, {}] (2: ellipsoid, larger: blockier)", k + 1, n[k],
                         kSuperquadricMinExponent, kSuperquadricMaxExponent);
  return {};
}

Superquadric make_superquadric(Vec3 h, double n1, double n2) {
  if (const std::string p = superquadric_problem(h, n1, n2); !p.empty())
    throw std::invalid_argument("superquadric: " + p);
  Superquadric s;
  s.half_axes = h;
  s.n1 = n1;
  s.n2 = n2;
  s.inv_half_axes = {1 / h.x, 1 / h.y, 1 / h.z};
  s.q1 = n1 / (n1 - 1);
  s.q2 = n2 / (n2 - 1);
  s.equal_exponents = n1 == n2;
  s.bounding_radius = superquadric_bounding_radius(h, n1, n2);
  return s;
}

double inside_outside(const Superquadric& s, const Vec3& x) {
  const double g = gauge(s, x);
  return std::pow(g, s.n1) - 1;
}

Vec3 inside_outside_gradient(const Superquadric& s, const Vec3& x) {
  // f = g^n1 - 1, so grad f = n1 g^(n1-1) grad g.
  const GaugeDerivatives d = gauge_derivatives(s, x);
  return d.grad * (s.n1 * std::pow(d.value, s.n1 - 1));
}

double gauge(const Superquadric& s, const Vec3& x) {
  const double xi = x.x * s.inv_half_axes.x, eta = x.y * s.inv_half_axes.y, zeta = x.z * s.inv_half_axes.z;
  if (s.equal_exponents) {
    const double v[3] = {xi, eta, zeta};
    return lp_norm<3>(v, s.n1, false).value;
  }
  return nested(s, xi, eta, zeta, false).outer.value;
}

GaugeDerivatives gauge_derivatives(const Superquadric& s, const Vec3& x) {
  const Vec3& ia = s.inv_half_axes;
  const double xi = x.x * ia.x, eta = x.y * ia.y, zeta = x.z * ia.z;
  GaugeDerivatives d;
  double g[3], h[3][3];
  if (s.equal_exponents) {
    const double v[3] = {xi, eta, zeta};
    const LpNorm<3> n = lp_norm<3>(v, s.n1, true);
    d.value = n.value;
    for (int i = 0; i < 3; ++i) {
      g[i] = n.grad[i];
      for (int j = 0; j < 3; ++j) h[i][j] = n.hess[i][j];
    }
  } else {
    // Chain rule through rho = N2(xi, eta): g = N1(rho, zeta).
    const NestedGauge n = nested(s, xi, eta, zeta, true);
    const double gr = n.outer.grad[0], gz = n.outer.grad[1];
    const double grr = n.outer.hess[0][0], grz = n.outer.hess[0][1], gzz = n.outer.hess[1][1];
    d.value = n.outer.value;
    g[0] = gr * n.inner.grad[0];
    g[1] = gr * n.inner.grad[1];
    g[2] = gz;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) h[i][j] = grr * n.inner.grad[i] * n.inner.grad[j] + gr * n.inner.hess[i][j];
      h[i][2] = h[2][i] = grz * n.inner.grad[i];
    }
    h[2][2] = gzz;
  }
  // Back from scaled coordinates: grad_x = D grad, H_x = D H D, D = diag(1/a, 1/b, 1/c).
  d.grad = {g[0] * ia.x, g[1] * ia.y, g[2] * ia.z};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d.hess(i, j) = h[i][j] * ia[i] * ia[j];
  return d;
}

Vec3 surface_point(const Superquadric& s, double eta, double omega) {
  const double e1 = 2 / s.n1, e2 = 2 / s.n2;
  const double ce = signed_pow(std::cos(eta), e1);
  return {s.half_axes.x * ce * signed_pow(std::cos(omega), e2), s.half_axes.y * ce * signed_pow(std::sin(omega), e2),
          s.half_axes.z * signed_pow(std::sin(eta), e1)};
}

// h(u) is the dual norm of the gauge: with v = (a u_x, b u_y, c u_z),
// h = N_q(v) and the support point is x_i = a_i dN_q/dv_i (the maximiser of
// u . x, Hoelder's equality case); nested the same way for n1 != n2.
double support(const Superquadric& s, const Vec3& u) {
  const Vec3& a = s.half_axes;
  if (s.equal_exponents) {
    const double v[3] = {a.x * u.x, a.y * u.y, a.z * u.z};
    return lp_norm<3>(v, s.q1, false).value;
  }
  const double v[2] = {a.x * u.x, a.y * u.y};
  const double w[2] = {lp_norm<2>(v, s.q2, false).value, a.z * u.z};
  return lp_norm<2>(w, s.q1, false).value;
}

double support_and_point(const Superquadric& s, const Vec3& u, Vec3& point) {
  const Vec3& a = s.half_axes;
  if (s.equal_exponents) {
    const double v[3] = {a.x * u.x, a.y * u.y, a.z * u.z};
    const LpNorm<3> n = lp_norm<3>(v, s.q1, false);
    point = {a.x * n.grad[0], a.y * n.grad[1], a.z * n.grad[2]};
    return n.value;
  }
  const double v[2] = {a.x * u.x, a.y * u.y};
  const LpNorm<2> in = lp_norm<2>(v, s.q2, false);
  const double w[2] = {in.value, a.z * u.z};
  const LpNorm<2> out = lp_norm<2>(w, s.q1, false);
  point = {a.x * out.grad[0] * in.grad[0], a.y * out.grad[0] * in.grad[1], a.z * out.grad[1]};
  return out.value;
}

Vec3 support_point(const Superquadric& s, const Vec3& u) {
  const Vec3& a = s.half_axes;
  if (s.equal_exponents) {
    const double v[3] = {a.x * u.x, a.y * u.y, a.z * u.z};
    const LpNorm<3> n = lp_norm<3>(v, s.q1, false);
    return {a.x * n.grad[0], a.y * n.grad[1], a.z * n.grad[2]};
  }
  const double v[2] = {a.x * u.x, a.y * u.y};
  const LpNorm<2> in = lp_norm<2>(v, s.q2, false);
  const double w[2] = {in.value, a.z * u.z};
  const LpNorm<2> out = lp_norm<2>(w, s.q1, false);
  return {a.x * out.grad[0] * in.grad[0], a.y * out.grad[0] * in.grad[1], a.z * out.grad[1]};
}

double superquadric_bounding_radius(Vec3 h, double n1, double n2) {
  if (n1 == n2) {
    const double a[3] = {h.x, h.y, h.z};
    return superellipse_reach<3>(a, n1);
  }
  // The xy cross-section at "radius" rho reaches rho R2; then (R2, c) with n1.
  const double a2[2] = {h.x, h.y};
  const double b[2] = {superellipse_reach<2>(a2, n2), h.z};
  return superellipse_reach<2>(b, n1);
}

// The moments M(p, q, r) = integral of x^2p y^2q z^2r over the body. In
// scaled coordinates the body is {rho^n1 + |zeta|^n1 <= 1} with rho the n2-norm
// of (xi, eta). The xy integral over {rho <= R} is R^(2p+2q+2) C2 with the
// Dirichlet integral
//   C2 = (4 / n2^2) G((2p+1)/n2) G((2q+1)/n2) / G((2p+2q+2)/n2 + 1),
// and the z integral of |zeta|^2r (1 - |zeta|^n1)^((2p+2q+2)/n1) is
// (2 / n1) B((2r+1)/n1, (2p+2q+2)/n1 + 1). (Dirichlet's integral: e.g.
// Whittaker & Watson, A Course of Modern Analysis, ch. 12.)
MassProperties superquadric_mass_properties(const Superquadric& s) {
  const Vec3& h = s.half_axes;
  const double n1 = s.n1, n2 = s.n2;
  auto moment = [&](int p, int q, int r) {
    const double m = 2.0 * p + 2.0 * q + 2;
    const double c2 = 4 / (n2 * n2) * std::tgamma((2 * p + 1) / n2) * std::tgamma((2 * q + 1) / n2) /
                      std::tgamma(m / n2 + 1);
    const double cz = 2 / n1 * std::beta((2 * r + 1) / n1, m / n1 + 1);
    return std::pow(h.x, 2 * p + 1) * std::pow(h.y, 2 * q + 1) * std::pow(h.z, 2 * r + 1) * c2 * cz;
  };
  MassProperties m;
  m.volume = moment(0, 0, 0);
  const double xx = moment(1, 0, 0), yy = moment(0, 1, 0), zz = moment(0, 0, 1);
  m.principal_moments = {yy + zz, xx + zz, xx + yy};
  m.inertia = Mat3::diagonal(m.principal_moments);
  m.principal_axes = Mat3::identity();
  m.body_orientation = Quaternion{};
  m.error_bound = 0;
  return m;
}

Superquadric with_volume_equivalent_diameter(const Superquadric& s, double d) {
  const double f = d / volume_equivalent_diameter(superquadric_mass_properties(s).volume);
  return make_superquadric(s.half_axes * f, s.n1, s.n2);
}

Curvatures principal_curvatures(const Superquadric& s, const Vec3& x) {
  // The shape operator on the tangent plane is P H P / |grad g| (H the
  // gauge's Hessian, P the projection off the normal); its eigenvalues from
  // the 2x2 matrix in an orthonormal tangent basis, in the form that stays
  // exact when they are equal (an umbilic point), rather than from
  // H_mean +- sqrt(H_mean^2 - K) (Goldman 2005's mean and Gaussian curvature).
  const GaugeDerivatives d = gauge_derivatives(s, x / gauge(s, x));  // on the surface
  const double gn = norm(d.grad);
  const Vec3 n = d.grad / gn;
  const Vec3 t1 = any_perpendicular(n), t2 = cross(n, t1);
  const double s11 = dot(t1, d.hess * t1) / gn, s22 = dot(t2, d.hess * t2) / gn, s12 = dot(t1, d.hess * t2) / gn;
  const double mean = 0.5 * (s11 + s22), half = std::hypot(0.5 * (s11 - s22), s12);
  return {mean + half, std::max(0.0, mean - half)};
}

double contact_curvature(const Superquadric& s, const Vec3& x, CurvatureKind kind) {
  const Curvatures c = principal_curvatures(s, x);
  return kind == CurvatureKind::Mean ? c.mean() : std::sqrt(c.gaussian());
}

double curvature_limited_radius(double kappa_i, double kappa_j, double r_eff_volume, double cap_factor) {
  if (!(cap_factor > 0)) return r_eff_volume;
  const double cap = cap_factor * r_eff_volume;
  const double k = kappa_i + kappa_j;
  return k * cap > 1 ? 1 / k : cap;
}

}  // namespace demix
