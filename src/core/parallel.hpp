#pragma once
// Loops over an index range on `threads` OpenMP threads, or inline when one
// thread is asked for (an OpenMP region with an `if` clause still costs a
// runtime call, which dominates small systems stepped millions of times).
// Reductions are left to the caller, who keeps per-index partial results and
// combines them in index order, so results never depend on the thread count.
#include <cstddef>
#include <cstdint>

namespace demix {

// Static: equal shares of indices, decided up front (cheap, for even work).
// Dynamic: each thread takes the next index when it is done with its last, for
// a few coarse tasks of uneven cost, or cores that are not equally fast (a
// virtual machine's cores are shared with other guests).
enum class Schedule { Static, Dynamic };

template <class F>
void parallel_for(int threads, std::size_t n, F&& body, Schedule schedule = Schedule::Static) {
  if (threads <= 1 || n < 2) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  const auto count = static_cast<std::int64_t>(n);
  if (schedule == Schedule::Dynamic) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (std::int64_t i = 0; i < count; ++i) body(static_cast<std::size_t>(i));
  } else {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::int64_t i = 0; i < count; ++i) body(static_cast<std::size_t>(i));
  }
}

}  // namespace demix
