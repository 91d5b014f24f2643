#pragma once
// Loops over an index range on `threads` OpenMP threads, or inline when one
// thread is asked for (an OpenMP region with an `if` clause still costs a
// runtime call, which dominates small systems stepped millions of times).
// Reductions are left to the caller, who keeps per-index partial results and
// combines them in index order, so results never depend on the thread count.
#include <cstddef>
#include <cstdint>

namespace demix {

template <class F>
void parallel_for(int threads, std::size_t n, F&& body, bool dynamic = false) {
  if (threads <= 1 || n < 2) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  const auto count = static_cast<std::int64_t>(n);
  if (dynamic) {
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
    for (std::int64_t i = 0; i < count; ++i) body(static_cast<std::size_t>(i));
  } else {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::int64_t i = 0; i < count; ++i) body(static_cast<std::size_t>(i));
  }
}

}  // namespace demix
