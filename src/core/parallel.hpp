#pragma once
// Loops over an index range on `threads` threads (thread_pool.hpp), or inline
// when one thread is asked for, which is the common case of small systems
// stepped millions of times and must cost nothing.
// Reductions are left to the caller, who keeps per-index partial results and
// combines them in index order, so results never depend on the thread count.
#include <cstddef>
#include <type_traits>

#include "core/thread_pool.hpp"

namespace demix {

// Static: equal shares of indices, decided up front (cheap, for even work);
// index t of a loop of `threads` indices is always on the same thread.
// Dynamic: each thread takes the next index when it is done with its last, for
// a few coarse tasks of uneven cost, or cores that are not equally fast (a
// virtual machine's cores are shared with other guests).
enum class Schedule { Static, Dynamic };

// The fewest particles for which a loop goes on several threads: below this,
// starting the loop and waiting at its end cost more than the split saves.
// Scans and the drift take a few nanoseconds per particle, the pair sweep and
// the wall loop tens. Set on the pour benchmark (bench/pour), whose particle
// count grows from none: with 4096 and 1000 (the numbers of OpenMP's 3.5 us
// regions) its first quarter ran its drift on one thread. Loops over other
// cheap items (a rebuild's pair keys and rows, a few nanoseconds each) take
// kThreadedScanFrom too.
inline constexpr std::size_t kThreadedScanFrom = 1024;
inline constexpr std::size_t kThreadedSweepFrom = 256;
// Superquadrics against walls take a few hundred nanoseconds a candidate
// (study 002's quick shape drum: about 125 candidates a step).
inline constexpr std::size_t kThreadedShapeWallsFrom = 32;

// How many chunks a loop over n items is cut into: per_thread for each thread
// from `from` items on (a few per thread, for a dynamic loop to even out),
// else one.
inline std::size_t chunk_count(int threads, std::size_t n, std::size_t from, std::size_t per_thread = 1) {
  return threads > 1 && n >= from ? per_thread * static_cast<std::size_t>(threads) : 1;
}

template <class F>
void parallel_for(int threads, std::size_t n, F&& body, Schedule schedule = Schedule::Static) {
  if (threads <= 1 || n < 2) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  using Callable = std::remove_reference_t<F>;
  auto call = [](void* context, std::size_t i) { (*static_cast<Callable*>(context))(i); };
  pool::run(threads, n, call, const_cast<void*>(static_cast<const void*>(&body)), schedule == Schedule::Dynamic);
}

// body(c, begin, end) for each chunk c of 0 .. n-1 cut into `chunks`: chunk c
// holds items n c / chunks .. n (c + 1) / chunks - 1.
template <class F>
void for_chunks(int threads, std::size_t n, std::size_t chunks, F&& body, Schedule schedule = Schedule::Static) {
  parallel_for(
      threads, chunks, [&](std::size_t c) { body(c, n * c / chunks, n * (c + 1) / chunks); }, schedule);
}

}  // namespace demix
