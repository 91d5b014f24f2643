#include "neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.hpp"
#include "neighbor/row_sort.hpp"

namespace demix {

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
  x_at_build_ = p.x;
  valid_ = true;
  ++builds_;
  grid_rows_ = 0;
  if (n == 0) {
    col_.clear();
    first_.clear();
    tangential_.clear();
    rolling_.clear();
    touching_.clear();
    return;
  }
  // col_, first_, the histories and touching_ keep their sizes until they are
  // sized to the new pairs below, and the rows then write every element:
  // cleared here, resize() would fill all of them first, alone on one thread
  // (about 2 MB at each of the pour benchmark's rebuilds).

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
  // The per-particle loops below on the threads, in chunks of the store
  // (each writes its own particles' entries; the counts and places that
  // follow are serial, in particle order, so the grids do not depend on the
  // split). Alone they kept the other thread idle at every rebuild of the pour
  // benchmark.
  const std::size_t particle_chunks = chunk_count(threads, n, kThreadedScanFrom, 4);
  std::vector<int>& level = level_of_;
  level.resize(n);
  for_chunks(threads, n, particle_chunks, [&](std::size_t, std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i)
      level[i] =
          levels_ > 1
              ? static_cast<int>(std::lower_bound(level_max.begin(), level_max.end(), p.radius[i]) - level_max.begin())
              : 0;
  });

  // The particles' box per block of kBoxBlock rows (kept: block_may_reach),
  // on the threads, then over the blocks (minima and maxima: the same box
  // whatever the split).
  const Vec3 far{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                 std::numeric_limits<double>::max()};
  const std::size_t blocks = (n + kBoxBlock - 1) / kBoxBlock;
  box_skin_ = skin_;
  block_lo_.resize(blocks);
  block_hi_.resize(blocks);
  block_rmax_.resize(blocks);
  for_chunks(threads, blocks, std::min(blocks, particle_chunks), [&](std::size_t, std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      Vec3 blo = far, bhi = -far;
      double r = 0;
      for (std::size_t i = b * kBoxBlock; i < std::min(n, (b + 1) * kBoxBlock); ++i) {
        for (int d = 0; d < 3; ++d) {
          blo[d] = std::min(blo[d], p.x[i][d]);
          bhi[d] = std::max(bhi[d], p.x[i][d]);
        }
        r = std::max(r, p.radius[i]);
      }
      block_lo_[b] = blo;
      block_hi_[b] = bhi;
      block_rmax_[b] = r;
    }
  });
  Vec3 lo = far, hi = -far;
  for (std::size_t b = 0; b < blocks; ++b)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], block_lo_[b][d]);
      hi[d] = std::max(hi[d], block_hi_[b][d]);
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
  std::vector<std::size_t>& cell_of = cell_of_;
  cell_of.resize(n);
  for_chunks(threads, n, particle_chunks, [&](std::size_t, std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) {
      const CellGrid& g = grids[level[i]];
      cell_of[i] = g.index(g.cx(p.x[i].x), g.cy(p.x[i].y), g.cz(p.x[i].z));
    }
  });
  for (std::size_t i = 0; i < n; ++i) ++grids[level[i]].start[cell_of[i] + 1];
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
  std::vector<std::vector<Packed>>& packed = packed_;
  packed.resize(levels_);
  for (int l = 0; l < levels_; ++l) {
    const std::size_t m = grids[l].items.size();
    packed[l].resize(m);
    for_chunks(threads, m, chunk_count(threads, m, kThreadedScanFrom, 4),
               [&](std::size_t, std::size_t from, std::size_t to) {
                 for (std::size_t k = from; k < to; ++k) {
                   const std::size_t i = static_cast<std::size_t>(grids[l].items[k]);
                   packed[l][k] = {p.x[i].x, p.x[i].y, p.x[i].z, p.radius[i]};
                 }
               });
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
  // Sized, filling only what they grow by: the rows below write every element.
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
  const std::size_t chunks = chunk_count(threads, total, kThreadedScanFrom, 4);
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
