// Pair keys sorted into compressed rows (row_sort.hpp).
#include "neighbor/row_sort.hpp"

#include <algorithm>

#include "core/parallel.hpp"

namespace demix {

// counts: per thread, its rows' counts and then their places (kept by the
// caller between builds, so a rebuild allocates nothing once sizes settle).
void sort_by_row(const std::vector<std::vector<std::uint64_t>>& found, std::size_t rows, int threads,
                 std::vector<std::uint64_t>& out, std::vector<std::int32_t>& start,
                 std::vector<std::vector<std::int32_t>>& counts) {
  start.resize(rows + 1);
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  out.resize(total);
  const std::size_t groups = chunk_count(threads, total, kThreadedScanFrom);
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
  // Each group's first place in each row, in the counts' place: a prefix sum
  // over blocks of rows, each block's keys counted, then placed from the
  // sum of the blocks before it (alone, the pass over rows x groups kept the
  // other thread idle at every rebuild of the pour benchmark).
  std::vector<std::int32_t> block_first(groups + 1, 0);
  auto block_rows = [&](std::size_t b) { return rows * b / groups; };
  parallel_for(threads, groups, [&](std::size_t b) {
    std::int32_t keys = 0;
    for (std::size_t r = block_rows(b); r < block_rows(b + 1); ++r)
      for (std::size_t g = 0; g < groups; ++g) keys += counts[g][r];
    block_first[b + 1] = keys;
  });
  for (std::size_t b = 0; b < groups; ++b) block_first[b + 1] += block_first[b];
  parallel_for(threads, groups, [&](std::size_t b) {
    std::int32_t at = block_first[b];
    for (std::size_t r = block_rows(b); r < block_rows(b + 1); ++r) {
      start[r] = at;
      for (std::size_t g = 0; g < groups; ++g) {
        const std::int32_t c = counts[g][r];
        counts[g][r] = at;
        at += c;
      }
    }
  });
  start[rows] = static_cast<std::int32_t>(total);
  parallel_for(threads, groups, [&](std::size_t g) {
    std::vector<std::int32_t>& fill = counts[g];
    for (std::size_t l = first[g]; l < first[g + 1]; ++l)
      for (std::uint64_t k : found[l]) out[fill[k >> 32]++] = k;
  });
  // Rows cut by keys, not by rows: in a pour the rows of the heap hold most
  // keys and those of the falling spheres few.
  auto key_row = [&](std::size_t b) {
    if (b == groups) return rows;
    const auto target = static_cast<std::int32_t>(total * b / groups);
    return static_cast<std::size_t>(std::lower_bound(start.begin(), start.end() - 1, target) - start.begin());
  };
  parallel_for(threads, groups, [&](std::size_t b) {
    const std::size_t r0 = key_row(b), r1 = key_row(b + 1);
    for (std::size_t r = r0; r < r1; ++r)
      for (std::int32_t a = start[r] + 1; a < start[r + 1]; ++a) {
        const std::uint64_t key = out[a];
        std::int32_t c = a;
        for (; c > start[r] && out[c - 1] > key; --c) out[c] = out[c - 1];
        out[c] = key;
      }
  });
}

}  // namespace demix
