#pragma once
// The neighbour list's pair keys (row << 32 | column) and their sort into
// compressed rows (neighbor_list.cpp's build).
#include <cstdint>
#include <vector>

namespace demix {

inline std::uint64_t pair_key(std::uint32_t i, std::uint32_t j) { return (std::uint64_t(i) << 32) | j; }

// Sort pair keys (row << 32 | col), found in several lists, into `out`, and
// each row's first index into `start` (rows + 1 entries): a counting sort by
// row, O(pairs), then each short row by column with insertion sort. A full
// std::sort of all keys cost more than the rest of a rebuild together.
// The lists are cut into runs of about equal numbers of keys, one per
// thread (one run on one thread, or below kThreadedScanFrom keys); each run's rows are
// counted in its own histogram, the runs' places follow one another within
// each row (a prefix sum in blocks of rows), each run's keys are written
// there, and the rows are sorted in blocks of about equal numbers of keys. Each key is read twice in all,
// where a split by rows had every thread read every list (on the pour
// benchmark that sort took as long on two threads as on one). The rows
// come out sorted, so any split gives the same result.
void sort_by_row(const std::vector<std::vector<std::uint64_t>>& found, std::size_t rows, int threads,
                 std::vector<std::uint64_t>& out, std::vector<std::int32_t>& start,
                 std::vector<std::vector<std::int32_t>>& counts);

}  // namespace demix
