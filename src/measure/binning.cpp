#include "measure/binning.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

namespace demix {

std::vector<Bin> bin_composition(const Snapshot& s, const BinGrid& g, int species, const Region* region) {
  const Vec3 a = g.axis * (1.0 / norm(g.axis));
  const Vec3 e1 = any_perpendicular(a), e2 = cross(a, e1);
  std::map<std::tuple<long, long, long>, Bin> bins;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (region && !region->contains(s.x[i])) continue;
    const Vec3 d = s.x[i] - g.base;
    std::tuple<long, long, long> key{0, 0, 0};
    switch (g.shape) {
      case BinShape::Cubic:
        key = {std::lround(std::floor(d.x / g.size)), std::lround(std::floor(d.y / g.size)),
               std::lround(std::floor(d.z / g.size))};
        break;
      case BinShape::Vertical:
        key = {std::lround(std::floor(dot(d, a) / g.size)), 0, 0};
        break;
      case BinShape::Radial:
        key = {std::lround(std::floor(norm(d - a * dot(d, a)) / g.size)), 0, 0};
        break;
      case BinShape::Circumferential: {
        double phi = std::atan2(dot(d, e2), dot(d, e1));
        if (phi < 0) phi += 2 * std::numbers::pi;
        key = {std::lround(std::floor(phi / g.size)), 0, 0};
        break;
      }
    }
    Bin& b = bins[key];
    b.mass += s.mass[i];
    b.count += 1;
    if (s.species[i] == species) b.mass_species += s.mass[i];
  }
  std::vector<Bin> out;
  out.reserve(bins.size());
  for (const auto& [k, b] : bins) out.push_back(b);
  return out;
}

int classify_level(double r, const std::array<double, 4>& t) {
  if (r < t[0]) return 0;
  if (r < t[1]) return 1;
  if (r <= t[2]) return 2;
  if (r <= t[3]) return 3;
  return 4;
}

namespace {

// Cell coordinates of a point in the slab, false when outside.
bool slab_cell(const LocalGridSpec& g, Vec3 x, int nu, int nv, int& iu, int& iv) {
  const Vec3 n = cross(g.u, g.v);
  const Vec3 d = x - g.origin;
  if (g.thickness > 0 && std::fabs(dot(d, n)) > 0.5 * g.thickness) return false;
  const double cu = dot(d, g.u) / g.cell, cv = dot(d, g.v) / g.cell;
  if (cu < 0 || cv < 0) return false;
  iu = static_cast<int>(cu);
  iv = static_cast<int>(cv);
  return iu < nu && iv < nv;
}

}  // namespace

double slab_fraction(const Snapshot& s, const LocalGridSpec& g) {
  const int nu = static_cast<int>(std::ceil(g.width / g.cell - 1e-9)), nv = static_cast<int>(std::ceil(g.height / g.cell - 1e-9));
  double m = 0, ms = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    int iu, iv;
    if (!slab_cell(g, s.x[i], nu, nv, iu, iv)) continue;
    m += s.mass[i];
    if (s.species[i] == g.species) ms += s.mass[i];
  }
  return m > 0 ? ms / m : 0;
}

LocalGridResult local_grid(const Snapshot& s, const LocalGridSpec& g, double x0) {
  const int nu = static_cast<int>(std::ceil(g.width / g.cell - 1e-9));
  const int nv = static_cast<int>(std::ceil(g.height / g.cell - 1e-9));
  LocalGridResult r;
  r.cells.resize(static_cast<std::size_t>(nu) * nv);
  for (int iv = 0; iv < nv; ++iv)
    for (int iu = 0; iu < nu; ++iu) {
      LocalCell& c = r.cells[static_cast<std::size_t>(iv) * nu + iu];
      c.iu = iu;
      c.iv = iv;
      const double off = std::fabs((iu + 0.5) * g.cell - 0.5 * g.width);
      const double ch = g.centre_half > 0 ? g.centre_half : g.width / 6;
      const double mh = g.middle_half > 0 ? g.middle_half : g.width / 3;
      c.band = off < ch ? 0 : off < mh ? 1 : 2;
    }
  for (std::size_t i = 0; i < s.size(); ++i) {
    int iu, iv;
    if (!slab_cell(g, s.x[i], nu, nv, iu, iv)) continue;
    LocalCell& c = r.cells[static_cast<std::size_t>(iv) * nu + iu];
    c.mass += s.mass[i];
    c.volume += 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius[i], 3);
    c.count += 1;
    if (s.species[i] == g.species) c.mass_species += s.mass[i];
  }
  const double cell_volume = g.cell * g.cell * g.thickness;
  for (LocalCell& c : r.cells) {
    const bool sparse = g.min_solid_fraction > 0 && cell_volume > 0 && c.volume < g.min_solid_fraction * cell_volume;
    if (c.count < g.min_particles || sparse || c.mass <= 0 || x0 <= 0) {
      if (c.count > 0) ++r.empty[c.band];
      continue;
    }
    c.ratio = c.mass_species / c.mass / x0;
    c.level = classify_level(c.ratio, g.thresholds);
    ++r.occupied[c.band];
    ++r.level_count[c.band][c.level];
  }
  return r;
}

std::vector<std::vector<double>> annulus_volumes(const Snapshot& s, Vec3 base, Vec3 axis, double thickness,
                                                 double r_max, int species_count) {
  const Vec3 a = axis * (1.0 / norm(axis));
  const int n = std::max(1, static_cast<int>(std::ceil(r_max / thickness - 1e-9)));
  std::vector<std::vector<double>> vol(static_cast<std::size_t>(n), std::vector<double>(species_count, 0.0));
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 d = s.x[i] - base;
    const double r = norm(d - a * dot(d, a));
    const int k = static_cast<int>(r / thickness);
    if (k >= n || s.species[i] < 0 || s.species[i] >= species_count) continue;
    vol[k][s.species[i]] += 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius[i], 3);
  }
  return vol;
}

std::vector<double> histogram_density(const std::vector<double>& values, double lo, double hi, int bins) {
  std::vector<double> h(static_cast<std::size_t>(bins), 0.0);
  if (values.empty() || !(hi > lo) || bins < 1) return h;
  const double w = (hi - lo) / bins;
  for (double x : values) {
    if (x < lo || x >= hi) continue;
    h[std::min(bins - 1, static_cast<int>((x - lo) / w))] += 1;
  }
  for (double& c : h) c /= static_cast<double>(values.size()) * w;
  return h;
}

}  // namespace demix
