#include "continuum/solver.hpp"

#include "core/parallel.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace demix::continuum {
namespace {

constexpr int kMaxSpecies = 8;
constexpr double kEmpty = 1e-14;  // a cell with less solid fraction holds nothing
constexpr int kBlockRows = 8;     // rows per block of the face sweep: fixed, so that any thread count gives the same bits

// Van Leer's limited slope (van Leer 1974): the harmonic mean of the two
// one-sided differences when they agree in sign, else zero. Half of it added
// to the cell value stays between the cell's and the neighbour's values.
inline double van_leer(double a, double b) { return a * b > 0 ? 2 * a * b / (a + b) : 0.0; }

}  // namespace

Solver::Solver(Grid g, Flow f, Transport t, SolverOptions o)
    : grid_(std::move(g)), flow_(std::move(f)), transport_(std::move(t)), options_(o), ns_(transport_.species) {
  check_grid(grid_);
  const int n = grid_.cells(), ns = ns_, nx = grid_.nx, nz = grid_.nz, cx = nx + 1;
  if (ns < 2 || ns > kMaxSpecies) throw std::invalid_argument("the solver takes 2 to 8 species");
  for (const auto& p : transport_.pairs)
    if (p.rising < 0 || p.rising >= ns || p.sinking < 0 || p.sinking >= ns || p.rising == p.sinking)
      throw std::invalid_argument("a segregation pair names a species that does not exist, or one species twice");
  if (transport_.diffusion < 0 || transport_.diffusion_shear < 0)
    throw std::invalid_argument("diffusion coefficients must be zero or positive");
  if (transport_.diffusion_shear > 0 && static_cast<int>(transport_.diameter.size()) != ns)
    throw std::invalid_argument("shear-driven diffusion needs a diameter for every species");
  if (flow_.kind == FlowKind::None) {
    flow_.fx.assign(grid_.x_faces(), 0.0);
    flow_.fz.assign(grid_.z_faces(), 0.0);
  }
  if (static_cast<int>(flow_.fx.size()) != grid_.x_faces() || static_cast<int>(flow_.fz.size()) != grid_.z_faces())
    throw std::invalid_argument("the flow's faces do not match the grid");
  if (flow_.shear_rate.empty()) flow_.shear_rate.assign(n, 0.0);
  if (static_cast<int>(flow_.shear_rate.size()) != n) throw std::invalid_argument("the shear rate does not match the grid");
  if (!flow_.up_x.empty() && (static_cast<int>(flow_.up_x.size()) != n || static_cast<int>(flow_.up_z.size()) != n))
    throw std::invalid_argument("the rising directions do not match the grid");
  if (!(options_.cfl >= 0 && options_.cfl <= 1)) throw std::invalid_argument("cfl must be in (0, 1]");
  volume_.resize(n);
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) volume_[grid_.cell(i, k)] = grid_.volume(i);
  // Face areas by column, and the open faces: where the flow crosses the
  // domain's or the mask's edge.
  for (int i = 0; i <= nx; ++i) {
    area_x_.push_back(grid_.area_x(i));
    if (i < nx) area_z_.push_back(grid_.area_z(i));
  }
  auto open = [&](int a, int b, double flux, int side_a, int side_b) {
    const bool ai = a >= 0 && grid_.is_inside(a), bi = b >= 0 && grid_.is_inside(b);
    if (ai && !bi && flux != 0) open_.push_back({a, flux, side_a});
    if (bi && !ai && flux != 0) open_.push_back({b, -flux, side_b});
  };
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i <= nx; ++i)
      open(i > 0 ? grid_.cell(i - 1, k) : -1, i < nx ? grid_.cell(i, k) : -1, flow_.fx[i + cx * k], 1, 0);
  for (int k = 0; k <= nz; ++k)
    for (int i = 0; i < nx; ++i)
      open(k > 0 ? grid_.cell(i, k - 1) : -1, k < nz ? grid_.cell(i, k) : -1, flow_.fz[i + nx * k], 3, 2);
  inside_.resize(n);
  for (int c = 0; c < n; ++c) inside_[c] = grid_.is_inside(c) ? 1 : 0;
  phi_.assign(static_cast<std::size_t>(n) * ns, 0.0);
  stage_ = rate_ = conc_ = phi_;
  capacity_.assign(n, 0.0);
  if (options_.cfl == 0) options_.cfl = options_.scheme == Scheme::Upwind ? 0.9 : 0.45;
  if (options_.scheme == Scheme::Muscl)
    for (auto& f : face_) f = phi_;
  total_.assign(n, 0.0);
  dbar_.assign(n, 0.0);
  inflow_.assign(ns, 0.0);
  outflow_.assign(ns, 0.0);
  inflowed_.assign(ns, 0.0);
  out_rate_.assign(ns, 0.0);
  in_rate_.assign(ns, 0.0);
}

void Solver::set_state(const std::vector<std::vector<double>>& phi) {
  if (static_cast<int>(phi.size()) != ns_) throw std::invalid_argument("one field per species");
  for (const auto& p : phi) {
    if (static_cast<int>(p.size()) != grid_.cells()) throw std::invalid_argument("a field does not match the grid");
    for (double v : p)
      if (!(v >= 0 && v <= 1)) throw std::invalid_argument("partial volume fractions must lie in [0, 1]");
  }
  for (int c = 0; c < grid_.cells(); ++c) {
    double s = 0;
    for (int k = 0; k < ns_; ++k) {
      phi_[c * ns_ + k] = grid_.is_inside(c) ? phi[k][c] : 0.0;
      s += phi_[c * ns_ + k];
    }
    if (s > 1 + 1e-12) throw std::invalid_argument("the solid fraction of a cell exceeds 1");
  }
}

void Solver::set_inflow(std::vector<double> phi_in) {
  if (static_cast<int>(phi_in.size()) != ns_) throw std::invalid_argument("the inflow needs one fraction per species");
  double s = 0;
  for (double v : phi_in) {
    if (!(v >= 0 && v <= 1)) throw std::invalid_argument("inflow fractions must lie in [0, 1]");
    s += v;
  }
  if (s > 1 + 1e-12) throw std::invalid_argument("the inflow's solid fraction exceeds 1");
  inflow_ = std::move(phi_in);
}

double Solver::solid_fraction(int c) const {
  double s = 0;
  for (int k = 0; k < ns_; ++k) s += std::max(phi_[c * ns_ + k], 0.0);
  return s;
}

double Solver::concentration(int species, int c) const {
  const double s = solid_fraction(c);
  return s > kEmpty ? std::max(phi_[c * ns_ + species], 0.0) / s : 0.0;
}

std::vector<double> Solver::volumes() const {
  std::vector<double> v(ns_, 0.0);
  for (int k = 0; k < ns_; ++k)
    for (int c = 0; c < grid_.cells(); ++c) v[k] += phi_[c * ns_ + k] * volume_[c];
  return v;
}

template <int NS>
void Solver::reconstruct(const std::vector<double>& phi) {
  const int n = grid_.cells(), nx = grid_.nx, nz = grid_.nz;
  const double* d = transport_.diameter.data();
  const bool need_dbar = transport_.diffusion_shear > 0;
  parallel_for(options_.threads, static_cast<std::size_t>(n), [&](std::size_t cc) {
    const int c = static_cast<int>(cc);
    const double* p = &phi[static_cast<std::size_t>(c) * NS];
    double s = 0;
    for (int k = 0; k < NS; ++k) s += std::max(p[k], 0.0);
    total_[c] = s;
    double* q = &conc_[static_cast<std::size_t>(c) * NS];
    const double inv = s > kEmpty ? 1 / s : 0.0;
    double db = 0;
    for (int k = 0; k < NS; ++k) {
      q[k] = std::max(p[k], 0.0) * inv;
      if (need_dbar) db += q[k] * d[k];
    }
    dbar_[c] = db;
  });
  if (options_.scheme == Scheme::Upwind) return;
  const std::uint8_t* __restrict inside = inside_.data();
  const double* __restrict total = total_.data();
  const double* __restrict conc = conc_.data();
  double* __restrict fw = face_[0].data();
  double* __restrict fe = face_[1].data();
  double* __restrict fs = face_[2].data();
  double* __restrict fn = face_[3].data();
  auto filled = [&](int c) { return inside[c] && total[c] > kEmpty; };
  parallel_for(options_.threads, static_cast<std::size_t>(nz), [&](std::size_t row) {
    const int kz = static_cast<int>(row);
    for (int i = 0; i < nx; ++i) {
      const int c = kz * nx + i;
      const std::size_t at = static_cast<std::size_t>(c) * NS;
      if (!filled(c)) {
        for (int k = 0; k < NS; ++k) fw[at + k] = fe[at + k] = fs[at + k] = fn[at + k] = 0;
        continue;
      }
      const bool w = i > 0 && filled(c - 1), e = i + 1 < nx && filled(c + 1);
      const bool s = kz > 0 && filled(c - nx), t = kz + 1 < nz && filled(c + nx);
      const double* q = conc + at;
      double sw = 0, se = 0, ss = 0, sn = 0;
      for (int k = 0; k < NS; ++k) {
        const double v = q[k];
        const double sx = w && e ? van_leer(v - q[k - NS], q[k + NS] - v) : 0.0;
        const double sz = s && t ? van_leer(v - q[k - NS * nx], q[k + NS * nx] - v) : 0.0;
        fw[at + k] = v - 0.5 * sx;
        fe[at + k] = v + 0.5 * sx;
        fs[at + k] = v - 0.5 * sz;
        fn[at + k] = v + 0.5 * sz;
        sw += fw[at + k];
        se += fe[at + k];
        ss += fs[at + k];
        sn += fn[at + k];
      }
      // Each species is limited on its own: renormalise so that the face
      // values sum to one (for two species the limiter's symmetry already does).
      const double iw = sw > 0 ? 1 / sw : 0.0, ie = se > 0 ? 1 / se : 0.0, is = ss > 0 ? 1 / ss : 0.0,
                   in = sn > 0 ? 1 / sn : 0.0;
      for (int k = 0; k < NS; ++k) {
        fw[at + k] *= iw;
        fe[at + k] *= ie;
        fs[at + k] *= is;
        fn[at + k] *= in;
      }
    }
  });
}

namespace {

// What the face kernel reads and writes, as restrict pointers and values in
// registers: a closure of references would make the compiler reload every
// input after each store to the rates.
template <int NS>
struct FaceKernel {
  const double* __restrict conc;
  const double* __restrict total;
  const double* __restrict shear;
  const double* __restrict dbar;
  double* __restrict rate;
  double* __restrict cap;
  const PairSegregation* pairs;
  int npairs;
  double scale, d0, kappa;
  bool mixture;

  // One interior face between cells a (below or left) and b; `base` its
  // volume flux a -> b, e the rising direction's component along a -> b,
  // from_a / from_b the two cells' values on this face.
  inline void operator()(int a, int b, double base, double area, double conductance_geometry, double e,
                         const double* __restrict from_a, const double* __restrict from_b) const {
    double flux[NS];
    for (int k = 0; k < NS; ++k) flux[k] = 0;
    double cap_a = 0, cap_b = 0;
    const double ta = total[a], tb = total[b];
    // Advection, upwind.
    const double u = base * scale;
    if (u > 0) {
      const double solid = mixture ? u * ta : u;
      for (int k = 0; k < NS; ++k) flux[k] = solid * from_a[k];
      cap_a = solid;
    } else if (u < 0) {
      const double solid = mixture ? u * tb : u;
      for (int k = 0; k < NS; ++k) flux[k] = solid * from_b[k];
      cap_b = -solid;
    }
    const double pf = ta < tb ? ta : tb;
    if (pf > kEmpty) {
      const double gamma = 0.5 * (shear[a] + shear[b]) * scale;
      // Segregation: the rising species from below the face, the sinking one
      // from above. What leaves a cell is its own concentration times the
      // partner's on the other side: that product, over the leaving species'
      // concentration, bounds the step (and nothing of an absent species leaves).
      for (int j = 0; j < npairs; ++j) {
        const PairSegregation& p = pairs[j];
        const double s = (p.velocity + p.shear_coefficient * gamma) * e * pf * area;
        if (s > 0) {
          const double ra = from_a[p.rising], sb = from_b[p.sinking];
          const double q = s * ra * sb;
          flux[p.rising] += q;
          flux[p.sinking] -= q;
          if (ra > 0) cap_a += s * sb;
          if (sb > 0) cap_b += s * ra;
        } else if (s < 0) {
          const double rb = from_b[p.rising], sa = from_a[p.sinking];
          const double q = -s * rb * sa;
          flux[p.rising] -= q;
          flux[p.sinking] += q;
          if (rb > 0) cap_b -= s * sa;
          if (sa > 0) cap_a -= s * rb;
        }
      }
      // Diffusion, central.
      double d = d0;
      if (kappa > 0) {
        const double db = 0.5 * (dbar[a] + dbar[b]);
        d += kappa * gamma * db * db;
      }
      if (d > 0) {
        const double cond = d * pf * conductance_geometry;
        const double* __restrict ca = conc + a * NS;
        const double* __restrict cb = conc + b * NS;
        for (int k = 0; k < NS; ++k) flux[k] -= cond * (cb[k] - ca[k]);
        cap_a += cond;
        cap_b += cond;
      }
    }
    for (int k = 0; k < NS; ++k) {
      rate[a * NS + k] -= flux[k];
      rate[b * NS + k] += flux[k];
    }
    cap[a] += cap_a;
    cap[b] += cap_b;
  }
};

}  // namespace

template <int NS>
void Solver::rates(const std::vector<double>& phi, double t) {
  const int n = grid_.cells();
  reconstruct<NS>(phi);
  std::fill(rate_.begin(), rate_.end(), 0.0);
  std::fill(capacity_.begin(), capacity_.end(), 0.0);
  std::fill(out_rate_.begin(), out_rate_.end(), 0.0);
  std::fill(in_rate_.begin(), in_rate_.end(), 0.0);
  const bool mixture = flow_.kind == FlowKind::Mixture;
  const bool muscl = options_.scheme == Scheme::Muscl;
  const double* conc = conc_.data();
  const double* total = total_.data();
  double scale = flow_.scale(t);
  if (!flow_.outflow_time.empty()) {
    // Held discharge: what would leave at the fluxes as built, scaled to the target.
    double out = 0;
    for (const OpenFace& o : open_)
      if (o.outflux > 0) out += mixture ? o.outflux * total[o.c] : o.outflux;
    const double target = flow_.target_outflow(t);
    scale = out > 0 ? std::min(target / out, flow_.scale_cap) : flow_.scale_cap;
  }
  // Face values: the cell values (upwind) or the reconstructed ones (muscl).
  const double* west = muscl ? face_[0].data() : conc;
  const double* east = muscl ? face_[1].data() : conc;
  const double* south = muscl ? face_[2].data() : conc;
  const double* north = muscl ? face_[3].data() : conc;
  double* rate = rate_.data();
  double* cap = capacity_.data();
  const FaceKernel<NS> face{conc,         total, flow_.shear_rate.data(), dbar_.data(),
                            rate,         cap,   transport_.pairs.data(), static_cast<int>(transport_.pairs.size()),
                            scale,        transport_.diffusion,           transport_.diffusion_shear,
                            mixture};
  const std::uint8_t* inside = inside_.data();
  // Interior faces row by row: the x-faces of row kz, then the z-faces above
  // it. A face between two empty cells carries nothing.
  const int nx = grid_.nx, nz = grid_.nz, cx = nx + 1;
  const double* fx = flow_.fx.data();
  const double* fz = flow_.fz.data();
  const double ex = transport_.up_x, ez = transport_.up_z, dx = grid_.dx, dz = grid_.dz;
  // The rising direction per cell when the flow sets it (across the flow), else one for all.
  const bool local_up = !flow_.up_x.empty();
  const double* upx = flow_.up_x.data();
  const double* upz = flow_.up_z.data();
  auto x_faces = [&](int kz) {
    const int row = kz * nx;
    // Odd faces, then even ones: consecutive faces of a pass share no cell,
    // so no addition waits for the one before it to be stored.
    for (int first = 1; first <= 2; ++first)
      for (int i = first; i < nx; i += 2) {
        const int a = row + i - 1, b = a + 1;
        if (!(inside[a] & inside[b]) || (total[a] <= kEmpty && total[b] <= kEmpty)) continue;
        const double e = local_up ? 0.5 * (upx[a] + upx[b]) : ex;
        face(a, b, fx[i + cx * kz], area_x_[i], area_x_[i] / dx, e, east + a * NS, west + b * NS);
      }
  };
  auto z_faces_above = [&](int kz) {
    const int row = kz * nx;
    for (int i = 0; i < nx; ++i) {
      const int a = row + i, b = a + nx;
      if (!(inside[a] & inside[b]) || (total[a] <= kEmpty && total[b] <= kEmpty)) continue;
      const double e = local_up ? 0.5 * (upz[a] + upz[b]) : ez;
      face(a, b, fz[i + nx * (kz + 1)], area_z_[i], area_z_[i] / dz, e, north + a * NS, south + b * NS);
    }
  };
  // Blocks of kBlockRows rows, the same for any thread count: first every
  // block's own faces (blocks share no cell, so they run side by side), then
  // the rows of faces between blocks. Each cell adds its faces in an order
  // that depends on the blocks only, so any number of threads gives the same bits.
  const int blocks = (nz + kBlockRows - 1) / kBlockRows;
  parallel_for(options_.threads, static_cast<std::size_t>(blocks), [&](std::size_t b) {
    const int r0 = static_cast<int>(b) * kBlockRows, r1 = std::min(nz, r0 + kBlockRows);
    for (int kz = r0; kz < r1; ++kz) {
      x_faces(kz);
      if (kz + 1 < r1) z_faces_above(kz);
    }
  });
  if (blocks > 1)
    parallel_for(options_.threads, static_cast<std::size_t>(blocks - 1),
                 [&](std::size_t b) { z_faces_above((static_cast<int>(b) + 1) * kBlockRows - 1); });
  double inflow_total = 0;
  for (double v : inflow_) inflow_total += v;
  const double* sides[4] = {west, east, south, north};
  for (const OpenFace& o : open_) {
    const double u = o.outflux * scale;
    const int c = o.c;
    if (u > 0) {
      const double solid = mixture ? u * total[c] : u;
      const double* side = sides[o.side] + c * NS;
      for (int k = 0; k < NS; ++k) {
        const double q = solid * side[k];
        rate[c * NS + k] -= q;
        out_rate_[k] += q;
      }
      cap[c] += solid;
    } else if (u < 0) {
      for (int k = 0; k < NS; ++k) {
        const double q = mixture ? -u * inflow_[k] : (inflow_total > 0 ? -u * inflow_[k] / inflow_total : 0.0);
        rate[c * NS + k] += q;
        in_rate_[k] += q;
      }
    }
  }
  // Every species k leaves cell c at most at c_k cap_c: phi_k stays >= 0 for
  // dt <= Phi V / cap_c.
  std::vector<double> worst(blocks, 0.0);  // the largest is the same in any order
  parallel_for(options_.threads, static_cast<std::size_t>(blocks), [&](std::size_t b) {
    const int c0 = static_cast<int>(b) * kBlockRows * nx, c1 = std::min(n, c0 + kBlockRows * nx);
    for (int c = c0; c < c1; ++c) {
      const double inv = 1 / volume_[c];
      for (int k = 0; k < NS; ++k) rate[c * NS + k] *= inv;
      if (total[c] > kEmpty) worst[b] = std::max(worst[b], cap[c] / (total[c] * volume_[c]));
    }
  });
  const double largest = *std::max_element(worst.begin(), worst.end());
  dt_limit_ = largest > 0 ? 1 / largest : std::numeric_limits<double>::infinity();
}

template <int NS>
void Solver::step(double t_end) {
  const std::size_t m = phi_.size();
  rates<NS>(phi_, time_);
  double dt = std::min({options_.cfl * dt_limit_, options_.max_dt, t_end - time_});
  if (options_.fixed_dt > 0) dt = std::min(dt, options_.fixed_dt);
  if (!(dt > 0)) throw std::runtime_error("the continuum solver's time step fell to zero");
  if (options_.scheme == Scheme::Upwind) {
    parallel_for(options_.threads, m, [&](std::size_t j) { phi_[j] += dt * rate_[j]; });
    for (int k = 0; k < NS; ++k) {
      outflow_[k] += dt * out_rate_[k];
      inflowed_[k] += dt * in_rate_[k];
    }
  } else {
    // SSP-RK2 (Heun): phi* = phi + dt L(phi); phi' = (phi + phi* + dt L(phi*)) / 2.
    parallel_for(options_.threads, m, [&](std::size_t j) { stage_[j] = phi_[j] + dt * rate_[j]; });
    double out1[NS], in1[NS];
    for (int k = 0; k < NS; ++k) out1[k] = out_rate_[k], in1[k] = in_rate_[k];
    rates<NS>(stage_, time_ + dt);
    parallel_for(options_.threads, m, [&](std::size_t j) { phi_[j] = 0.5 * (phi_[j] + stage_[j] + dt * rate_[j]); });
    for (int k = 0; k < NS; ++k) {
      outflow_[k] += 0.5 * dt * (out1[k] + out_rate_[k]);
      inflowed_[k] += 0.5 * dt * (in1[k] + in_rate_[k]);
    }
  }
  time_ += dt;
  ++steps_;
}

void Solver::advance_to(double t_end) {
  while (time_ < t_end && (t_end - time_) > 1e-12 * std::max(1.0, std::fabs(t_end))) {
    switch (ns_) {
      case 2: step<2>(t_end); break;
      case 3: step<3>(t_end); break;
      case 4: step<4>(t_end); break;
      case 5: step<5>(t_end); break;
      case 6: step<6>(t_end); break;
      case 7: step<7>(t_end); break;
      default: step<8>(t_end); break;
    }
  }
  time_ = std::max(time_, t_end);
}

}  // namespace demix::continuum
