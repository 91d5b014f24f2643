// Pair keys sorted into compressed rows (row_sort.hpp).
#include "neighbor/row_sort.hpp"

#include "core/parallel.hpp"

namespace demix {

// counts: per thread, its rows' counts and then their places (kept by the
// caller between builds, so a rebuild allocates nothing once sizes settle).
void sort_by_row(const std::vector<std::vector<std::uint64_t>>& found, std::size_t rows, int threads,
                 std::vector<std::uint64_t>& out, std::vector<std::int32_t>& start,
                 std::vector<std::vector<std::int32_t>>& counts) {
  start.assign(rows + 1, 0);
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  out.resize(total);
  const std::size_t groups = threads > 1 && total > 20000 ? static_cast<std::size_t>(threads) : 1;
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
  parallel_for(threads, groups, [&](std::size_t g) {
    for (std::size_t r = rows * g / groups; r < rows * (g + 1) / groups; ++r)
      for (std::int32_t a = start[r] + 1; a < start[r + 1]; ++a) {
        const std::uint64_t key = out[a];
        std::int32_t c = a;
        for (; c > start[r] && out[c - 1] > key; --c) out[c] = out[c - 1];
        out[c] = key;
      }
  });
}

}  // namespace demix
