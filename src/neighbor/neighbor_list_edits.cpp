// The neighbour list changed in place, without a rebuild: spheres appended
// to the store join it, removed particles leave it (neighbor_list.hpp's
// append and compact).
#include <algorithm>

#include "core/parallel.hpp"
#include "neighbor/neighbor_list.hpp"
#include "neighbor/row_sort.hpp"

namespace demix {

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
    for_chunks(threads, n, blocks, [&](std::size_t b, std::size_t from, std::size_t to) {
      std::vector<std::uint64_t>& out = found[b];
      out.clear();
      for (std::size_t i = from; i < to; ++i)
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

}  // namespace demix
