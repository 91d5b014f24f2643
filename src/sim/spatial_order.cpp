#include "sim/spatial_order.hpp"

#include <algorithm>
#include <cmath>

namespace demix {

std::vector<std::int64_t> SpatialOrder::order(const Particles& p) {
  const std::size_t n = p.size();
  if (n < 2) return {};
  Vec3 lo = p.x[0], hi = p.x[0];
  double rmin = p.radius[0];
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], p.x[i][d]);
      hi[d] = std::max(hi[d], p.x[i][d]);
    }
    rmin = std::min(rmin, p.radius[i]);
  }
  // A position that is not finite (a run about to stop on its guards) has no
  // cell: the order stays.
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(lo[d]) || !std::isfinite(hi[d])) return {};
  // Cells of about two smallest diameters, at most ~n cells, ordered z, y, x.
  double cell = 4 * rmin;
  auto cells = [&](double c) {
    return (std::floor((hi.x - lo.x) / c) + 1) * (std::floor((hi.y - lo.y) / c) + 1) *
           (std::floor((hi.z - lo.z) / c) + 1);
  };
  while (cells(cell) > double(n)) cell *= 1.26;
  const auto nx = static_cast<std::int64_t>((hi.x - lo.x) / cell) + 1;
  const auto ny = static_cast<std::int64_t>((hi.y - lo.y) / cell) + 1;
  const auto nz = static_cast<std::int64_t>((hi.z - lo.z) / cell) + 1;
  // By cell, then by slot within a cell: a counting sort, stable, so the
  // order of sorting (cell, slot) pairs in O(n) where std::sort took
  // n log n (1.7 ms of each renumbering of the pour benchmark's 16,000
  // spheres went to it and the permutation).
  std::vector<std::int64_t> cell_of(n);
  std::vector<std::int64_t> start(static_cast<std::size_t>(nx * ny * nz) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ix = std::min(nx - 1, static_cast<std::int64_t>((p.x[i].x - lo.x) / cell));
    const auto iy = std::min(ny - 1, static_cast<std::int64_t>((p.x[i].y - lo.y) / cell));
    const auto iz = std::min(nz - 1, static_cast<std::int64_t>((p.x[i].z - lo.z) / cell));
    cell_of[i] = (iz * ny + iy) * nx + ix;
    ++start[static_cast<std::size_t>(cell_of[i]) + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<std::int64_t> order(n);
  for (std::size_t i = 0; i < n; ++i)
    order[static_cast<std::size_t>(start[static_cast<std::size_t>(cell_of[i])]++)] = static_cast<std::int64_t>(i);
  bool changed = false;
  for (std::size_t k = 0; k < n && !changed; ++k) changed = order[k] != static_cast<std::int64_t>(k);
  if (!changed) return {};
  return order;
}

}  // namespace demix
