// A mesh wall's candidate list from its triangles (mesh_candidates.hpp).
#include "sim/mesh_candidates.hpp"

#include <algorithm>
#include <cmath>

#include "core/parallel.hpp"

namespace demix {
namespace {

struct Bounds {
  Vec3 lo, hi;
  bool contains(const Vec3& x) const {
    return x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
  }
  void grow(double by) {
    for (int d = 0; d < 3; ++d) {
      lo[d] -= by;
      hi[d] += by;
    }
  }
};

Bounds bounds_of(const Vec3& a) { return {a, a}; }

void extend(Bounds& b, const Vec3& x) {
  for (int d = 0; d < 3; ++d) {
    b.lo[d] = std::min(b.lo[d], x[d]);
    b.hi[d] = std::max(b.hi[d], x[d]);
  }
}

// Rounding of the mappings between the frames, far below a nanometre in a
// device of metres: added to every box that must hold what a test in the
// mesh frame accepts.
double slack(const MeshSurface& mesh) { return 1e-9 * (1.0 + norm(mesh.hi() - mesh.lo())); }

}  // namespace

void MeshCandidates::find(const Wall& wall, const Particles& p, double margin, int threads,
                          std::vector<std::int32_t>& list, std::vector<std::int32_t>& counts,
                          std::vector<std::int32_t>& tris) {
  list.clear();
  counts.clear();
  tris.clear();
  const MeshSurface& mesh = *wall.mesh;
  const std::size_t n = p.size(), triangles = mesh.triangle_count();
  if (n == 0 || triangles == 0) return;
  const double largest = *std::max_element(p.radius.begin(), p.radius.end()) + margin;
  const double eps = slack(mesh);

  // The mesh's box in the world frame (its frame's box's corners mapped),
  // grown by the largest reach: a particle outside it reaches no triangle.
  const Vec3 a = mesh.lo(), b = mesh.hi();
  Bounds box = bounds_of(wall.to_world(a));
  for (int k = 1; k < 8; ++k) extend(box, wall.to_world({k & 1 ? b.x : a.x, k & 2 ? b.y : a.y, k & 4 ? b.z : a.z}));
  box.grow(largest + eps);
  // In chunks of particles on the threads, joined in order.
  const std::size_t particle_chunks = chunk_count(threads, n, kThreadedScanFrom, 4);
  if (entries_.size() < particle_chunks) entries_.resize(particle_chunks);
  for_chunks(
      threads, n, particle_chunks,
      [&](std::size_t c, std::size_t from, std::size_t to) {
        std::vector<Entry>& out = entries_[c];
        out.clear();
        for (std::size_t i = from; i < to; ++i) {
          if (p.shaped[i] || !box.contains(p.x[i])) continue;  // superquadrics: the shape path's
          const Vec3 xl = wall.to_local(p.x[i]);
          const double r = p.radius[i] + margin;
          if (mesh.may_reach(xl, r)) out.push_back({static_cast<std::int32_t>(i), xl, r});
        }
      },
      Schedule::Dynamic);
  // The chunks' entries joined in chunk order, the grid's bounds, the cells
  // and the packing on the threads as well: serial, they kept the other
  // thread idle for 3 % of the pour benchmark on two. Each chunk writes its
  // own entries; bounds are minima and maxima, exact in any order; the counts
  // and places are serial, in entry order.
  chunk_first_.assign(particle_chunks + 1, 0);
  for (std::size_t c = 0; c < particle_chunks; ++c) chunk_first_[c + 1] = chunk_first_[c] + entries_[c].size();
  const std::size_t m = chunk_first_[particle_chunks];
  if (m == 0) return;
  slot_.resize(m);
  local_.resize(m);
  reach_.resize(m);
  chunk_bounds_.resize(particle_chunks);
  parallel_for(threads, particle_chunks, [&](std::size_t c) {
    const std::vector<Entry>& in = entries_[c];
    if (in.empty()) return;
    Bounds bounds = bounds_of(p.x[static_cast<std::size_t>(in.front().slot)]);
    for (std::size_t k = 0, e = chunk_first_[c]; k < in.size(); ++k, ++e) {
      slot_[e] = in[k].slot;
      local_[e] = in[k].local;
      reach_[e] = in[k].reach;
      extend(bounds, p.x[static_cast<std::size_t>(in[k].slot)]);
    }
    chunk_bounds_[c] = {bounds.lo, bounds.hi};
  });

  // Their cells, in the world frame: two largest reaches wide, at most about
  // eight per particle.
  Bounds grid = bounds_of(p.x[static_cast<std::size_t>(slot_[0])]);
  for (std::size_t c = 0; c < particle_chunks; ++c)
    if (!entries_[c].empty()) {
      extend(grid, chunk_bounds_[c].first);
      extend(grid, chunk_bounds_[c].second);
    }
  double cell = 2 * largest;
  int nx, ny, nz;
  for (;;) {
    nx = std::max(1, static_cast<int>((grid.hi.x - grid.lo.x) / cell) + 1);
    ny = std::max(1, static_cast<int>((grid.hi.y - grid.lo.y) / cell) + 1);
    nz = std::max(1, static_cast<int>((grid.hi.z - grid.lo.z) / cell) + 1);
    if (double(nx) * ny * nz <= 8.0 * double(m) + 64.0) break;
    cell *= 1.5;
  }
  auto index = [&](double v, double origin, int count) {
    return std::clamp(static_cast<int>(std::floor((v - origin) / cell)), 0, count - 1);
  };
  const std::size_t cells = std::size_t(nx) * ny * nz;
  cell_start_.assign(cells + 1, 0);
  cell_of_.resize(m);
  const std::size_t entry_chunks = chunk_count(threads, m, kThreadedScanFrom, 4);
  for_chunks(threads, m, entry_chunks, [&](std::size_t, std::size_t from, std::size_t to) {
    for (std::size_t e = from; e < to; ++e) {
      const Vec3& x = p.x[static_cast<std::size_t>(slot_[e])];
      cell_of_[e] = static_cast<std::int32_t>(
          (std::size_t(index(x.z, grid.lo.z, nz)) * ny + index(x.y, grid.lo.y, ny)) * nx + index(x.x, grid.lo.x, nx));
    }
  });
  for (std::size_t e = 0; e < m; ++e) ++cell_start_[static_cast<std::size_t>(cell_of_[e]) + 1];
  for (std::size_t c = 1; c <= cells; ++c) cell_start_[c] += cell_start_[c - 1];
  cell_items_.resize(m);
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t e = 0; e < m; ++e)
    cell_items_[static_cast<std::size_t>(cell_fill_[static_cast<std::size_t>(cell_of_[e])]++)] =
        static_cast<std::int32_t>(e);
  // Their mesh-frame centres and reaches in cell order: the triangles' scans
  // read them one after another (through cell_items_ they were a gather, the
  // list build's largest cost in the pour benchmark).
  in_cells_.resize(m);
  for_chunks(threads, m, entry_chunks, [&](std::size_t, std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to; ++k) {
      const auto e = static_cast<std::size_t>(cell_items_[k]);
      in_cells_[k] = {local_[e], reach_[e]};
    }
  });

  // Each triangle against the particles of the cells its world box, grown by
  // the largest reach, meets; in chunks of triangles taken in order.
  const auto& vertices = mesh.mesh().vertices;
  world_vertex_.resize(vertices.size());
  for (std::size_t k = 0; k < vertices.size(); ++k) world_vertex_[k] = wall.to_world(vertices[k]);
  const std::size_t chunks = threads > 1 && triangles >= 64 ? 4 * static_cast<std::size_t>(threads) : 1;
  if (found_.size() < chunks) found_.resize(chunks);
  parallel_for(
      threads, chunks,
      [&](std::size_t c) {
        std::vector<std::int64_t>& found = found_[c];
        found.clear();
        for (std::size_t t = triangles * c / chunks; t < triangles * (c + 1) / chunks; ++t) {
          const auto& tri = mesh.mesh().triangles[t];
          Bounds tb = bounds_of(world_vertex_[static_cast<std::size_t>(tri[0])]);
          extend(tb, world_vertex_[static_cast<std::size_t>(tri[1])]);
          extend(tb, world_vertex_[static_cast<std::size_t>(tri[2])]);
          tb.grow(largest + eps);
          bool apart = false;
          for (int d = 0; d < 3; ++d) apart = apart || tb.hi[d] < grid.lo[d] || tb.lo[d] > grid.hi[d];
          if (apart) continue;
          const int x0 = index(tb.lo.x, grid.lo.x, nx), x1 = index(tb.hi.x, grid.lo.x, nx);
          const int y0 = index(tb.lo.y, grid.lo.y, ny), y1 = index(tb.hi.y, grid.lo.y, ny);
          const int z0 = index(tb.lo.z, grid.lo.z, nz), z1 = index(tb.hi.z, grid.lo.z, nz);
          const auto ti = static_cast<std::int32_t>(t);
          // The particles within the triangle's bounding sphere, then the
          // closest points of all of them on lanes (MeshSurface::within_each).
          thread_local std::vector<std::int32_t> near;
          thread_local std::vector<std::uint8_t> in;
          // Each row of cells (x0 .. x1) is one run of in_cells_; every
          // particle in it is written and kept when it passes, without a
          // branch (about one in ten does on a cone's long thin triangles).
          std::size_t scanned = 0;
          for (int z = z0; z <= z1; ++z)
            for (int y = y0; y <= y1; ++y) {
              const std::size_t row = (std::size_t(z) * ny + y) * nx;
              scanned += static_cast<std::size_t>(cell_start_[row + x1 + 1] - cell_start_[row + x0]);
            }
          near.resize(scanned);
          std::size_t kept = 0;
          for (int z = z0; z <= z1; ++z)
            for (int y = y0; y <= y1; ++y) {
              const std::size_t row = (std::size_t(z) * ny + y) * nx;
              for (std::int32_t k = cell_start_[row + x0]; k < cell_start_[row + x1 + 1]; ++k) {
                const Sphere& sphere = in_cells_[static_cast<std::size_t>(k)];
                // Its bounding sphere, then its plane (for the long thin
                // triangles of a cone the sphere holds many particles far
                // from the plane: 15 times the pairs kept in the pour
                // benchmark); both are implied by within_each's test.
                near[kept] = cell_items_[static_cast<std::size_t>(k)];
                kept += mesh.bound_reaches(ti, sphere.centre, sphere.reach) &
                        mesh.plane_reaches(ti, sphere.centre, sphere.reach);
              }
            }
          near.resize(kept);
          in.resize(near.size());
          mesh.within_each(ti, local_.data(), reach_.data(), near.data(), near.size(), in.data());
          for (std::size_t k = 0; k < near.size(); ++k)
            if (in[k]) found.push_back(static_cast<std::int64_t>(near[k]) << 32 | t);
        }
      },
      Schedule::Dynamic);

  // By particle, a stable counting sort: the chunks come in triangle order,
  // so each particle's triangles come out ascending.
  per_entry_.assign(m + 1, 0);
  for (std::size_t c = 0; c < chunks; ++c)
    for (std::int64_t f : found_[c]) ++per_entry_[static_cast<std::size_t>(f >> 32) + 1];
  for (std::size_t e = 0; e < m; ++e)
    if (per_entry_[e + 1] > 0) {
      list.push_back(slot_[e]);
      counts.push_back(per_entry_[e + 1]);
    }
  for (std::size_t e = 1; e <= m; ++e) per_entry_[e] += per_entry_[e - 1];
  tris.resize(static_cast<std::size_t>(per_entry_[m]));
  for (std::size_t c = 0; c < chunks; ++c)
    for (std::int64_t f : found_[c])
      tris[static_cast<std::size_t>(per_entry_[static_cast<std::size_t>(f >> 32)]++)] =
          static_cast<std::int32_t>(f & 0xffffffff);
}

}  // namespace demix
