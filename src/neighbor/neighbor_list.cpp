#include "neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.hpp"

namespace demix {
namespace {

std::uint64_t pair_key(std::uint32_t i, std::uint32_t j) { return (std::uint64_t(i) << 32) | j; }


// Sort pair keys (row << 32 | col), found in several lists, into `out`, and
// each row's first index into `start` (rows + 1 entries): a counting sort by
// row, O(pairs), then each short row by column with insertion sort. A full
// std::sort of all keys cost more than the rest of a rebuild together.
// With several threads each takes a run of lists of about equal numbers of
// keys and counts their rows in its own histogram; the rows' places then
// follow thread after thread within each row, each thread writes its keys
// there, and the rows are sorted in blocks. Each key is read twice in all,
// where a split by rows had every thread read every list (on the pour
// benchmark that sort took as long on two threads as on one). The rows
// come out sorted, so any split gives the same result.
void sort_by_row(const std::vector<std::vector<std::uint64_t>>& found, std::size_t rows, int threads,
                 std::vector<std::uint64_t>& out, std::vector<std::int32_t>& start,
                 std::vector<std::vector<std::int32_t>>& counts) {
  start.assign(rows + 1, 0);
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  out.resize(total);
  const std::size_t groups = threads > 1 && total > 20000 ? static_cast<std::size_t>(threads) : 1;
  auto sort_rows = [&](std::size_t r0, std::size_t r1) {
    for (std::size_t r = r0; r < r1; ++r)
      for (std::int32_t a = start[r] + 1; a < start[r + 1]; ++a) {
        const std::uint64_t key = out[a];
        std::int32_t c = a;
        for (; c > start[r] && out[c - 1] > key; --c) out[c] = out[c - 1];
        out[c] = key;
      }
  };
  if (groups == 1) {
    for (const auto& f : found)
      for (std::uint64_t k : f) ++start[(k >> 32) + 1];
    for (std::size_t r = 1; r <= rows; ++r) start[r] += start[r - 1];
    std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
    for (const auto& f : found)
      for (std::uint64_t k : f) out[fill[k >> 32]++] = k;
    sort_rows(0, rows);
    return;
  }
  // Lists first[g] .. first[g + 1] - 1 are group g's.
  std::vector<std::size_t> first(groups + 1, found.size());
  first[0] = 0;
  {
    std::size_t seen = 0, g = 1;
    for (std::size_t l = 0; l < found.size() && g < groups; ++l) {
      seen += found[l].size();
      while (g < groups && seen * groups >= total * g) first[g++] = l + 1;
    }
  }
  if (counts.size() < groups) counts.resize(groups);
  parallel_for(threads, groups, [&](std::size_t g) {
    std::vector<std::int32_t>& count = counts[g];
    count.assign(rows, 0);
    for (std::size_t l = first[g]; l < first[g + 1]; ++l)
      for (std::uint64_t k : found[l]) ++count[k >> 32];
  });
  // Each group's first place in each row, in the counts' place.
  std::int32_t at = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    start[r] = at;
    for (std::size_t g = 0; g < groups; ++g) {
      const std::int32_t c = counts[g][r];
      counts[g][r] = at;
      at += c;
    }
  }
  start[rows] = at;
  parallel_for(threads, groups, [&](std::size_t g) {
    std::vector<std::int32_t>& fill = counts[g];
    for (std::size_t l = first[g]; l < first[g + 1]; ++l)
      for (std::uint64_t k : found[l]) out[fill[k >> 32]++] = k;
  });
  parallel_for(threads, groups, [&](std::size_t g) { sort_rows(rows * g / groups, rows * (g + 1) / groups); });
}

}  // namespace

bool NeighborList::needs_rebuild(const Particles& p, int threads) const {
  if (!covers(p)) return true;
  // In chunks, so that several threads can share the scan; the answer is an
  // OR and does not depend on the split.
  constexpr std::size_t kChunk = 4096;
  const std::size_t chunks = (p.size() + kChunk - 1) / kChunk;
  std::vector<char>& moved = moved_;  // kept between steps: no allocation per step
  moved.assign(chunks, 0);
  parallel_for(threads, chunks, [&](std::size_t c) {
    const std::size_t end = std::min(p.size(), (c + 1) * kChunk);
    char any = 0;
    for (std::size_t i = c * kChunk; i < end; ++i) any |= moved_too_far(i, p.x[i]);
    moved[c] = any;
  });
  return std::find(moved.begin(), moved.end(), 1) != moved.end();
}

std::vector<NeighborList::Carried> NeighborList::extract(const std::vector<std::int64_t>& map) const {
  std::vector<Carried> out;
  for (std::size_t i = 0; i + 1 < row_start_.size(); ++i)
    for (std::int32_t k = row_start_[i]; k < row_start_[i + 1]; ++k) {
      ContactHistory h = history(k);
      if (h.tangential == Vec3{} && h.rolling == Vec3{}) continue;
      std::int64_t a = map[i], b = map[static_cast<std::size_t>(col_[k])];
      if (a < 0 || b < 0) continue;
      if (a > b) {
        // The renumbering exchanged the pair's members. The history is i's
        // state relative to j (the tangential spring, the rolling torque on
        // i), so it changes sign with them.
        std::swap(a, b);
        h = {-h.tangential, -h.rolling};
      }
      out.push_back({pair_key(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b)), h});
    }
  std::sort(out.begin(), out.end(), [](const Carried& l, const Carried& r) { return l.key < r.key; });
  return out;
}

void NeighborList::remap(const std::vector<std::int64_t>& old_to_new) {
  if (has_pending_) {
    // A second renumbering before the next build (a removal, then a reorder
    // in the same step): the rows are still under the numbers of before the
    // first, the pending histories under the first's; they follow this one.
    std::vector<Carried> kept;
    kept.reserve(pending_.size());
    for (Carried q : pending_) {
      std::int64_t a = old_to_new[static_cast<std::size_t>(q.key >> 32)];
      std::int64_t b = old_to_new[static_cast<std::size_t>(q.key & 0xffffffffu)];
      if (a < 0 || b < 0) continue;
      if (a > b) {  // as in extract: the history is the first member's
        std::swap(a, b);
        q.h = {-q.h.tangential, -q.h.rolling};
      }
      q.key = pair_key(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b));
      kept.push_back(q);
    }
    std::sort(kept.begin(), kept.end(), [](const Carried& l, const Carried& r) { return l.key < r.key; });
    pending_ = std::move(kept);
  } else {
    pending_ = extract(old_to_new);
  }
  has_pending_ = true;
  valid_ = false;
}

void NeighborList::build(const Particles& p, int threads) {
  // Histories carried over: after a renumbering or a removal (remap) those
  // extracted then, under the new numbers; otherwise the last build's rows
  // themselves, kept aside and merged row by row with the new ones (where
  // extracting them first took 1.4 ms of the drum benchmark's 19 ms rebuild).
  const bool from_pending = has_pending_;
  std::vector<Carried> carried;
  if (from_pending) {
    carried = std::move(pending_);
  } else {
    old_row_start_.swap(row_start_);
    old_col_.swap(col_);
    old_tangential_.swap(tangential_);
    old_rolling_.swap(rolling_);
  }
  has_pending_ = false;
  pending_.clear();

  const std::size_t n = p.size();
  row_start_.assign(n + 1, 0);
  col_.clear();
  first_.clear();
  tangential_.clear();
  rolling_.clear();
  touching_.clear();
  x_at_build_ = p.x;
  valid_ = true;
  ++builds_;
  grid_rows_ = 0;
  if (n == 0) return;

  // Size levels: sorted distinct radii grouped greedily by level_ratio_.
  // When the largest radius is within the ratio of the smallest, that is one
  // level, found without sorting every radius (a sort the drum benchmark's
  // rebuilds paid 0.4 ms each for).
  std::vector<double> level_max;  // largest radius per level, ascending
  const auto [rmin, rmax] = std::minmax_element(p.radius.begin(), p.radius.end());
  if (*rmax <= level_ratio_ * *rmin) {
    level_max.push_back(*rmax);
  } else {
    std::vector<double> radii = p.radius;
    std::sort(radii.begin(), radii.end());
    radii.erase(std::unique(radii.begin(), radii.end()), radii.end());
    double level_min = radii.front();
    for (double r : radii) {
      if (r > level_ratio_ * level_min) {
        level_min = r;
        level_max.push_back(r);
      } else if (level_max.empty()) {
        level_max.push_back(r);
      } else {
        level_max.back() = r;
      }
    }
  }
  levels_ = static_cast<int>(level_max.size());
  std::vector<int> level(n, 0);
  if (levels_ > 1)
    for (std::size_t i = 0; i < n; ++i)
      level[i] =
          static_cast<int>(std::lower_bound(level_max.begin(), level_max.end(), p.radius[i]) - level_max.begin());

  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  Vec3 hi = -lo;
  for (const Vec3& x : p.x)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], x[d]);
      hi[d] = std::max(hi[d], x[d]);
    }

  std::vector<CellGrid>& grids = grids_;  // kept for append
  grids.resize(levels_);
  for (int l = 0; l < levels_; ++l) {
    CellGrid& g = grids[l];
    g.rmax = level_max[l];
    g.lo = lo;
    g.cell = 2 * g.rmax + skin_;
    // Cap the number of cells so that a few far-flung particles cannot make the
    // grid huge: at most about 8 cells per particle.
    const double cap = 8.0 * static_cast<double>(n) + 64.0;
    for (;;) {
      g.nx = std::max(1, static_cast<int>((hi.x - lo.x) / g.cell) + 1);
      g.ny = std::max(1, static_cast<int>((hi.y - lo.y) / g.cell) + 1);
      g.nz = std::max(1, static_cast<int>((hi.z - lo.z) / g.cell) + 1);
      if (double(g.nx) * g.ny * g.nz <= cap) break;
      g.cell *= 1.5;
    }
    g.start.assign(std::size_t(g.nx) * g.ny * g.nz + 1, 0);
  }
  std::vector<std::size_t> cell_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    const CellGrid& g = grids[level[i]];
    cell_of[i] = g.index(g.cx(p.x[i].x), g.cy(p.x[i].y), g.cz(p.x[i].z));
    ++grids[level[i]].start[cell_of[i] + 1];
  }
  for (CellGrid& g : grids) {
    for (std::size_t c = 1; c < g.start.size(); ++c) g.start[c] += g.start[c - 1];
    g.items.assign(g.start.back(), 0);
  }
  {
    std::vector<std::vector<std::int32_t>> fill(levels_);
    for (int l = 0; l < levels_; ++l) fill[l].assign(grids[l].start.begin(), grids[l].start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      grids[level[i]].items[fill[level[i]][cell_of[i]]++] = static_cast<std::int32_t>(i);
  }
  grid_rows_ = n;
  // Positions and radii copied in cell order, so that scanning a cell reads
  // contiguous memory.
  struct Packed {
    double x, y, z, r;
  };
  std::vector<std::vector<Packed>> packed(levels_);
  for (int l = 0; l < levels_; ++l) {
    packed[l].resize(grids[l].items.size());
    for (std::size_t k = 0; k < grids[l].items.size(); ++k) {
      const std::size_t i = static_cast<std::size_t>(grids[l].items[k]);
      packed[l][k] = {p.x[i].x, p.x[i].y, p.x[i].z, p.radius[i]};
    }
  }

  // Candidate pairs are found in slabs of cells (z layers of each level's
  // grid, then blocks of large particles), each slab into its own list, the
  // slabs shared by the threads. The lists are then sorted into rows, so the
  // result does not depend on the split or the thread count.
  auto close = [&](const Packed& a, const Packed& b) {
    const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    const double cut = a.r + b.r + skin_;
    return dx * dx + dy * dy + dz * dz < cut * cut;
  };
  auto key = [](std::int32_t i, std::int32_t j) {
    return pair_key(static_cast<std::uint32_t>(std::min(i, j)), static_cast<std::uint32_t>(std::max(i, j)));
  };
  // Pairs within a level: each cell against itself and its 13 forward
  // neighbours (cells are at least one largest diameter plus the skin wide).
  // Cells along x lie one after another in the packed arrays, so the 13 are
  // five runs of particles: the next cell in x, and three cells in x on each
  // of four rows; one loop per run, over about eight particles where one per
  // cell had about two. Every pair tested is written and kept when close
  // (no branch on the test, which goes either way). The list gets the same
  // pairs in another order, which sort_by_row makes the same rows.
  static const int kRows[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};  // (dy, dz) of the forward rows
  auto same_level = [&](int l, int iz, std::vector<std::uint64_t>& out) {
    const CellGrid& g = grids[l];
    const auto& pk = packed[l];
    std::size_t m = 0;
    for (int iy = 0; iy < g.ny; ++iy)
      for (int ix = 0; ix < g.nx; ++ix) {
        const std::size_t c = g.index(ix, iy, iz);
        const std::int32_t b0 = g.start[c], b1 = g.start[c + 1];
        if (b0 == b1) continue;
        std::int32_t run[5][2];
        int runs = 0;
        std::size_t reach = 0;
        if (ix + 1 < g.nx) {
          run[runs][0] = g.start[c + 1];
          run[runs++][1] = g.start[c + 2];
        }
        const int x0 = std::max(ix - 1, 0), x1 = std::min(ix + 1, g.nx - 1);
        for (const auto& d : kRows) {
          const int jy = iy + d[0], jz = iz + d[1];
          if (jy < 0 || jy >= g.ny || jz >= g.nz) continue;
          run[runs][0] = g.start[g.index(x0, jy, jz)];
          run[runs++][1] = g.start[g.index(x1, jy, jz) + 1];
        }
        for (int k = 0; k < runs; ++k) reach += static_cast<std::size_t>(run[k][1] - run[k][0]);
        const std::size_t here = static_cast<std::size_t>(b1 - b0);
        const std::size_t most = here * (here - 1) / 2 + here * reach;
        if (out.size() < m + most) out.resize(std::max(2 * out.size(), m + most));
        std::uint64_t* o = out.data();
        for (std::int32_t a = b0; a < b1; ++a) {
          const Packed pa = pk[a];
          const std::int32_t ia = g.items[a];
          for (std::int32_t b = a + 1; b < b1; ++b) {
            o[m] = key(ia, g.items[b]);
            m += close(pa, pk[b]);
          }
          for (int k = 0; k < runs; ++k)
            for (std::int32_t b = run[k][0]; b < run[k][1]; ++b) {
              o[m] = key(ia, g.items[b]);
              m += close(pa, pk[b]);
            }
        }
      }
    out.resize(m);
  };
  // Pairs across levels: each large particle scans the grids of smaller ones.
  auto across_levels = [&](int big, std::size_t kb, std::vector<std::uint64_t>& out) {
    const CellGrid& gb = grids[big];
    const Packed& pi = packed[big][kb];
    for (int l = 0; l < big; ++l) {
      const CellGrid& g = grids[l];
      const double range = pi.r + g.rmax + skin_;
      const int x0 = g.cx(pi.x - range), x1 = g.cx(pi.x + range);
      const int y0 = g.cy(pi.y - range), y1 = g.cy(pi.y + range);
      const int z0 = g.cz(pi.z - range), z1 = g.cz(pi.z + range);
      for (int iz = z0; iz <= z1; ++iz)
        for (int iy = y0; iy <= y1; ++iy)
          for (int ix = x0; ix <= x1; ++ix) {
            const std::size_t c = g.index(ix, iy, iz);
            for (std::int32_t k = g.start[c]; k < g.start[c + 1]; ++k)
              if (close(pi, packed[l][k])) out.push_back(key(gb.items[kb], g.items[k]));
          }
    }
  };
  struct Slab {
    int level, z;          // z >= 0: a layer of the level's grid
    std::size_t from, to;  // z < 0: large particles from..to of the level
  };
  std::vector<Slab> slabs;
  for (int l = 0; l < levels_; ++l)
    for (int iz = 0; iz < grids[l].nz; ++iz) slabs.push_back({l, iz, 0, 0});
  constexpr std::size_t kBigBlock = 512;
  for (int big = 1; big < levels_; ++big)
    for (std::size_t from = 0; from < grids[big].items.size(); from += kBigBlock)
      slabs.push_back({big, -1, from, std::min(grids[big].items.size(), from + kBigBlock)});
  std::vector<std::vector<std::uint64_t>>& found = found_;  // kept between builds: no allocation per build
  if (found.size() < slabs.size()) found.resize(slabs.size());
  parallel_for(
      threads, slabs.size(),
      [&](std::size_t s) {
        const Slab& slab = slabs[s];
        found[s].clear();
        if (slab.z >= 0)
          same_level(slab.level, slab.z, found[s]);
        else
          for (std::size_t kb = slab.from; kb < slab.to; ++kb) across_levels(slab.level, kb, found[s]);
      },
      Schedule::Dynamic);
  for (std::size_t s = slabs.size(); s < found.size(); ++s) found[s].clear();
  std::vector<std::uint64_t>& pairs = sorted_;
  sort_by_row(found, n, threads, pairs, row_start_, row_counts_);
  bool erased = false;  // row_start_ then counts pairs no longer there
  // Spheres of one rigid body never contact each other: they move together.
  if (std::any_of(p.body.begin(), p.body.end(), [](std::int32_t b) { return b >= 0; }))
    erased |= std::erase_if(pairs, [&](std::uint64_t key) {
                const std::int32_t bi = p.body[key >> 32], bj = p.body[key & 0xffffffffu];
                return bi >= 0 && bi == bj;
              }) > 0;
  // Pairs with a particle that is not a sphere (a superquadric's bounding
  // sphere) go to the shape path's list; the sphere sweep never sees them.
  shape_pairs_.clear();
  if (std::any_of(p.shaped.begin(), p.shaped.end(), [](std::uint8_t s) { return s != 0; })) {
    auto shaped = [&](std::uint64_t key) { return p.shaped[key >> 32] || p.shaped[key & 0xffffffffu]; };
    for (std::uint64_t key : pairs)
      if (shaped(key)) shape_pairs_.push_back(key);
    erased |= std::erase_if(pairs, shaped) > 0;
    std::sort(shape_pairs_.begin(), shape_pairs_.end());
  }
  // Room for a quarter more pairs when the arrays must grow: assign() would
  // reallocate to the exact size at every build that finds a few more pairs,
  // and fresh memory costs a page fault per 4 KiB (on the benchmark's virtual
  // machine the history arrays' faults took 3 ms of a 19 ms rebuild).
  if (pairs.size() > tangential_.capacity()) {
    const std::size_t room = pairs.size() + pairs.size() / 4;
    col_.reserve(room);
    tangential_.reserve(room);
    rolling_.reserve(room);
    touching_.reserve(room);
  }
  const std::size_t total = pairs.size();
  if (total > first_.capacity()) first_.reserve(total + total / 4);
  // Sized without filling: the rows below write every element.
  col_.resize(total);
  tangential_.resize(total);
  rolling_.resize(total);
  touching_.resize(total);
  first_.resize(total);
  if (erased) {
    row_start_.assign(n + 1, 0);
    for (std::uint64_t key : pairs) ++row_start_[(key >> 32) + 1];
    for (std::size_t i = 1; i <= n; ++i) row_start_[i] += row_start_[i - 1];
  }
  // Rows of the last build: its particles are these (no renumbering since,
  // or it would have gone through remap), and perhaps more appended.
  const std::size_t old_rows = from_pending || old_row_start_.empty() ? 0 : std::min(n, old_row_start_.size() - 1);
  // The rows in chunks on the threads (each row's pairs and histories are its
  // own): on one thread this loop left the other idle at every rebuild.
  const std::size_t chunks = threads > 1 && total > 20000 ? 4 * static_cast<std::size_t>(threads) : 1;
  // Chunks of about equal numbers of pairs (in a pour the last rows, of
  // spheres falling apart, have few, and equal numbers of rows left one
  // thread with most of the work).
  auto chunk_row = [&](std::size_t chunk) {
    if (chunk == chunks) return n;
    const auto target = static_cast<std::int32_t>(total * chunk / chunks);
    return static_cast<std::size_t>(std::lower_bound(row_start_.begin(), row_start_.end() - 1, target) -
                                    row_start_.begin());
  };
  parallel_for(threads, chunks, [&](std::size_t chunk) {
    const std::size_t r0 = chunk_row(chunk), r1 = chunk_row(chunk + 1);
    const auto k0 = static_cast<std::size_t>(row_start_[r0]), k1 = static_cast<std::size_t>(row_start_[r1]);
    // Carried pairs touched at the last step; the force loop clears the rest.
    auto carry = [&](std::size_t k, const ContactHistory& h) {
      set_history(k, h);
      touching_[k] = 1;
    };
    std::size_t c = 0;
    if (from_pending && k0 < k1)  // both sequences are sorted by key
      c = static_cast<std::size_t>(std::lower_bound(carried.begin(), carried.end(), pairs[k0],
                                                    [](const Carried& q, std::uint64_t key) { return q.key < key; }) -
                                   carried.begin());
    std::size_t row = n;
    std::int32_t at = 0, row_end = 0;
    for (std::size_t k = k0; k < k1; ++k) {
      const std::uint64_t key = pairs[k];
      const std::size_t i = static_cast<std::size_t>(key >> 32);
      const std::int32_t j = static_cast<std::int32_t>(key & 0xffffffffu);
      col_[k] = j;
      first_[k] = static_cast<std::int32_t>(i);
      tangential_[k] = Vec3{};
      rolling_[k] = Vec3{};
      touching_[k] = 0;
      if (from_pending) {
        while (c < carried.size() && carried[c].key < key) ++c;
        if (c < carried.size() && carried[c].key == key) carry(k, carried[c].h);
      } else if (i < old_rows) {  // both rows are sorted by column
        if (i != row) {
          row = i;
          at = old_row_start_[i];
          row_end = old_row_start_[i + 1];
        }
        while (at < row_end && old_col_[at] < j) ++at;
        if (at < row_end && old_col_[at] == j) {
          const ContactHistory h{old_tangential_[at], old_rolling_[at]};
          if (!(h.tangential == Vec3{} && h.rolling == Vec3{})) carry(k, h);
        }
      }
    }
  });
}

// The same test as append's search of every particle, on the same numbers
// (the places at the build, the radii), for the particles in the cells
// within reach: so it finds the same pairs. The reach is widened by a
// billionth, so that no rounding of a cell's bounds can leave out a
// particle the test would keep (a wider search only tests more).
void NeighborList::pairs_through_grids(const Particles& p, std::size_t j, std::vector<std::uint64_t>& out) const {
  const Vec3 xj = x_at_build_[j];
  const double rj = p.radius[j];
  for (const CellGrid& g : grids_) {
    const double range = (rj + g.rmax + skin_) * (1 + 1e-9);
    const int x0 = g.cx(xj.x - range), x1 = g.cx(xj.x + range);
    const int y0 = g.cy(xj.y - range), y1 = g.cy(xj.y + range);
    const int z0 = g.cz(xj.z - range), z1 = g.cz(xj.z + range);
    for (int iz = z0; iz <= z1; ++iz)
      for (int iy = y0; iy <= y1; ++iy) {
        const std::int32_t k0 = g.start[g.index(x0, iy, iz)], k1 = g.start[g.index(x1, iy, iz) + 1];
        for (std::int32_t k = k0; k < k1; ++k) {
          const auto i = static_cast<std::size_t>(g.items[k]);
          const double cut = p.radius[i] + rj + skin_;
          if (norm2(x_at_build_[i] - xj) < cut * cut)
            out.push_back(pair_key(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)));
        }
      }
  }
}

// The pairs of particles first_new .. n-1, appended at the end of the store
// since the build, found against the positions the list holds (the old
// particles' at the build, the new ones' now) and merged into the rows in
// place: a new pair (i, j) has j >= first_new > every column already in row
// i, so it goes at the end of row i, and only the rows from the first one that
// gains a pair move. Each new particle is tested against the particles in
// the build's cells within its reach and against every particle appended
// since (without the grids, against every particle before it): fine for the
// few of a pour's batch, a rebuild beyond.
bool NeighborList::append(const Particles& p, std::size_t first_new, int threads) {
  const std::size_t n = p.size();
  if (!valid_ || has_pending_ || x_at_build_.size() != first_new || first_new == 0 || n <= first_new) return false;
  if (double(n - first_new) * double(n) > kAppendLimit) return false;
  for (std::size_t j = first_new; j < n; ++j)
    if (p.body[j] >= 0 || p.shaped[j]) return false;  // bodies' and shapes' pairs need the build's rules
  // A pair with a superquadric belongs to the shape path's list.
  if (std::any_of(p.shaped.begin(), p.shaped.begin() + static_cast<std::ptrdiff_t>(first_new),
                  [](std::uint8_t s) { return s != 0; }))
    return false;
  x_at_build_.insert(x_at_build_.end(), p.x.begin() + static_cast<std::ptrdiff_t>(first_new), p.x.end());
  // The new pairs, by row and then column (j ascending for each i).
  std::vector<std::uint64_t> added;
  const std::size_t indexed = grid_rows_;  // never more than first_new: the grids came before them
  if (indexed > 0 && indexed <= first_new) {
    // Through the build's grids, each new particle against the particles
    // they hold, and against those appended since one by one: a pour's
    // batch of one or two spheres among 16,000 searched only its own cells
    // (testing every particle was 4 % of the pour benchmark's time).
    for (std::size_t j = first_new; j < n; ++j) {
      pairs_through_grids(p, j, added);
      for (std::size_t i = indexed; i < j; ++i) {
        const double cut = p.radius[i] + p.radius[j] + skin_;
        if (norm2(x_at_build_[i] - x_at_build_[j]) < cut * cut)
          added.push_back(pair_key(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)));
      }
    }
    std::sort(added.begin(), added.end());
  } else {
    // Without grids (after a compaction or a restart), every particle is
    // tested: the rows in blocks on the threads, joined in order.
    const std::size_t blocks = threads > 1 && (n - first_new) * n > 20000 ? static_cast<std::size_t>(threads) : 1;
    std::vector<std::vector<std::uint64_t>>& found = found_;
    if (found.size() < blocks) found.resize(blocks);
    parallel_for(threads, blocks, [&](std::size_t b) {
      std::vector<std::uint64_t>& out = found[b];
      out.clear();
      for (std::size_t i = n * b / blocks; i < n * (b + 1) / blocks; ++i)
        for (std::size_t j = std::max(first_new, i + 1); j < n; ++j) {
          const double cut = p.radius[i] + p.radius[j] + skin_;
          if (norm2(x_at_build_[i] - x_at_build_[j]) < cut * cut)
            out.push_back(pair_key(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)));
        }
    });
    for (std::size_t b = 0; b < blocks; ++b) added.insert(added.end(), found[b].begin(), found[b].end());
  }
  ++appends_;
  const std::size_t old_rows = first_new, old_pairs = col_.size();
  row_start_.resize(n + 1, row_start_.back());
  if (added.empty()) return true;
  const std::size_t first_row = static_cast<std::size_t>(added.front() >> 32);
  const std::size_t total = old_pairs + added.size();
  if (total > tangential_.capacity()) {  // as build: room for a quarter more
    const std::size_t room = total + total / 4;
    col_.reserve(room);
    tangential_.reserve(room);
    rolling_.reserve(room);
    touching_.reserve(room);
    first_.reserve(room);
  }
  col_.resize(total);
  tangential_.resize(total);
  rolling_.resize(total);
  touching_.resize(total);
  first_.resize(total);
  // From the last row down to first_row: its old pairs move up by the pairs
  // added to the rows before and at it, then its new pairs follow them.
  std::size_t next = added.size();  // added[next - 1] is the last pair not yet placed
  std::size_t end = total;          // one past where row i ends now
  for (std::size_t i = n; i-- > first_row;) {
    std::size_t gained = 0;
    while (next > gained && (added[next - 1 - gained] >> 32) == i) ++gained;
    const std::size_t old_begin = i < old_rows ? static_cast<std::size_t>(row_start_[i]) : old_pairs;
    const std::size_t old_end = i < old_rows ? static_cast<std::size_t>(row_start_[i + 1]) : old_pairs;
    const std::size_t begin = end - gained - (old_end - old_begin);
    if (begin != old_begin) {
      std::move_backward(col_.begin() + old_begin, col_.begin() + old_end, col_.begin() + (end - gained));
      std::move_backward(tangential_.begin() + old_begin, tangential_.begin() + old_end,
                         tangential_.begin() + (end - gained));
      std::move_backward(rolling_.begin() + old_begin, rolling_.begin() + old_end, rolling_.begin() + (end - gained));
      std::move_backward(touching_.begin() + old_begin, touching_.begin() + old_end,
                         touching_.begin() + (end - gained));
    }
    for (std::size_t g = 0; g < gained; ++g) {
      const std::size_t k = end - gained + g;
      col_[k] = static_cast<std::int32_t>(added[next - gained + g] & 0xffffffffu);
      tangential_[k] = Vec3{};
      rolling_[k] = Vec3{};
      touching_[k] = 0;
    }
    std::fill(first_.begin() + begin, first_.begin() + end, static_cast<std::int32_t>(i));
    next -= gained;
    row_start_[i + 1] = static_cast<std::int32_t>(end);
    end = begin;
  }
  return true;
}

// Removed particles leave the rows: the kept pairs keep their order (the map
// keeps the order of the slots, so rows stay sorted and i < j stays), their
// histories and touching flags; the kept particles' places at the build
// stay theirs. The list stays valid: removing particles cannot bring a pair
// into reach.
bool NeighborList::compact(const std::vector<std::int64_t>& old_to_new, const Particles& p) {
  if (!valid_ || has_pending_ || x_at_build_.size() != old_to_new.size() || !shape_pairs_.empty()) return false;
  if (std::any_of(p.shaped.begin(), p.shaped.end(), [](std::uint8_t s) { return s != 0; })) return false;
  std::size_t out = 0, rows = 0;
  for (std::size_t i = 0; i < old_to_new.size(); ++i) {
    const std::int32_t begin = row_start_[i], end = row_start_[i + 1];
    if (old_to_new[i] < 0) continue;
    row_start_[rows] = static_cast<std::int32_t>(out);
    for (std::int32_t k = begin; k < end; ++k) {
      const std::int64_t j = old_to_new[static_cast<std::size_t>(col_[k])];
      if (j < 0) continue;
      col_[out] = static_cast<std::int32_t>(j);
      tangential_[out] = tangential_[k];
      rolling_[out] = rolling_[k];
      touching_[out] = touching_[k];
      ++out;
    }
    x_at_build_[rows] = x_at_build_[i];
    ++rows;
  }
  row_start_[rows] = static_cast<std::int32_t>(out);
  row_start_.resize(rows + 1);
  col_.resize(out);
  tangential_.resize(out);
  rolling_.resize(out);
  touching_.resize(out);
  x_at_build_.resize(rows);
  grid_rows_ = 0;  // the grids hold the old numbers
  fill_first();
  return true;
}

void NeighborList::fill_first() {
  if (col_.size() > first_.capacity()) first_.reserve(col_.size() + col_.size() / 4);  // as the history arrays
  first_.resize(col_.size());
  for (std::size_t i = 0; i + 1 < row_start_.size(); ++i)
    std::fill(first_.begin() + row_start_[i], first_.begin() + row_start_[i + 1], static_cast<std::int32_t>(i));
}

void NeighborList::save(BinaryWriter& w) const {
  w.put(skin_);
  w.put(level_ratio_);
  w.put(valid_);
  w.put(levels_);
  w.put_vector(row_start_);
  w.put_vector(col_);
  // As one array of ContactHistory, the layout checkpoints have always had.
  std::vector<ContactHistory> hist(tangential_.size());
  for (std::size_t k = 0; k < hist.size(); ++k) hist[k] = history(k);
  w.put_vector(hist);
  w.put_vector(touching_);
  w.put_vector(x_at_build_);
  w.put_vector(pending_);
  w.put(has_pending_);
  w.put(builds_);
  w.put_vector(shape_pairs_);
}

void NeighborList::load(BinaryReader& r) {
  r.get(skin_);
  r.get(level_ratio_);
  r.get(valid_);
  r.get(levels_);
  r.get_vector(row_start_);
  r.get_vector(col_);
  std::vector<ContactHistory> hist;
  r.get_vector(hist);
  tangential_.resize(hist.size());
  rolling_.resize(hist.size());
  for (std::size_t k = 0; k < hist.size(); ++k) set_history(k, hist[k]);
  r.get_vector(touching_);
  r.get_vector(x_at_build_);
  r.get_vector(pending_);
  r.get(has_pending_);
  r.get(builds_);
  r.get_vector(shape_pairs_);
  grid_rows_ = 0;
  fill_first();
}

std::vector<std::pair<int, int>> brute_force_pairs(const Particles& p, double skin) {
  std::vector<std::pair<int, int>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (norm2(p.x[i] - p.x[j]) < cut * cut) out.emplace_back(int(i), int(j));
    }
  return out;
}

}  // namespace demix
