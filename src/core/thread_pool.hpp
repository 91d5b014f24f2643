#pragma once
// The threads behind parallel_for (parallel.hpp): started once, kept for the
// process, and woken for each loop by a counter each one watches (its own,
// bumped only for the loops it is in).
//
// Why not an OpenMP region per loop: a time step holds three threaded loops
// (drift, pairs, walls) and a rebuild a dozen more, each of a few tens of
// microseconds on 10,000 particles. On the 2-core benchmark machine an empty
// OpenMP region of two threads took 2.2 us alone and 3.5 us inside a run
// (libgomp's team start and its barrier), against 0.2 us for a counter
// watched by a spinning thread: 39,589 regions in the vibrated-cylinder
// benchmark's 12,500 steps, so about 0.1 s of its 3.3 s on two threads.
//
// A waiting thread, and the caller waiting for the others' last calls, spin
// for a while (kSpinSeconds, longer than the serial parts of a step) and then
// sleep (std::atomic::wait, a futex on Linux), so that an idle run, or a test
// process beside others, does not hold a core; with more threads than the
// cores the process may use (its affinity mask), they sleep at once.
#include <cstddef>

namespace demix::pool {

using Body = void (*)(void* context, std::size_t index);

// Calls body(context, i) for i in 0 .. n-1 on `threads` threads (at most 256;
// fewer if no more can be started), the caller
// one of them, and returns when every call has returned. Static: thread t
// takes indices t * n / threads .. (t + 1) * n / threads - 1, the same thread
// for the same t every time (RangeBalance measures each thread's speed by its
// index). Dynamic: each takes the next index left. A call from inside a loop,
// or while another thread's loop holds the pool, runs inline on the calling
// thread. The first exception a call throws is rethrown here once all have
// returned.
void run(int threads, std::size_t n, Body body, void* context, bool dynamic);

}  // namespace demix::pool
