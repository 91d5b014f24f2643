// sort_by_row (neighbor/row_sort.hpp) against std::sort of the same keys, on
// 1 to 4 threads (3 cuts the rows and the lists unevenly): the same rows, the
// same order within each, for the shapes a neighbour build can hand it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

#include "core/parallel.hpp"
#include "neighbor/row_sort.hpp"

namespace demix {
namespace {

struct Sorted {
  std::vector<std::uint64_t> keys;
  std::vector<std::int32_t> start;
};

// The reference: every key in one sorted array, each row's first index.
Sorted reference(const std::vector<std::vector<std::uint64_t>>& found, std::size_t rows) {
  Sorted s;
  for (const auto& f : found) s.keys.insert(s.keys.end(), f.begin(), f.end());
  std::sort(s.keys.begin(), s.keys.end());
  s.start.assign(rows + 1, 0);
  for (std::uint64_t k : s.keys) ++s.start[(k >> 32) + 1];
  for (std::size_t r = 1; r <= rows; ++r) s.start[r] += s.start[r - 1];
  return s;
}

// Distinct keys (row, col) with rows in [row_lo, row_hi), dealt to `lists`
// lists in a shuffled order, as the search's slabs find them.
std::vector<std::vector<std::uint64_t>> keys_in(std::size_t count, std::uint32_t row_lo, std::uint32_t row_hi,
                                                std::size_t lists, std::mt19937_64& rng) {
  std::vector<std::uint64_t> all;
  std::uniform_int_distribution<std::uint32_t> row(row_lo, row_hi - 1), col(0, 1u << 20);
  while (all.size() < count) {
    all.push_back(pair_key(row(rng), col(rng)));
    if (all.size() == count) {
      std::sort(all.begin(), all.end());
      all.erase(std::unique(all.begin(), all.end()), all.end());
    }
  }
  std::shuffle(all.begin(), all.end(), rng);
  std::vector<std::vector<std::uint64_t>> found(lists);
  std::uniform_int_distribution<std::size_t> pick(0, lists - 1);
  for (std::uint64_t k : all) found[pick(rng)].push_back(k);
  return found;
}

void expect_sorted_alike(const std::vector<std::vector<std::uint64_t>>& found, std::size_t rows) {
  const Sorted want = reference(found, rows);
  for (int threads = 1; threads <= 4; ++threads) {
    std::vector<std::uint64_t> out;
    std::vector<std::int32_t> start;
    std::vector<std::vector<std::int32_t>> counts;
    sort_by_row(found, rows, threads, out, start, counts);
    EXPECT_EQ(out, want.keys) << threads << " threads";
    EXPECT_EQ(start, want.start) << threads << " threads";
  }
}

TEST(RowSort, NoKeys) {
  expect_sorted_alike({}, 0);
  expect_sorted_alike({{}, {}}, 5);
}

TEST(RowSort, JustAboveTheThreadedSize) {
  std::mt19937_64 rng(7);
  expect_sorted_alike(keys_in(kThreadedScanFrom + 3, 0, 400, 7, rng), 400);
}

TEST(RowSort, AllKeysInOneRow) {
  std::mt19937_64 rng(8);
  expect_sorted_alike(keys_in(5000, 123, 124, 5, rng), 1000);
}

// Leading and trailing rows empty, and most keys in a few rows (a pour's heap
// beside its falling spheres): the blocks cut by keys fall inside the busy rows.
TEST(RowSort, EmptyEdgesAndCrowdedRows) {
  std::mt19937_64 rng(9);
  auto found = keys_in(20000, 300, 310, 9, rng);
  const auto sparse = keys_in(3000, 100, 900, 4, rng);
  for (std::size_t l = 0; l < sparse.size(); ++l) found[l].insert(found[l].end(), sparse[l].begin(), sparse[l].end());
  // Keys must be distinct across lists, as a build's pairs are.
  std::set<std::uint64_t> seen;
  for (auto& f : found) {
    std::vector<std::uint64_t> kept;
    for (std::uint64_t k : f)
      if (seen.insert(k).second) kept.push_back(k);
    f = kept;
  }
  expect_sorted_alike(found, 1200);
}

}  // namespace
}  // namespace demix
