#include "walls/mesh_tools.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/error.hpp"

namespace demix {
namespace {

struct CellKey {
  std::int64_t i, j, k;
  bool operator==(const CellKey&) const = default;
};

std::uint64_t mix(std::uint64_t h) {  // splitmix64 finaliser
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebull;
  h ^= h >> 31;
  return h;
}

struct CellHash {
  std::size_t operator()(const CellKey& c) const {
    std::uint64_t h = mix(static_cast<std::uint64_t>(c.i));
    h = mix(h ^ static_cast<std::uint64_t>(c.j));
    h = mix(h ^ static_cast<std::uint64_t>(c.k));
    return static_cast<std::size_t>(h);
  }
};

// Cell index of one coordinate, clamped so that the conversion is defined for
// any finite value (clamping only puts far-away points in a shared cell; the
// distance test still decides).
std::int64_t cell_of(double x, double inv_cell) {
  constexpr double lim = 4.0e18;
  const double c = std::floor(x * inv_cell);
  return static_cast<std::int64_t>(std::clamp(c, -lim, lim));
}

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void check_count(std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw RunError("mesh has more vertices than a 32-bit index can address");
}

using EdgeKey = std::uint64_t;
EdgeKey edge_key(std::int32_t a, std::int32_t b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b));
  const auto hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

// Use count of every undirected edge (self-edges skipped).
std::unordered_map<EdgeKey, int> edge_uses(const TriangleMesh& mesh) {
  std::unordered_map<EdgeKey, int> uses;
  uses.reserve(mesh.triangles.size() * 2);
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      const std::int32_t a = t[e], b = t[(e + 1) % 3];
      if (a != b) ++uses[edge_key(a, b)];
    }
  return uses;
}

}  // namespace

std::vector<std::int32_t> weld_vertex_map(const std::vector<Vec3>& vertices, double tolerance,
                                          std::vector<Vec3>& merged) {
  check_count(vertices.size());
  merged.clear();
  std::vector<std::int32_t> map(vertices.size());
  if (!(tolerance > 0)) {
    // Exact positions only. Adding +0.0 turns -0.0 into +0.0 so both match.
    std::unordered_map<CellKey, std::int32_t, CellHash> seen;
    seen.reserve(vertices.size());
    for (std::size_t n = 0; n < vertices.size(); ++n) {
      const Vec3& v = vertices[n];
      if (!finite(v)) {
        map[n] = static_cast<std::int32_t>(merged.size());
        merged.push_back(v);
        continue;
      }
      const CellKey key{std::bit_cast<std::int64_t>(v.x + 0.0), std::bit_cast<std::int64_t>(v.y + 0.0),
                        std::bit_cast<std::int64_t>(v.z + 0.0)};
      auto [it, fresh] = seen.try_emplace(key, static_cast<std::int32_t>(merged.size()));
      if (fresh) merged.push_back(v);
      map[n] = it->second;
    }
    return map;
  }

  // Hash grid with cells of edge `tolerance`: a vertex within the tolerance of
  // another lies in the same or one of the 26 neighbouring cells.
  const double inv_cell = 1.0 / tolerance;
  const double tol2 = tolerance * tolerance;
  std::unordered_map<CellKey, std::vector<std::int32_t>, CellHash> grid;
  grid.reserve(vertices.size());
  for (std::size_t n = 0; n < vertices.size(); ++n) {
    const Vec3& v = vertices[n];
    if (!finite(v)) {
      map[n] = static_cast<std::int32_t>(merged.size());
      merged.push_back(v);
      continue;
    }
    const CellKey c{cell_of(v.x, inv_cell), cell_of(v.y, inv_cell), cell_of(v.z, inv_cell)};
    std::int32_t best = -1;
    for (std::int64_t di = -1; di <= 1; ++di)
      for (std::int64_t dj = -1; dj <= 1; ++dj)
        for (std::int64_t dk = -1; dk <= 1; ++dk) {
          const auto it = grid.find({c.i + di, c.j + dj, c.k + dk});
          if (it == grid.end()) continue;
          for (const std::int32_t m : it->second) {
            if (best >= 0 && m >= best) break;  // cell lists are in ascending order
            if (norm2(merged[m] - v) <= tol2) best = m;
          }
        }
    if (best < 0) {
      best = static_cast<std::int32_t>(merged.size());
      merged.push_back(v);
      grid[c].push_back(best);
    }
    map[n] = best;
  }
  return map;
}

double mesh_area(const TriangleMesh& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices.at(t[0]);
    area += 0.5 * norm(cross(mesh.vertices.at(t[1]) - a, mesh.vertices.at(t[2]) - a));
  }
  return area;
}

bool is_closed(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  for (const auto& t : mesh.triangles)
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) return false;  // a collapsed triangle
  for (const auto& [key, n] : edge_uses(mesh))
    if (n != 2) return false;
  return true;
}

std::vector<std::array<std::int32_t, 2>> boundary_edges(const TriangleMesh& mesh) {
  const auto uses = edge_uses(mesh);
  std::vector<std::array<std::int32_t, 2>> rim;
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      const std::int32_t a = t[e], b = t[(e + 1) % 3];
      if (a != b && uses.at(edge_key(a, b)) == 1) rim.push_back({a, b});
    }
  return rim;
}

}  // namespace demix
