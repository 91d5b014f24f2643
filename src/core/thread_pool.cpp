#include "core/thread_pool.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace demix::pool {
namespace {

// How long a thread spins for the next loop, and the caller for the others'
// last calls, before it sleeps: longer than a step's serial parts (list
// bookkeeping, removal, sums over the threads' partial results: tens of
// microseconds), short against a frame's output. With more threads than the
// cores this process may run on, no thread spins: a spinning thread would
// hold the core that the one it waits for needs.
constexpr double kSpinSeconds = 2e-4;
constexpr int kMaxThreads = 256;

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// The cores this process may run on (its affinity mask: a batch job or a
// container may get fewer than the machine has).
int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// One per thread of the pool: bumped by the caller for each loop the thread
// is in, and by no one else, so that the thread, which has seen every earlier
// bump before the caller could make the next (the caller waits for its
// count-down), never mistakes one value for another.
struct alignas(64) Seat {
  std::atomic<std::uint32_t> go{0};
  std::atomic<bool> sleeping{false};
};

struct State {
  Seat seats[kMaxThreads];
  // The job: written by the caller before it bumps the seats (release), read
  // by a thread after it sees its bump (acquire), and not rewritten before
  // every thread in the loop has counted `remaining` down, after its last read.
  Body body = nullptr;
  void* context = nullptr;
  std::size_t n = 0;
  int threads = 0;
  bool dynamic = false;
  std::atomic<std::size_t> next{0};  // the next index of a dynamic loop
  std::atomic<int> remaining{0};
  std::atomic<bool> caller_sleeping{false};
  std::atomic<bool> busy{false};  // a thread's loop holds the pool
  int started = 0;                // threads started besides the callers (touched under busy)
  std::atomic<bool> spin{true};   // the pool has no more threads than usable cores
  std::mutex error_mutex;
  std::exception_ptr error;
};

std::atomic<State*> g_state{nullptr};
thread_local bool t_in_loop = false;

// After fork() the child has only the forking thread: it starts afresh (the
// parent's state, left to it, is not freed: its threads may still read it).
void forget_in_child() {
  g_state.store(nullptr, std::memory_order_relaxed);
  t_in_loop = false;
}

State& state() {
  State* s = g_state.load(std::memory_order_acquire);
  if (s) return *s;
  static std::once_flag at_fork;
  std::call_once(at_fork, [] { pthread_atfork(nullptr, nullptr, forget_in_child); });
  auto* fresh = new State;  // kept for the process: its threads never end
  if (g_state.compare_exchange_strong(s, fresh, std::memory_order_acq_rel)) return *fresh;
  delete fresh;
  return *s;
}

// Thread t's calls of the loop in s; the first exception is kept.
void take_part(State& s, int t) {
  try {
    if (s.dynamic) {
      for (std::size_t i; (i = s.next.fetch_add(1, std::memory_order_relaxed)) < s.n;) s.body(s.context, i);
    } else {
      const auto threads = static_cast<std::size_t>(s.threads);
      const std::size_t lo = s.n * static_cast<std::size_t>(t) / threads;
      const std::size_t hi = s.n * static_cast<std::size_t>(t + 1) / threads;
      for (std::size_t i = lo; i < hi; ++i) s.body(s.context, i);
    }
  } catch (...) {
    const std::lock_guard<std::mutex> lock(s.error_mutex);
    if (!s.error) s.error = std::current_exception();
  }
}

// Spins while `value` reads `seen` (if spinning is allowed), then sleeps on it
// with `asleep` raised: announced before the last look (both sequentially
// consistent), so that whoever changes the value either is seen here or sees
// the sleeper to wake. Returns the new value.
std::uint32_t await_change(const State& s, std::atomic<std::uint32_t>& value, std::uint32_t seen,
                           std::atomic<bool>& asleep) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  for (int k = 0; s.spin.load(std::memory_order_relaxed); ++k) {
    const std::uint32_t now = value.load(std::memory_order_acquire);
    if (now != seen) return now;
    relax();
    if ((k & 1023) == 1023 && std::chrono::duration<double>(Clock::now() - start).count() > kSpinSeconds) break;
  }
  asleep.store(true);
  std::uint32_t now;
  while ((now = value.load()) == seen) value.wait(seen);
  asleep.store(false);
  return now;  // read sequentially consistent, so also an acquire
}

// The caller's wait for the others' last calls (on a machine busy with other
// work a thread of the loop may be waiting for a core): spun for, then slept
// for, with the same announcement; the thread whose count-down ends the loop
// wakes it.
void await_end(State& s) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  for (int k = 0; s.spin.load(std::memory_order_relaxed); ++k) {
    if (s.remaining.load(std::memory_order_acquire) == 0) return;
    relax();
    if ((k & 1023) == 1023 && std::chrono::duration<double>(Clock::now() - start).count() > kSpinSeconds) break;
  }
  s.caller_sleeping.store(true);
  for (int left; (left = s.remaining.load()) > 0;) s.remaining.wait(left);
  s.caller_sleeping.store(false);
}

void serve(State* s, int t, std::uint32_t seen) {
  t_in_loop = true;  // a loop's body that asks for a loop runs it inline
  Seat& seat = s->seats[t];
  for (;;) {
    seen = await_change(*s, seat.go, seen, seat.sleeping);
    take_part(*s, t);
    if (s->remaining.fetch_sub(1) == 1 && s->caller_sleeping.load()) s->remaining.notify_all();
  }
}

// Releases the pool when the caller's loop ends, by return or by exception.
struct Hold {
  State& s;
  ~Hold() { s.busy.store(false, std::memory_order_release); }
};

void inline_loop(std::size_t n, Body body, void* context) {
  for (std::size_t i = 0; i < n; ++i) body(context, i);
}

}  // namespace

void run(int threads, std::size_t n, Body body, void* context, bool dynamic) {
  threads = std::min(threads, kMaxThreads);
  if (static_cast<std::size_t>(std::max(threads, 0)) > n) threads = static_cast<int>(n);
  if (threads <= 1 || t_in_loop) return inline_loop(n, body, context);
  State& s = state();
  if (s.busy.exchange(true, std::memory_order_acquire)) return inline_loop(n, body, context);
  const Hold hold{s};
  try {
    for (; s.started < threads - 1; ++s.started) {
      const int t = s.started + 1;
      std::thread(serve, &s, t, s.seats[t].go.load(std::memory_order_relaxed)).detach();
    }
  } catch (const std::system_error&) {
    // No more threads to be had: the loop runs on those there are.
  }
  threads = std::min(threads, s.started + 1);
  if (threads <= 1) return inline_loop(n, body, context);
  static const int cores = usable_cores();
  s.spin.store(s.started + 1 <= cores, std::memory_order_relaxed);
  s.body = body;
  s.context = context;
  s.n = n;
  s.threads = threads;
  s.dynamic = dynamic;
  s.error = nullptr;
  s.next.store(0, std::memory_order_relaxed);
  s.remaining.store(threads - 1, std::memory_order_relaxed);
  for (int t = 1; t < threads; ++t) {
    Seat& seat = s.seats[t];
    seat.go.fetch_add(1);  // sequentially consistent, against the thread's announcement
    if (seat.sleeping.load()) seat.go.notify_all();
  }
  t_in_loop = true;
  take_part(s, 0);
  t_in_loop = false;
  await_end(s);
  std::exception_ptr error = s.error;
  s.error = nullptr;
  if (error) std::rethrow_exception(error);
}

}  // namespace demix::pool
