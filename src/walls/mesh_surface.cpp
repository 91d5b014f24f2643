#include "walls/mesh_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/lanes.hpp"

namespace demix {
namespace {

enum class Feature : std::uint8_t { Face, Edge, Vertex };

struct Closest {
  Vec3 point;
  Feature feature;
  int index;  // edge k (between v[k] and v[k+1]) or vertex k of the triangle
};

// Closest point on triangle abc to p, with the Voronoi region it lies in
// (Ericson 2005, sec. 5.1.5, ClosestPtPointTriangle).
Closest closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {a, Feature::Vertex, 0};
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {b, Feature::Vertex, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {a + ab * (d1 / (d1 - d3)), Feature::Edge, 0};
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {c, Feature::Vertex, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {a + ac * (d2 / (d2 - d6)), Feature::Edge, 2};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return {b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))), Feature::Edge, 1};
  const double denom = 1 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), Feature::Face, 0};
}

// closest_on_triangle on kLanes (point, triangle) pairs at once. Every
// region's answer is computed on every lane, and they are taken from the last
// region to the first, so that each lane keeps the first region that holds,
// in closest_on_triangle's order, computed by its expressions: the same bits.
// `code` numbers the regions in that order (kRegions). Lanes of regions not
// taken may divide by zero; their values are dropped.
struct RegionCode {
  Feature feature;
  int index;
};
constexpr RegionCode kRegions[7] = {{Feature::Vertex, 0}, {Feature::Vertex, 1}, {Feature::Edge, 0},
                                    {Feature::Vertex, 2}, {Feature::Edge, 2},   {Feature::Edge, 1},
                                    {Feature::Face, 0}};

void closest_on_triangles(const Vec3T<Lanes>& p, const Vec3T<Lanes>& a, const Vec3T<Lanes>& b, const Vec3T<Lanes>& c,
                          Vec3T<Lanes>& point, Lanes& code) {
  const Vec3T<Lanes> ab = b - a, ac = c - a, ap = p - a;
  const Lanes d1 = dot(ab, ap), d2 = dot(ac, ap);
  const Vec3T<Lanes> bp = p - b;
  const Lanes d3 = dot(ab, bp), d4 = dot(ac, bp);
  const Lanes vc = d1 * d4 - d3 * d2;
  const Vec3T<Lanes> cp = p - c;
  const Lanes d5 = dot(ab, cp), d6 = dot(ac, cp);
  const Lanes vb = d5 * d2 - d1 * d6;
  const Lanes va = d3 * d6 - d5 * d4;
  const Lanes denom = 1 / (va + vb + vc);
  point = a + ab * (vb * denom) + ac * (vc * denom);
  code = 6;
  auto take = [&](const LaneMask& m, const Vec3T<Lanes>& q, double k) {
    point = select(m, q, point);
    code = select(m, Lanes(k), code);
  };
  take(va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0, b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))), 5);
  take(vb <= 0 && d2 >= 0 && d6 <= 0, a + ac * (d2 / (d2 - d6)), 4);
  take(d6 >= 0 && d5 <= d6, c, 3);
  take(vc <= 0 && d1 >= 0 && d3 <= 0, a + ab * (d1 / (d1 - d3)), 2);
  take(d3 >= 0 && d4 <= d3, b, 1);
  take(d1 <= 0 && d2 <= 0, a, 0);
}

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

}  // namespace

void MeshSurface::prepare() {
  const auto& v = mesh_.vertices;
  const auto& t = mesh_.triangles;
  normal_.resize(t.size());
  area_.resize(t.size());
  centre_.resize(t.size());
  reach_.resize(t.size());
  corners_.resize(t.size());
  plane_margin_.resize(t.size());
  Vec3 box_lo = v.empty() ? Vec3{} : v[0], box_hi = box_lo;
  for (const Vec3& x : v)
    for (int d = 0; d < 3; ++d) box_lo[d] = std::min(box_lo[d], x[d]), box_hi[d] = std::max(box_hi[d], x[d]);
  const double diagonal = norm(box_hi - box_lo);
  for (std::size_t k = 0; k < t.size(); ++k) {
    corners_[k] = {v[t[k][0]], v[t[k][1]], v[t[k][2]]};
    const Vec3 n = cross(v[t[k][1]] - v[t[k][0]], v[t[k][2]] - v[t[k][0]]);
    area_[k] = 0.5 * norm(n);
    normal_[k] = normalized(n);
    // The plane test's margin: 1 nm plus 1 nm per metre of the mesh's
    // diagonal (coordinates in metres, as everywhere). Its normal's
    // direction is good to about 1e-16 |e1| |e2| / |e1 x e2| radians, which
    // over the mesh's diagonal stays far below that when the edges meet at
    // more than 1e-4 radians; a thinner sliver gets no plane test.
    const double e1 = norm(v[t[k][1]] - v[t[k][0]]), e2 = norm(v[t[k][2]] - v[t[k][0]]);
    plane_margin_[k] = norm(n) > 1e-4 * e1 * e2 ? 1e-9 * (1 + diagonal) : std::numeric_limits<double>::infinity();
    centre_[k] = (v[t[k][0]] + v[t[k][1]] + v[t[k][2]]) / 3.0;
    reach_[k] = std::max({norm(v[t[k][0]] - centre_[k]), norm(v[t[k][1]] - centre_[k]), norm(v[t[k][2]] - centre_[k])});
  }
  // Edge adjacency.
  std::map<std::uint64_t, std::vector<std::pair<std::int32_t, int>>> edges;
  for (std::size_t k = 0; k < t.size(); ++k)
    for (int e = 0; e < 3; ++e) edges[edge_key(t[k][e], t[k][(e + 1) % 3])].push_back({std::int32_t(k), e});
  neighbour_.assign(t.size(), {-1, -1, -1});
  for (const auto& [key, list] : edges)
    if (list.size() == 2) {
      neighbour_[list[0].first][list[0].second] = list[1].first;
      neighbour_[list[1].first][list[1].second] = list[0].first;
    }
  // Triangles around each vertex.
  vertex_start_.assign(v.size() + 1, 0);
  for (const auto& tri : t)
    for (int c = 0; c < 3; ++c) ++vertex_start_[tri[c] + 1];
  for (std::size_t i = 1; i < vertex_start_.size(); ++i) vertex_start_[i] += vertex_start_[i - 1];
  vertex_tris_.assign(vertex_start_.back(), 0);
  {
    std::vector<std::int32_t> fill(vertex_start_.begin(), vertex_start_.end() - 1);
    for (std::size_t k = 0; k < t.size(); ++k)
      for (int c = 0; c < 3; ++c) vertex_tris_[fill[t[k][c]]++] = static_cast<std::int32_t>(k);
  }
  // Bins: cells about twice the mean shortest edge, at most ~4 cells per triangle.
  lo_ = hi_ = v.empty() ? Vec3{} : v[0];
  for (const Vec3& p : v)
    for (int d = 0; d < 3; ++d) {
      lo_[d] = std::min(lo_[d], p[d]);
      hi_[d] = std::max(hi_[d], p[d]);
    }
  // Twice the mean shortest edge: a drum's or silo's shell is long thin
  // triangles, and bins twice their mean edge were a few centimetres wide, each
  // listing dozens of triangles for every query to look at and none far from
  // the shell (the clearance below then saw nothing to skip).
  double edge_sum = 0;
  for (const auto& tri : t)
    edge_sum += std::min({norm(v[tri[1]] - v[tri[0]]), norm(v[tri[2]] - v[tri[1]]), norm(v[tri[0]] - v[tri[2]])});
  cell_ = t.empty() ? 1.0 : std::max(2 * edge_sum / double(t.size()), 1e-9);
  const double extent = std::max({hi_.x - lo_.x, hi_.y - lo_.y, hi_.z - lo_.z, 1e-9});
  cell_ = std::max(cell_, extent / 256);
  auto dims = [&] {
    nx_ = std::max(1, int((hi_.x - lo_.x) / cell_) + 1);
    ny_ = std::max(1, int((hi_.y - lo_.y) / cell_) + 1);
    nz_ = std::max(1, int((hi_.z - lo_.z) / cell_) + 1);
  };
  dims();
  while (double(nx_) * ny_ * nz_ > 4.0 * double(t.size()) + 64) {
    cell_ *= 1.3;
    dims();
  }
  auto cell_range = [&](double a, double b, double origin, int n, int& i0, int& i1) {
    i0 = std::clamp(int(std::floor((a - origin) / cell_)), 0, n - 1);
    i1 = std::clamp(int(std::floor((b - origin) / cell_)), 0, n - 1);
  };
  std::vector<std::vector<std::int32_t>> bins(std::size_t(nx_) * ny_ * nz_);
  first_bin_.resize(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    Vec3 a = v[t[k][0]], b = a;
    for (int c = 1; c < 3; ++c)
      for (int d = 0; d < 3; ++d) {
        a[d] = std::min(a[d], v[t[k][c]][d]);
        b[d] = std::max(b[d], v[t[k][c]][d]);
      }
    int x0, x1, y0, y1, z0, z1;
    cell_range(a.x, b.x, lo_.x, nx_, x0, x1);
    cell_range(a.y, b.y, lo_.y, ny_, y0, y1);
    cell_range(a.z, b.z, lo_.z, nz_, z0, z1);
    first_bin_[k] = {x0, y0, z0};
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) bins[(std::size_t(z) * ny_ + y) * nx_ + x].push_back(std::int32_t(k));
  }
  bin_start_.assign(bins.size() + 1, 0);
  for (std::size_t c = 0; c < bins.size(); ++c) bin_start_[c + 1] = bin_start_[c] + std::int32_t(bins[c].size());
  bin_tris_.clear();
  for (const auto& b : bins) bin_tris_.insert(bin_tris_.end(), b.begin(), b.end());
  prepare_clearance();
}

// Each bin's clearance: a lower bound on the distance from any point of the
// bin to the surface. Every triangle lies within the bins that list it, so a
// bin k bins away (in the largest of the three directions) from the nearest
// listed bin has k - 1 whole bins between: at least (k - 1) cells. The bin
// distances by a breadth-first pass from the listed bins over the 26
// neighbours, which is the distance in that norm. A query whose radius is
// below its bin's clearance has no triangle to test: the inside of a meshed
// drum, silo or cylinder, most of the particles of a list build.
void MeshSurface::prepare_clearance() {
  const std::size_t bins = bin_start_.size() - 1;
  std::vector<std::int32_t> steps(bins, -1), queue;
  queue.reserve(bins);
  for (std::size_t c = 0; c < bins; ++c)
    if (bin_start_[c + 1] > bin_start_[c]) {
      steps[c] = 0;
      queue.push_back(static_cast<std::int32_t>(c));
    }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::size_t c = static_cast<std::size_t>(queue[head]);
    const int x = static_cast<int>(c % std::size_t(nx_)),
              y = static_cast<int>((c / std::size_t(nx_)) % std::size_t(ny_)),
              z = static_cast<int>(c / (std::size_t(nx_) * std::size_t(ny_)));
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = x + dx, jy = y + dy, jz = z + dz;
          if (jx < 0 || jy < 0 || jz < 0 || jx >= nx_ || jy >= ny_ || jz >= nz_) continue;
          const std::size_t j = (std::size_t(jz) * ny_ + jy) * nx_ + jx;
          if (steps[j] >= 0) continue;
          steps[j] = steps[c] + 1;
          queue.push_back(static_cast<std::int32_t>(j));
        }
  }
  // No listed bin at all (no triangles): nothing is near.
  clearance_.assign(bins, 0.0);
  for (std::size_t c = 0; c < bins; ++c)
    clearance_[c] = steps[c] < 0 ? std::numeric_limits<double>::infinity()
                                 // less a hair for the rounding of the bin a point falls in
                                 : std::max(0, steps[c] - 1) * cell_ * (1 - 1e-9);
}

// The queries' tests, one source for every way of asking them (the bins
// below, and the triangle-driven list build of mesh_candidates.hpp), so that
// each gives the same answers to the bit.
bool MeshSurface::may_reach(const Vec3& x, double r) const {
  for (int d = 0; d < 3; ++d)
    if (x[d] + r < lo_[d] || x[d] - r > hi_[d]) return false;
  if (clearance_.empty()) return true;
  // A point outside the bins is at least as far from the surface as its
  // nearest point inside them, which lies in the bin the clamped indices give.
  auto idx = [&](double a, double origin, int n) {
    return std::clamp(int(std::floor((a - origin) / cell_)), 0, n - 1);
  };
  return clearance_[(std::size_t(idx(x.z, lo_.z, nz_)) * ny_ + idx(x.y, lo_.y, ny_)) * nx_ + idx(x.x, lo_.x, nx_)] <= r;
}

bool MeshSurface::within(std::int32_t t, const Vec3& x, double r) const {
  const auto& v = mesh_.vertices;
  const auto& tri = mesh_.triangles[static_cast<std::size_t>(t)];
  return norm2(x - closest_on_triangle(x, v[tri[0]], v[tri[1]], v[tri[2]]).point) < r * r;
}

void MeshSurface::within_each(std::int32_t t, const Vec3* x, const double* r, const std::int32_t* items, std::size_t n,
                              std::uint8_t* out) const {
  const auto& corner = corners_[static_cast<std::size_t>(t)];
  const Vec3T<Lanes> a{Lanes(corner[0].x), Lanes(corner[0].y), Lanes(corner[0].z)};
  const Vec3T<Lanes> b{Lanes(corner[1].x), Lanes(corner[1].y), Lanes(corner[1].z)};
  const Vec3T<Lanes> c{Lanes(corner[2].x), Lanes(corner[2].y), Lanes(corner[2].z)};
  for (std::size_t g = 0; g < n; g += kLanes) {
    const std::size_t valid = std::min(kLanes, n - g);
    auto item = [&](std::size_t l) { return static_cast<std::size_t>(items[g + std::min(l, valid - 1)]); };
    const Vec3T<Lanes> at = gather_lanes([&](std::size_t l) { return &x[item(l)]; });
    const Lanes reach([&](auto l) { return r[item(l)]; });
    Vec3T<Lanes> closest;
    Lanes region;
    closest_on_triangles(at, a, b, c, closest, region);
    const LaneMask in = norm2(at - closest) < reach * reach;
    for (std::size_t l = 0; l < valid; ++l) out[g + l] = in[l];
  }
}

template <class F>
void MeshSurface::for_triangles_near(const Vec3& x, double r, F&& f) const {
  if (!may_reach(x, r)) return;
  auto idx = [&](double a, double origin, int n) {
    return std::clamp(int(std::floor((a - origin) / cell_)), 0, n - 1);
  };
  const int x0 = idx(x.x - r, lo_.x, nx_), x1 = idx(x.x + r, lo_.x, nx_);
  const int y0 = idx(x.y - r, lo_.y, ny_), y1 = idx(x.y + r, lo_.y, ny_);
  const int z0 = idx(x.z - r, lo_.z, nz_), z1 = idx(x.z + r, lo_.z, nz_);
  // Triangles whose bounding sphere the sphere cannot reach are skipped before
  // the closest-point test; a triangle met in several bins is visited once.
  // A triangle listed in several of the bins is taken in one only: the first
  // of its bins that the query's range holds (its lowest bin, clamped up to the
  // range), which is in both boxes of bins. No duplicates to sort out then; the
  // few triangles left are put in ascending order by insertion (a library sort
  // of the duplicates was 2 % of the silo benchmark).
  thread_local std::vector<std::int32_t> seen;
  seen.clear();
  for (int z = z0; z <= z1; ++z)
    for (int y = y0; y <= y1; ++y)
      for (int xx = x0; xx <= x1; ++xx) {
        const std::size_t c = (std::size_t(z) * ny_ + y) * nx_ + xx;
        for (std::int32_t k = bin_start_[c]; k < bin_start_[c + 1]; ++k) {
          const std::int32_t t = bin_tris_[k];
          const auto& first = first_bin_[static_cast<std::size_t>(t)];
          if (std::max(first[0], x0) != xx || std::max(first[1], y0) != y || std::max(first[2], z0) != z) continue;
          if (bound_reaches(t, x, r)) seen.push_back(t);
        }
      }
  for (std::size_t a = 1; a < seen.size(); ++a) {
    const std::int32_t t = seen[a];
    std::size_t b = a;
    for (; b > 0 && seen[b - 1] > t; --b) seen[b] = seen[b - 1];
    seen[b] = t;
  }
  for (std::int32_t t : seen) f(t);
}

bool MeshSurface::near(const Vec3& x, double r) const {
  bool hit = false;
  const auto& v = mesh_.vertices;
  for_triangles_near(x, r, [&](std::int32_t t) {
    if (hit) return;
    const auto& tri = mesh_.triangles[t];
    const Closest c = closest_on_triangle(x, v[tri[0]], v[tri[1]], v[tri[2]]);
    hit = norm2(x - c.point) < r * r;
  });
  return hit;
}

std::size_t MeshSurface::near_triangles(const Vec3& x, double r, std::vector<std::int32_t>& out) const {
  const std::size_t before = out.size();
  for_triangles_near(x, r, [&](std::int32_t t) {
    if (within(t, x, r)) out.push_back(t);
  });
  return out.size() - before;
}

struct MeshSurface::Candidate {
  Closest c;
  std::int32_t tri;
  double dist2;
};

int MeshSurface::contacts(const Vec3& x, double r, MeshContact* out, int max_out) const {
  thread_local std::vector<Candidate> cand;
  cand.clear();
  const auto& v = mesh_.vertices;
  for_triangles_near(x, r, [&](std::int32_t t) {
    const auto& tri = mesh_.triangles[t];
    const Closest c = closest_on_triangle(x, v[tri[0]], v[tri[1]], v[tri[2]]);
    const double d2 = norm2(x - c.point);
    if (d2 < r * r && d2 > 0) cand.push_back({c, t, d2});
  });
  return resolve(x, r, cand, out, max_out);
}

int MeshSurface::contacts_among(const Vec3& x, double r, const std::int32_t* tris, std::size_t count, MeshContact* out,
                                int max_out) const {
  thread_local std::vector<Candidate> cand;
  cand.clear();
  const auto& v = mesh_.vertices;
  for (std::size_t k = 0; k < count; ++k) {
    const std::int32_t t = tris[k];
    const auto& tri = mesh_.triangles[t];
    const Closest c = closest_on_triangle(x, v[tri[0]], v[tri[1]], v[tri[2]]);
    const double d2 = norm2(x - c.point);
    if (d2 < r * r && d2 > 0) cand.push_back({c, t, d2});
  }
  return resolve(x, r, cand, out, max_out);
}

void MeshSurface::contacts_among_block(const Vec3* x, const double* r, std::size_t spheres, const std::int32_t* tris,
                                       const std::int32_t* start, MeshContact* out, int max_out, int* count) const {
  const std::size_t pairs = static_cast<std::size_t>(start[spheres] - start[0]);
  const std::size_t padded = (pairs + kLanes - 1) / kLanes * kLanes;
  thread_local std::vector<std::int32_t> sphere_of, tri_of;
  thread_local std::vector<Vec3> point;
  thread_local std::vector<double> code;
  sphere_of.resize(padded);
  tri_of.resize(padded);
  point.resize(padded);
  code.resize(padded);
  for (std::size_t s = 0, k = 0; s < spheres; ++s)
    for (std::int32_t q = start[s]; q < start[s + 1]; ++q, ++k) {
      sphere_of[k] = static_cast<std::int32_t>(s);
      tri_of[k] = tris[q];
    }
  for (std::size_t k = pairs; k < padded; ++k) {  // the last group padded with copies of its last pair
    sphere_of[k] = sphere_of[pairs - 1];
    tri_of[k] = tri_of[pairs - 1];
  }
  for (std::size_t g = 0; g < padded; g += kLanes) {
    auto corner = [&](int v) {
      return gather_lanes([&](std::size_t l) { return &corners_[static_cast<std::size_t>(tri_of[g + l])][v]; });
    };
    const Vec3T<Lanes> at = gather_lanes([&](std::size_t l) { return &x[sphere_of[g + l]]; });
    Vec3T<Lanes> closest;
    Lanes region;
    closest_on_triangles(at, corner(0), corner(1), corner(2), closest, region);
    scatter_lanes(
        closest, [&](std::size_t l) { return &point[g + l]; }, kLanes);
    region.copy_to(&code[g], stdx::element_aligned);
  }
  thread_local std::vector<Candidate> cand;
  for (std::size_t s = 0, k = 0; s < spheres; ++s) {
    cand.clear();
    const double rs = r[s];
    for (std::int32_t q = start[s]; q < start[s + 1]; ++q, ++k) {
      const double d2 = norm2(x[s] - point[k]);
      const RegionCode rc = kRegions[static_cast<int>(code[k])];
      if (d2 < rs * rs && d2 > 0) cand.push_back({{point[k], rc.feature, rc.index}, tri_of[k], d2});
    }
    count[s] = resolve(x[s], rs, cand, out + s * static_cast<std::size_t>(max_out), max_out);
  }
}

// Resolution by features (see the header): faces first, then edges no face
// shadows, then vertices no face or edge shadows.
int MeshSurface::resolve(const Vec3& x, double r, const std::vector<Candidate>& cand, MeshContact* out,
                         int max_out) const {
  if (cand.empty()) return 0;
  auto has_face = [&](std::int32_t t) {
    for (const auto& q : cand)
      if (q.tri == t && q.c.feature == Feature::Face) return true;
    return false;
  };
  int n = 0;
  thread_local std::vector<std::uint64_t> used;  // edges and vertices already counted
  used.clear();
  // Two features can yield the same point (a vertex reached as the end of an
  // edge); count such a point once.
  auto emit = [&](const Candidate& q) {
    if (n >= max_out) return;
    for (int k = 0; k < n; ++k)
      if (norm2(out[k].point - q.c.point) <= 1e-24 * r * r) return;
    const double dist = std::sqrt(q.dist2);
    out[n++] = {(x - q.c.point) / dist, r - dist, q.c.point, q.tri};
  };
  for (const auto& q : cand)
    if (q.c.feature == Feature::Face) emit(q);
  for (const auto& q : cand) {
    if (q.c.feature != Feature::Edge) continue;
    const auto& tri = mesh_.triangles[q.tri];
    const std::int32_t other = neighbour_[q.tri][q.c.index];
    if (has_face(q.tri) || (other >= 0 && has_face(other))) continue;
    const std::uint64_t key = edge_key(tri[q.c.index], tri[(q.c.index + 1) % 3]);
    if (std::find(used.begin(), used.end(), key) != used.end()) continue;
    used.push_back(key);
    emit(q);
  }
  for (const auto& q : cand) {
    if (q.c.feature != Feature::Vertex) continue;
    const std::int32_t vert = mesh_.triangles[q.tri][q.c.index];
    bool shadowed = false;
    for (std::int32_t k = vertex_start_[vert]; k < vertex_start_[vert + 1] && !shadowed; ++k) {
      const std::int32_t t = vertex_tris_[k];
      for (const auto& o : cand)
        if (o.tri == t && (o.c.feature == Feature::Face || o.c.feature == Feature::Edge)) shadowed = true;
    }
    const std::uint64_t key = (std::uint64_t(1) << 63) | std::uint32_t(vert);
    if (shadowed || std::find(used.begin(), used.end(), key) != used.end()) continue;
    used.push_back(key);
    emit(q);
  }
  return n;
}

}  // namespace demix
