#include "measure/coarse_grain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Dense>

namespace demix {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// e^(-x) I0(x), I0 the modified Bessel function of the first kind: the
// library's I0 below 30, above it the asymptotic series (Abramowitz &
// Stegun 9.7.1) whose first omitted term is 1.4e-7 there.
double scaled_i0(double x) {
  if (x < 30) return std::cyl_bessel_i(0.0, x) * std::exp(-x);
  const double y = 1 / x;
  return (1 + y / 8 + 9 * y * y / 128 + 225 * y * y * y / 3072) / std::sqrt(2 * std::numbers::pi * x);
}

// Rice's density of the distance from the axis of a point spread by a 3D
// Gaussian of width w about a point at distance nu.
double rice(double r, double nu, double w) {
  const double w2 = w * w;
  return r / w2 * std::exp(-(r - nu) * (r - nu) / (2 * w2)) * scaled_i0(r * nu / w2);
}

// Gauss-Legendre nodes and weights on [-1, 1].
constexpr double kGl8x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
constexpr double kGl8w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
constexpr double kGl4x[2] = {0.3399810435848563, 0.8611363115940526};
constexpr double kGl4w[2] = {0.6521451548625461, 0.3478548451374538};

int floor_div(double q, double h) { return static_cast<int>(std::floor(q / h)); }

}  // namespace

CoarseGrainer::CoarseGrainer(const CoarseGrainSpec& spec, int species) : spec_(spec), species_(species) {
  if (spec_.geometry == CgGeometry::Axisymmetric) {
    spec_.cells[1] = 1;
    spec_.axis = normalized(spec_.axis);
  }
  for (int a = 0; a < 3; ++a)
    if (spec_.cells[a] < 1 || !(spec_.cell[a] > 0)) throw std::invalid_argument("coarse_grain: cells must be >= 1 and sizes > 0");
  if (spec_.kernel == CgKernel::Gauss && !(spec_.width > 0)) throw std::invalid_argument("coarse_grain: width must be > 0");
  n_ = spec_.cells[0] * spec_.cells[1] * spec_.cells[2];
  mass_.assign(n_, 0.0);
  for (auto* v : {pos_, mom_})
    for (int a = 0; a < 3; ++a) v[a].assign(n_, 0.0);
  for (int a = 0; a < 6; ++a) {
    kin_[a].assign(spec_.stress ? n_ : 0, 0.0);
    con_[a].assign(spec_.stress ? n_ : 0, 0.0);
  }
  vol_.assign(species_, std::vector<double>(n_, 0.0));
}

void CoarseGrainer::clear() {
  for (auto* v : {&mass_}) std::fill(v->begin(), v->end(), 0.0);
  for (auto* v : {pos_, mom_})
    for (int a = 0; a < 3; ++a) std::fill(v[a].begin(), v[a].end(), 0.0);
  for (int a = 0; a < 6; ++a) {
    std::fill(kin_[a].begin(), kin_[a].end(), 0.0);
    std::fill(con_[a].begin(), con_[a].end(), 0.0);
  }
  for (auto& v : vol_) std::fill(v.begin(), v.end(), 0.0);
  samples_ = 0;
}

Vec3 CoarseGrainer::grid_coordinates(const Vec3& x) const {
  if (spec_.geometry == CgGeometry::Cartesian) {
    const Vec3 d = x - spec_.origin;
    return {dot(d, spec_.axes[0]), dot(d, spec_.axes[1]), dot(d, spec_.axes[2])};
  }
  const Vec3 d = x - spec_.base;
  const double z = dot(d, spec_.axis);
  return {norm(d - spec_.axis * z), 0.0, z};
}

Vec3 CoarseGrainer::grid_velocity(const Vec3& x, const Vec3& v) const {
  if (spec_.geometry == CgGeometry::Cartesian)
    return {dot(v, spec_.axes[0]), dot(v, spec_.axes[1]), dot(v, spec_.axes[2])};
  const Vec3 d = x - spec_.base;
  const Vec3 radial = d - spec_.axis * dot(d, spec_.axis);
  const double r = norm(radial);
  const Vec3 er = r > 0 ? radial * (1 / r) : any_perpendicular(spec_.axis);
  return {dot(v, er), dot(v, cross(spec_.axis, er)), dot(v, spec_.axis)};
}

Vec3 CoarseGrainer::centre(int c) const {
  const int i = c % spec_.cells[0], j = (c / spec_.cells[0]) % spec_.cells[1], k = c / (spec_.cells[0] * spec_.cells[1]);
  if (spec_.geometry == CgGeometry::Axisymmetric) return {(i + 0.5) * spec_.cell[0], 0.0, spec_.z_min + (k + 0.5) * spec_.cell[2]};
  return {(i + 0.5) * spec_.cell[0], (j + 0.5) * spec_.cell[1], (k + 0.5) * spec_.cell[2]};
}

// Weights of the cells along one axis for a point at q (measured from the
// axis's first face): the truncated Gaussian integrated over each cell by erf
// differences, normalised over its support, or the holding cell alone.
void CoarseGrainer::axis_weights(int a, double q, std::vector<std::pair<int, double>>& out) const {
  out.clear();
  const double h = spec_.cell[a];
  const int n = spec_.cells[a];
  if (spec_.kernel == CgKernel::Bins || !spec_.resolved(a)) {
    const int j = floor_div(q, h);
    if (j >= 0 && j < n) out.emplace_back(j, 1.0);
    return;
  }
  const double w = spec_.width, c = spec_.cutoff * w, s = 1 / (std::sqrt(2.0) * w);
  const int j0 = floor_div(q - c, h), j1 = floor_div(q + c, h);
  double total = 0;
  double prev = std::erf(-c * s);
  for (int j = j0; j <= j1; ++j) {
    const double hi = std::min((j + 1) * h, q + c);
    const double next = std::erf((hi - q) * s);
    const double wt = next - prev;
    prev = next;
    total += wt;
    if (j >= 0 && j < n && wt > 0) out.emplace_back(j, wt);
  }
  for (auto& [j, wt] : out) wt /= total;
}

// Radial weights of a particle at distance nu from the axis: Rice's density
// integrated over each ring by 8-point Gauss-Legendre, normalised over
// [max(0, nu - c), nu + c].
void CoarseGrainer::radial_weights(double nu, std::vector<std::pair<int, double>>& out) const {
  out.clear();
  const double h = spec_.cell[0];
  const int n = spec_.cells[0];
  if (spec_.kernel == CgKernel::Bins) {
    const int j = floor_div(nu, h);
    if (j < n) out.emplace_back(j, 1.0);
    return;
  }
  const double w = spec_.width, c = spec_.cutoff * w;
  const double lo = std::max(0.0, nu - c), hi = nu + c;
  const int j0 = floor_div(lo, h), j1 = floor_div(hi, h);
  double total = 0;
  for (int j = j0; j <= j1; ++j) {
    const double a = std::max(j * h, lo), b = std::min((j + 1) * h, hi);
    if (!(b > a)) continue;
    const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
    double wt = 0;
    for (int q = 0; q < 4; ++q)
      wt += kGl8w[q] * (rice(mid - half * kGl8x[q], nu, w) + rice(mid + half * kGl8x[q], nu, w));
    wt *= half;
    total += wt;
    if (j < n && wt > 0) out.emplace_back(j, wt);
  }
  if (total > 0)
    for (auto& [j, wt] : out) wt /= total;
}

void CoarseGrainer::weights(const Vec3& q, std::vector<Weight>& out) const {
  out.clear();
  thread_local std::vector<std::pair<int, double>> wa, wb, wc;
  if (spec_.geometry == CgGeometry::Axisymmetric) {
    radial_weights(q.x, wa);
    axis_weights(2, q.z - spec_.z_min, wc);
    for (const auto& [k, wk] : wc)
      for (const auto& [i, wi] : wa) out.push_back({i + spec_.cells[0] * k, wi * wk});
    return;
  }
  axis_weights(0, q.x, wa);
  axis_weights(1, q.y, wb);
  axis_weights(2, q.z, wc);
  const int nu = spec_.cells[0], nv = spec_.cells[1];
  for (const auto& [k, wk] : wc)
    for (const auto& [j, wj] : wb)
      for (const auto& [i, wi] : wa) out.push_back({i + nu * (j + nv * k), wi * wj * wk});
}

void CoarseGrainer::add(const Snapshot& s) {
  ++samples_;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Vec3 q = grid_coordinates(s.x[p]);
    weights(q, scratch_);
    if (scratch_.empty()) continue;
    const double m = s.mass[p];
    const double vp = 4.0 / 3.0 * std::numbers::pi * s.radius[p] * s.radius[p] * s.radius[p];
    const Vec3 v = grid_velocity(s.x[p], s.v[p]);
    const int sp = s.species[p];
    const bool counted = sp >= 0 && sp < species_;
    const double vv[6] = {v.x * v.x, v.y * v.y, v.z * v.z, v.x * v.y, v.x * v.z, v.y * v.z};
    for (const Weight& wt : scratch_) {
      const int c = wt.cell;
      const double mw = m * wt.w;
      mass_[c] += mw;
      for (int a = 0; a < 3; ++a) {
        pos_[a][c] += mw * q[a];
        mom_[a][c] += mw * v[a];
      }
      if (counted) vol_[sp][c] += vp * wt.w;
      if (spec_.stress)
        for (int a = 0; a < 6; ++a) kin_[a][c] += mw * vv[a];
    }
  }
  if (!spec_.stress || spec_.geometry != CgGeometry::Cartesian || !s.has_contacts) return;
  // Contact stress: f (x) b spread along the branch from B (partner centre or
  // wall contact point) to A (the particle's centre).
  for (const ContactRecord& r : s.contacts) {
    if (r.i < 0 || r.i >= static_cast<int>(s.size())) continue;
    const Vec3 a = s.x[r.i];
    const Vec3 b = r.j >= 0 ? s.x[r.j] : r.point;
    const Vec3 f = grid_velocity(a, r.normal * r.normal_force);  // the same rotation into grid axes
    const Vec3 br = grid_velocity(a, a - b);
    const double fb[6] = {f.x * br.x,
                          f.y * br.y,
                          f.z * br.z,
                          0.5 * (f.x * br.y + f.y * br.x),
                          0.5 * (f.x * br.z + f.z * br.x),
                          0.5 * (f.y * br.z + f.z * br.y)};
    for (int g = 0; g < 4; ++g) {
      const double x = g < 2 ? -kGl4x[g] : kGl4x[g - 2];
      const double gw = 0.5 * kGl4w[g < 2 ? g : g - 2];  // on [0, 1]
      weights(grid_coordinates(b + (a - b) * (0.5 * (1 + x))), scratch_);
      for (const Weight& wt : scratch_)
        for (int k = 0; k < 6; ++k) con_[k][wt.cell] += gw * wt.w * fb[k];
    }
  }
}

CgField CoarseGrainer::field() const {
  CgField f;
  f.count = n_;
  f.samples = samples_;
  const double ns = std::max(1, samples_);
  const bool rings = spec_.geometry == CgGeometry::Axisymmetric;
  const int nu = spec_.cells[0], nv = spec_.cells[1], nw = spec_.cells[2];
  f.volume.resize(n_);
  f.density.assign(n_, 0.0);
  f.solid_fraction.assign(n_, 0.0);
  f.fraction.assign(species_, std::vector<double>(n_, kNaN));
  f.velocity.assign(n_, {kNaN, kNaN, kNaN});
  f.centroid.resize(n_);
  f.shear_rate.assign(n_, kNaN);
  for (int c = 0; c < n_; ++c) {
    if (rings) {
      const int i = c % nu;
      const double r0 = i * spec_.cell[0], r1 = r0 + spec_.cell[0];
      f.volume[c] = std::numbers::pi * (r1 * r1 - r0 * r0) * spec_.cell[2];
    } else {
      f.volume[c] = spec_.cell[0] * spec_.cell[1] * spec_.cell[2];
    }
    const double v = f.volume[c] * ns;
    f.density[c] = mass_[c] / v;
    f.mass += mass_[c] / ns;
    double solid = 0;
    for (int k = 0; k < species_; ++k) solid += vol_[k][c];
    f.solid_fraction[c] = solid / v;
    if (solid > 0)
      for (int k = 0; k < species_; ++k) f.fraction[k][c] = vol_[k][c] / solid;
    f.centroid[c] = centre(c);
    if (mass_[c] > 0) {
      f.velocity[c] = {mom_[0][c] / mass_[c], mom_[1][c] / mass_[c], mom_[2][c] / mass_[c]};
      for (int a = 0; a < 3; ++a)
        if (rings ? a != 1 : spec_.resolved(a)) f.centroid[c][a] = pos_[a][c] / mass_[c];
    }
  }
  // Velocity gradient by least squares over the neighbouring cells (the 3^d - 1
  // around, d resolved axes) against the centroids.
  std::vector<int> axes;
  for (int a = 0; a < 3; ++a)
    if (rings ? a != 1 : spec_.resolved(a)) axes.push_back(a);
  const int d = static_cast<int>(axes.size());
  auto usable = [&](int c) { return f.solid_fraction[c] >= spec_.min_solid_fraction && mass_[c] > 0; };
  for (int c = 0; c < n_ && d > 0; ++c) {
    if (!usable(c)) continue;
    const int idx[3] = {c % nu, (c / nu) % nv, c / (nu * nv)};
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero(), rhs = Eigen::Matrix3d::Zero();
    int used = 0;
    const int span = d == 1 ? 3 : d == 2 ? 9 : 27;
    for (int o = 0; o < span; ++o) {
      int off[3] = {0, 0, 0}, rest = o;
      for (int a = 0; a < d; ++a) {
        off[axes[a]] = rest % 3 - 1;
        rest /= 3;
      }
      if (off[0] == 0 && off[1] == 0 && off[2] == 0) continue;
      const int i = idx[0] + off[0], j = idx[1] + off[1], k = idx[2] + off[2];
      if (i < 0 || i >= nu || j < 0 || j >= nv || k < 0 || k >= nw) continue;
      const int nb = i + nu * (j + nv * k);
      if (!usable(nb)) continue;
      Eigen::Vector3d dx = Eigen::Vector3d::Zero(), dv;
      for (int a = 0; a < d; ++a) dx[a] = f.centroid[nb][axes[a]] - f.centroid[c][axes[a]];
      for (int a = 0; a < 3; ++a) dv[a] = f.velocity[nb][a] - f.velocity[c][a];
      m += dx * dx.transpose();
      rhs += dx * dv.transpose();
      ++used;
    }
    if (used < d) continue;
    const Eigen::MatrixXd md = m.topLeftCorner(d, d);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(md);
    lu.setThreshold(1e-8);
    if (lu.rank() < d) continue;
    const Eigen::MatrixXd g = lu.solve(rhs.topRows(d));  // g(b, a) = d v_a / d x_{axes[b]}
    Eigen::Matrix3d grad = Eigen::Matrix3d::Zero();      // grad(a, b) = d v_a / d x_b
    for (int b = 0; b < d; ++b)
      for (int a = 0; a < 3; ++a) grad(a, axes[b]) = g(b, a);
    Eigen::Matrix3d strain;
    if (rings) {
      // (r, theta, z): D_rr = du_r/dr, D_tt = u_r / r, D_zz = du_z/dz,
      // D_rt = (du_t/dr - u_t / r)/2, D_rz = (du_r/dz + du_z/dr)/2, D_tz = (du_t/dz)/2.
      const double r = f.centroid[c][0];
      const Vec3 u = f.velocity[c];
      strain.setZero();
      strain(0, 0) = grad(0, 0);
      strain(1, 1) = r > 0 ? u.x / r : 0.0;
      strain(2, 2) = grad(2, 2);
      strain(0, 1) = strain(1, 0) = 0.5 * (grad(1, 0) - (r > 0 ? u.y / r : 0.0));
      strain(0, 2) = strain(2, 0) = 0.5 * (grad(0, 2) + grad(2, 0));
      strain(1, 2) = strain(2, 1) = 0.5 * grad(1, 2);
    } else {
      strain = 0.5 * (grad + grad.transpose());
    }
    strain -= strain.trace() / 3 * Eigen::Matrix3d::Identity();
    f.shear_rate[c] = std::sqrt(2 * strain.squaredNorm());
  }
  if (spec_.stress && !rings) {
    f.stress.assign(n_, {0, 0, 0, 0, 0, 0});
    for (int c = 0; c < n_; ++c) {
      const double v = f.volume[c] * ns;
      const Vec3 u = mass_[c] > 0 ? f.velocity[c] : Vec3{};
      const double uu[6] = {u.x * u.x, u.y * u.y, u.z * u.z, u.x * u.y, u.x * u.z, u.y * u.z};
      for (int k = 0; k < 6; ++k) f.stress[c][k] = (kin_[k][c] - mass_[c] * uu[k] + con_[k][c]) / v;
    }
  }
  return f;
}

std::vector<double> CoarseGrainer::state() const {
  std::vector<double> v(mass_);
  auto put = [&](const std::vector<double>& x) { v.insert(v.end(), x.begin(), x.end()); };
  for (int a = 0; a < 3; ++a) put(pos_[a]), put(mom_[a]);
  for (int a = 0; a < 6; ++a) put(kin_[a]), put(con_[a]);
  for (const auto& x : vol_) put(x);
  return v;
}

void CoarseGrainer::set_state(const std::vector<double>& v, int samples) {
  std::size_t at = 0;
  auto get = [&](std::vector<double>& x) {
    if (at + x.size() > v.size()) throw std::runtime_error("coarse_grain: checkpoint state is too short");
    std::copy(v.begin() + at, v.begin() + at + x.size(), x.begin());
    at += x.size();
  };
  get(mass_);
  for (int a = 0; a < 3; ++a) get(pos_[a]), get(mom_[a]);
  for (int a = 0; a < 6; ++a) get(kin_[a]), get(con_[a]);
  for (auto& x : vol_) get(x);
  if (at != v.size()) throw std::runtime_error("coarse_grain: checkpoint state has the wrong size");
  samples_ = samples;
}

}  // namespace demix
