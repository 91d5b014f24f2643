#include "continuum/flow.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace demix::continuum {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

// Zero every face that touches a masked-out cell (the container's wall).
void close_masked_faces(const Grid& g, Flow& f) {
  if (g.inside.empty()) return;
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i <= g.nx; ++i) {
      const bool left = i > 0 && !g.is_inside(g.cell(i - 1, k));
      const bool right = i < g.nx && !g.is_inside(g.cell(i, k));
      if (left || right) f.fx[i + (g.nx + 1) * k] = 0;
    }
  for (int k = 0; k <= g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const bool below = k > 0 && !g.is_inside(g.cell(i, k - 1));
      const bool above = k < g.nz && !g.is_inside(g.cell(i, k));
      if (below || above) f.fz[i + g.nx * k] = 0;
    }
}

// Faces from stream-function values at the corners, psi[i + (nx + 1) k].
void faces_from_corners(const Grid& g, const std::vector<double>& psi, Flow& f) {
  const int cx = g.nx + 1;
  f.fx.assign(g.x_faces(), 0.0);
  f.fz.assign(g.z_faces(), 0.0);
  const bool rings = g.geometry == Geometry::Axisymmetric;
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i <= g.nx; ++i) {
      const double d = psi[i + cx * (k + 1)] - psi[i + cx * k];
      f.fx[i + cx * k] = rings ? -kTwoPi * d : g.depth * d;
    }
  for (int k = 0; k <= g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const double d = psi[i + 1 + cx * k] - psi[i + cx * k];
      f.fz[i + g.nx * k] = rings ? kTwoPi * d : -g.depth * d;
    }
}

// The magnitude of the strain rate sqrt(2 D:D) per cell from the face
// velocities: normal rates from the two faces of the cell, the cross
// derivatives from the neighbours' cell-centred velocities (one-sided at the
// edges and next to masked cells), and u_r / r for rings.
std::vector<double> shear_from_faces(const Grid& g, const Flow& f) {
  const int n = g.cells();
  std::vector<double> u(n, 0.0), w(n, 0.0), ux(n, 0.0), wz(n, 0.0);
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const int c = g.cell(i, k);
      const double al = g.area_x(i), ar = g.area_x(i + 1), az = g.area_z(i);
      const double ul = al > 0 ? f.fx[i + (g.nx + 1) * k] / al : 0.0;
      const double ur = f.fx[i + 1 + (g.nx + 1) * k] / ar;
      const double wb = f.fz[i + g.nx * k] / az, wt = f.fz[i + g.nx * (k + 1)] / az;
      u[c] = al > 0 ? 0.5 * (ul + ur) : ur * g.xc(i) / g.x_face(i + 1);
      w[c] = 0.5 * (wb + wt);
      ux[c] = (ur - ul) / g.dx;
      wz[c] = (wt - wb) / g.dz;
    }
  auto derivative = [&](const std::vector<double>& q, int i, int k, bool along_x) {
    const int c = g.cell(i, k);
    const int lo = along_x ? i : k, count = along_x ? g.nx : g.nz;
    auto at = [&](int j) { return along_x ? g.cell(j, k) : g.cell(i, j); };
    const bool has_lo = lo > 0 && g.is_inside(at(lo - 1)), has_hi = lo + 1 < count && g.is_inside(at(lo + 1));
    const double h = along_x ? g.dx : g.dz;
    if (has_lo && has_hi) return (q[at(lo + 1)] - q[at(lo - 1)]) / (2 * h);
    if (has_hi) return (q[at(lo + 1)] - q[c]) / h;
    if (has_lo) return (q[c] - q[at(lo - 1)]) / h;
    return 0.0;
  };
  std::vector<double> rate(n, 0.0);
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const int c = g.cell(i, k);
      if (!g.is_inside(c)) continue;
      const double dxz = 0.5 * (derivative(u, i, k, false) + derivative(w, i, k, true));
      double dd = ux[c] * ux[c] + wz[c] * wz[c] + 2 * dxz * dxz;
      if (g.geometry == Geometry::Axisymmetric) {
        const double tt = u[c] / g.xc(i);
        dd += tt * tt;
      }
      rate[c] = std::sqrt(2 * dd);
    }
  return rate;
}

// y(t) on a time table: linear between the points, constant beyond them.
double table(const std::vector<double>& x, const std::vector<double>& y, double t) {
  if (t <= x.front()) return y.front();
  if (t >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), t);
  const std::size_t b = static_cast<std::size_t>(it - x.begin()), a = b - 1;
  return y[a] + (t - x[a]) / (x[b] - x[a]) * (y[b] - y[a]);
}

}  // namespace

double Flow::scale(double t) const { return scale_time.empty() ? 1.0 : table(scale_time, scale_value, t); }

double Flow::target_outflow(double t) const { return outflow_time.empty() ? 0.0 : table(outflow_time, outflow_rate, t); }

Flow stream_function_flow(const Grid& g, const std::function<double(double, double)>& psi, FlowKind kind) {
  check_grid(g);
  const int cx = g.nx + 1;
  std::vector<double> corner(static_cast<std::size_t>(cx) * (g.nz + 1));
  for (int k = 0; k <= g.nz; ++k)
    for (int i = 0; i <= g.nx; ++i) corner[i + cx * k] = psi(g.x_face(i), g.z_face(k));
  Flow f;
  f.kind = kind;
  faces_from_corners(g, corner, f);
  close_masked_faces(g, f);
  f.shear_rate = shear_from_faces(g, f);
  return f;
}

Flow chute_flow(const Grid& g, ChuteProfile profile, double u_surface, double u_base) {
  check_grid(g);
  if (g.geometry != Geometry::Cartesian) throw std::invalid_argument("a chute flow needs a Cartesian grid");
  const double h = g.nz * g.dz;
  // psi(z) = integral of u from the base, so u = d psi / dz.
  auto psi = [&](double, double z) {
    const double s = std::clamp((z - g.z0) / h, 0.0, 1.0);
    switch (profile) {
      case ChuteProfile::Uniform: return u_surface * h * s;
      case ChuteProfile::Linear: return h * (u_base * s + 0.5 * (u_surface - u_base) * s * s);
      case ChuteProfile::Bagnold: return u_surface * h * (s - 0.4 * (1 - std::pow(1 - s, 2.5)));
    }
    return 0.0;
  };
  Flow f = stream_function_flow(g, psi, FlowKind::Mixture);
  for (int k = 0; k < g.nz; ++k) {
    const double s = (g.zc(k) - g.z0) / h;
    double rate = 0;
    if (profile == ChuteProfile::Linear) rate = (u_surface - u_base) / h;
    if (profile == ChuteProfile::Bagnold) rate = 1.5 * u_surface / h * std::sqrt(1 - s);
    for (int i = 0; i < g.nx; ++i) f.shear_rate[g.cell(i, k)] = std::fabs(rate);
  }
  return f;
}

double SiloShape::wall_radius(double z) const {
  if (z < z_outlet) return 0;
  if (z > top) return 0;
  if (hopper_half_angle_deg <= 0) return radius;
  const double t = std::tan(hopper_half_angle_deg * std::numbers::pi / 180);
  return std::min(radius, r_outlet + (z - z_outlet) * t);
}

Flow nedderman_tuzun_flow(const Grid& g, const SiloShape& s, double B, double rate, int substeps) {
  check_grid(g);
  if (g.geometry != Geometry::Axisymmetric || g.x0 != 0)
    throw std::invalid_argument("the Nedderman-Tuzun silo flow needs an axisymmetric grid starting at the axis");
  if (!(B > 0)) throw std::invalid_argument("the kinematic constant B must be positive");
  if (!(rate > 0)) throw std::invalid_argument("the discharge rate must be positive");
  const int nx = g.nx, cx = nx + 1;
  // The outlet plane must be a face row.
  const double kout_real = (s.z_outlet - g.z0) / g.dz;
  const int kout = static_cast<int>(std::lround(kout_real));
  if (std::fabs(kout_real - kout) > 1e-6 || kout < 0 || kout >= g.nz)
    throw std::invalid_argument("the outlet plane must lie on a horizontal face of the grid");
  auto inside = [&](int i, int k) { return k >= 0 && k < g.nz && g.is_inside(g.cell(i, k)); };
  // Open outlet share of each column's ring (partial where the outlet edge cuts it).
  std::vector<double> outlet(nx, 0.0);
  for (int i = 0; i < nx; ++i) {
    const double r0 = g.x_face(i), r1 = std::min(g.x_face(i + 1), s.r_outlet);
    if (r1 > r0 && inside(i, kout)) outlet[i] = (r1 * r1 - r0 * r0) / (g.x_face(i + 1) * g.x_face(i + 1) - r0 * r0);
  }
  double open = 0;
  for (int i = 0; i < nx; ++i) open += outlet[i] * g.area_z(i);
  if (!(open > 0)) throw std::invalid_argument("no grid cell lies over the outlet");
  // Downward velocity on each face row, marched upward.
  std::vector<double> v(nx, 0.0), fz(static_cast<std::size_t>(g.z_faces()), 0.0);
  for (int i = 0; i < nx; ++i) v[i] = outlet[i] * rate / open;
  std::vector<double> a(nx), b(nx), c(nx), d(nx);
  const double hz = g.dz / substeps;
  for (int k = kout; k <= g.nz; ++k) {
    if (k > kout) {
      // Columns open between row k - 1 and k: both cells inside.
      int last = -1;
      for (int i = 0; i < nx; ++i)
        if (inside(i, k - 1) && (k == g.nz || inside(i, k))) last = i;
      if (last < 0) break;
      for (int i = last + 1; i < nx; ++i) v[i] = 0;
      // Implicit Euler in z: V_i (v' - v)/hz = B [r_{i+1}(v'_{i+1} - v'_i) - r_i (v'_i - v'_{i-1})]/dr.
      for (int step = 0; step < substeps; ++step) {
        for (int i = 0; i <= last; ++i) {
          const double r0 = g.x_face(i), r1 = g.x_face(i + 1);
          const double vol = 0.5 * (r1 * r1 - r0 * r0) / hz;
          const double wl = i > 0 ? B * r0 / g.dx : 0.0, wr = i < last ? B * r1 / g.dx : 0.0;
          a[i] = -wl;
          c[i] = -wr;
          b[i] = vol + wl + wr;
          d[i] = vol * v[i];
        }
        for (int i = 1; i <= last; ++i) {  // Thomas algorithm
          const double m = a[i] / b[i - 1];
          b[i] -= m * c[i - 1];
          d[i] -= m * d[i - 1];
        }
        v[last] = d[last] / b[last];
        for (int i = last - 1; i >= 0; --i) v[i] = (d[i] - c[i] * v[i + 1]) / b[i];
      }
      // Scale to the discharge rate (the wall closes the domain, so every row carries it).
      double q = 0;
      for (int i = 0; i <= last; ++i) q += v[i] * g.area_z(i);
      if (k == g.nz) {
        // The top face: the flow enters from above (a free surface above it carries nothing).
      }
      if (q > 0)
        for (int i = 0; i <= last; ++i) v[i] *= rate / q;
    }
    for (int i = 0; i < nx; ++i) fz[i + nx * k] = -v[i] * g.area_z(i);
  }
  // Stokes stream function at the corners: psi(r_{i+1}) - psi(r_i) = fz / (2 pi).
  std::vector<double> psi(static_cast<std::size_t>(cx) * (g.nz + 1), 0.0);
  for (int k = 0; k <= g.nz; ++k) {
    double p = 0;
    for (int i = 0; i < nx; ++i) {
      p += fz[i + nx * k] / kTwoPi;
      psi[i + 1 + cx * k] = p;
    }
  }
  // Rows above the last open one (none in a full silo) and below the outlet carry nothing.
  Flow f;
  f.kind = FlowKind::Mixture;
  faces_from_corners(g, psi, f);
  close_masked_faces(g, f);
  // The outlet faces are open downward; close_masked_faces closed them (the
  // cells below are outside), so put them back.
  for (int i = 0; i < nx; ++i) f.fz[i + nx * kout] = fz[i + nx * kout];
  f.shear_rate = shear_from_faces(g, f);
  return f;
}

void set_rising_across_flow(const Grid& g, Flow& f, double up_x, double up_z) {
  const int n = g.cells(), cx = g.nx + 1;
  f.up_x.assign(n, up_x);
  f.up_z.assign(n, up_z);
  std::vector<double> ux(n, 0.0), uz(n, 0.0);
  double fastest = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const int c = g.cell(i, k);
      // Velocities (or solid fluxes per area) on the cell's faces, averaged.
      const double al = g.area_x(i), ar = g.area_x(i + 1), az = g.area_z(i);
      const double ul = al > 0 ? f.fx[i + cx * k] / al : 0.0, ur = f.fx[i + 1 + cx * k] / ar;
      ux[c] = al > 0 ? 0.5 * (ul + ur) : ur;
      uz[c] = 0.5 * (f.fz[i + g.nx * k] + f.fz[i + g.nx * (k + 1)]) / az;
      fastest = std::max(fastest, std::hypot(ux[c], uz[c]));
    }
  const double still = 1e-3 * fastest;
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const int c = g.cell(i, k);
      const double u = ux[c], w = uz[c];
      const double speed = std::hypot(u, w);
      if (!(speed > still)) continue;
      double ex = -w / speed, ez = u / speed;  // the velocity turned by 90 degrees
      if (ex * up_x + ez * up_z < 0) ex = -ex, ez = -ez;
      f.up_x[c] = ex;
      f.up_z[c] = ez;
    }
}

std::vector<double> divergence(const Grid& g, const Flow& f) {
  std::vector<double> div(g.cells(), 0.0);
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const int c = g.cell(i, k);
      div[c] = f.fx[i + 1 + (g.nx + 1) * k] - f.fx[i + (g.nx + 1) * k] + f.fz[i + g.nx * (k + 1)] - f.fz[i + g.nx * k];
    }
  return div;
}

Flow projected_flow(const Grid& g, const std::vector<double>& solid_fraction, const std::vector<double>& ux,
                    const std::vector<double>& uz, const std::vector<double>& shear_rate, double* residual) {
  check_grid(g);
  const int n = g.cells(), cx = g.nx + 1;
  auto in = [&](int c) { return g.is_inside(c) && solid_fraction[c] > 0; };
  Flow f;
  f.kind = FlowKind::Solid;
  f.fx.assign(g.x_faces(), 0.0);
  f.fz.assign(g.z_faces(), 0.0);
  // Weights A / distance of the discrete gradient on interior faces between material cells.
  std::vector<double> wx(g.x_faces(), 0.0), wz(g.z_faces(), 0.0);
  for (int k = 0; k < g.nz; ++k)
    for (int i = 1; i < g.nx; ++i) {
      const int l = g.cell(i - 1, k), r = g.cell(i, k);
      if (!in(l) || !in(r)) continue;
      const double a = g.area_x(i);
      f.fx[i + cx * k] = 0.5 * (solid_fraction[l] * ux[l] + solid_fraction[r] * ux[r]) * a;
      wx[i + cx * k] = a / g.dx;
    }
  for (int k = 1; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const int b = g.cell(i, k - 1), t = g.cell(i, k);
      if (!in(b) || !in(t)) continue;
      const double a = g.area_z(i);
      f.fz[i + g.nx * k] = 0.5 * (solid_fraction[b] * uz[b] + solid_fraction[t] * uz[t]) * a;
      wz[i + g.nx * k] = a / g.dz;
    }
  // Solve L chi = -div F, L the weighted graph Laplacian over the material
  // cells, by conjugate gradients; the right side has zero sum on every
  // connected piece (closed faces only), which is removed exactly first.
  std::vector<double> rhs = divergence(g, f);
  for (double& v : rhs) v = -v;
  std::vector<int> piece(n, -1);
  std::vector<double> sum;
  std::vector<int> count, stack;
  auto neighbours = [&](int c, auto&& visit) {
    const int i = c % g.nx, k = c / g.nx;
    if (i > 0 && wx[i + cx * k] > 0) visit(c - 1, wx[i + cx * k]);
    if (i + 1 < g.nx && wx[i + 1 + cx * k] > 0) visit(c + 1, wx[i + 1 + cx * k]);
    if (k > 0 && wz[i + g.nx * k] > 0) visit(c - g.nx, wz[i + g.nx * k]);
    if (k + 1 < g.nz && wz[i + g.nx * (k + 1)] > 0) visit(c + g.nx, wz[i + g.nx * (k + 1)]);
  };
  for (int c0 = 0; c0 < n; ++c0) {
    if (!in(c0) || piece[c0] >= 0) continue;
    const int p = static_cast<int>(sum.size());
    sum.push_back(0);
    count.push_back(0);
    stack.assign(1, c0);
    piece[c0] = p;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      sum[p] += rhs[c];
      ++count[p];
      neighbours(c, [&](int m, double) {
        if (piece[m] < 0) {
          piece[m] = p;
          stack.push_back(m);
        }
      });
    }
  }
  for (int c = 0; c < n; ++c) rhs[c] = piece[c] >= 0 ? rhs[c] - sum[piece[c]] / count[piece[c]] : 0.0;
  auto apply = [&](const std::vector<double>& x, std::vector<double>& y) {
    for (int c = 0; c < n; ++c) {
      double s = 0;
      if (piece[c] >= 0) neighbours(c, [&](int m, double w) { s += w * (x[c] - x[m]); });
      y[c] = s;
    }
  };
  std::vector<double> chi(n, 0.0), r = rhs, p = rhs, q(n);
  auto dotp = [&](const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (int c = 0; c < n; ++c) s += a[c] * b[c];
    return s;
  };
  const double r0 = std::sqrt(dotp(r, r));
  double rr = r0 * r0;
  for (int it = 0; it < 20 * n && std::sqrt(rr) > 1e-13 * r0 && rr > 0; ++it) {
    apply(p, q);
    const double pq = dotp(p, q);
    if (!(pq > 0)) break;
    const double alpha = rr / pq;
    for (int c = 0; c < n; ++c) {
      chi[c] += alpha * p[c];
      r[c] -= alpha * q[c];
    }
    const double rr_new = dotp(r, r);
    for (int c = 0; c < n; ++c) p[c] = r[c] + rr_new / rr * p[c];
    rr = rr_new;
  }
  // F <- F - w (chi_R - chi_L)
  for (int k = 0; k < g.nz; ++k)
    for (int i = 1; i < g.nx; ++i)
      if (wx[i + cx * k] > 0) f.fx[i + cx * k] -= wx[i + cx * k] * (chi[g.cell(i, k)] - chi[g.cell(i - 1, k)]);
  for (int k = 1; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i)
      if (wz[i + g.nx * k] > 0) f.fz[i + g.nx * k] -= wz[i + g.nx * k] * (chi[g.cell(i, k)] - chi[g.cell(i, k - 1)]);
  if (residual) {
    const std::vector<double> div = divergence(g, f);
    double worst = 0, through = 0;
    for (int k = 0; k < g.nz; ++k)
      for (int i = 0; i < g.nx; ++i) {
        const int c = g.cell(i, k);
        worst = std::max(worst, std::fabs(div[c]));
        through = std::max({through, std::fabs(f.fx[i + cx * k]), std::fabs(f.fx[i + 1 + cx * k]),
                            std::fabs(f.fz[i + g.nx * k]), std::fabs(f.fz[i + g.nx * (k + 1)])});
      }
    *residual = through > 0 ? worst / through : 0.0;
  }
  f.shear_rate = shear_rate;
  if (f.shear_rate.empty()) f.shear_rate.assign(n, 0.0);
  return f;
}

}  // namespace demix::continuum
