#include "core/thread_pool.hpp"

#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace demix::pool {
namespace {

// How long a thread spins for the next loop before it sleeps: longer than a
// step's serial parts (list bookkeeping, removal, sums over the threads'
// partial results: tens of microseconds), short against a frame's output.
// With more threads than cores no thread spins: a spinning thread would hold
// the core that the one it waits for needs.
constexpr double kSpinSeconds = 2e-4;
// The loop's thread count rides in the counter's low byte, so that a thread
// learns from one atomic read whether the loop is also its own.
constexpr std::uint32_t kThreadBits = 8;
constexpr int kMaxThreads = (1 << kThreadBits) - 1;

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

struct State {
  // Bumped (by 1 << kThreadBits) for each loop, its thread count in the low
  // byte. The job's fields below are written before the bump (release) and
  // read after it (acquire); a thread outside a loop reads none of them, and a
  // thread in it counts down `remaining` only after its last read, so the next
  // loop cannot overwrite them under it.
  std::atomic<std::uint32_t> word{0};
  std::atomic<int> sleepers{0};
  std::atomic<int> remaining{0};
  std::atomic<std::size_t> next{0};  // the next index of a dynamic loop
  std::atomic<bool> busy{false};     // a thread's loop holds the pool
  Body body = nullptr;
  void* context = nullptr;
  std::size_t n = 0;
  bool dynamic = false;
  int started = 0;               // threads started besides the callers (touched under busy)
  std::atomic<bool> spin{true};  // the last loop had no more threads than cores
  std::mutex error_mutex;
  std::exception_ptr error;
};

std::atomic<State*> g_state{nullptr};
thread_local bool t_in_loop = false;

// After fork() the child has only the forking thread: it starts afresh (the
// parent's state, left to it, is not freed: its threads may still read it).
void forget_in_child() { g_state.store(nullptr, std::memory_order_relaxed); }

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
void take_part(State& s, int t, int threads) {
  try {
    if (s.dynamic) {
      for (std::size_t i; (i = s.next.fetch_add(1, std::memory_order_relaxed)) < s.n;) s.body(s.context, i);
    } else {
      const std::size_t lo = s.n * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
      const std::size_t hi = s.n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(threads);
      for (std::size_t i = lo; i < hi; ++i) s.body(s.context, i);
    }
  } catch (...) {
    const std::lock_guard<std::mutex> lock(s.error_mutex);
    if (!s.error) s.error = std::current_exception();
  }
}

// Spins while the counter reads `seen`, then sleeps on it; returns its new value.
std::uint32_t await_change(State& s, std::uint32_t seen) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  for (int k = 0; s.spin.load(std::memory_order_relaxed); ++k) {
    const std::uint32_t now = s.word.load(std::memory_order_acquire);
    if (now != seen) return now;
    relax();
    if ((k & 1023) == 1023 && std::chrono::duration<double>(Clock::now() - start).count() > kSpinSeconds) break;
  }
  // Announced before the last look (both sequentially consistent), so that a
  // loop's start either is seen here or sees a sleeper to wake.
  s.sleepers.fetch_add(1);
  std::uint32_t now;
  while ((now = s.word.load()) == seen) s.word.wait(seen);
  s.sleepers.fetch_sub(1);
  return now;  // read sequentially consistent, so also an acquire
}

void serve(State* s, int t, std::uint32_t seen) {
  t_in_loop = true;  // a loop's body that asks for a loop runs it inline
  for (;;) {
    seen = await_change(*s, seen);
    const int threads = static_cast<int>(seen & kMaxThreads);
    if (t >= threads) continue;
    take_part(*s, t, threads);
    s->remaining.fetch_sub(1, std::memory_order_release);
  }
}

}  // namespace

void run(int threads, std::size_t n, Body body, void* context, bool dynamic) {
  threads = std::min(threads, kMaxThreads);
  if (threads > static_cast<int>(n)) threads = static_cast<int>(n);
  State& s = state();
  if (threads <= 1 || t_in_loop || s.busy.exchange(true, std::memory_order_acquire)) {
    for (std::size_t i = 0; i < n; ++i) body(context, i);
    return;
  }
  const std::uint32_t word = s.word.load(std::memory_order_relaxed);
  for (; s.started < threads - 1; ++s.started) std::thread(serve, &s, s.started + 1, word).detach();
  static const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  s.spin.store(threads <= cores, std::memory_order_relaxed);
  s.body = body;
  s.context = context;
  s.n = n;
  s.dynamic = dynamic;
  s.error = nullptr;
  s.next.store(0, std::memory_order_relaxed);
  s.remaining.store(threads - 1, std::memory_order_relaxed);
  const std::uint32_t next_word = ((word >> kThreadBits) + 1) << kThreadBits | static_cast<std::uint32_t>(threads);
  s.word.store(next_word);  // sequentially consistent, against a sleeper's announcement
  if (s.sleepers.load() > 0) s.word.notify_all();
  t_in_loop = true;
  take_part(s, 0, threads);
  t_in_loop = false;
  // The others' last calls: spun for, then yielded to (on a machine busy with
  // other work a thread of the loop may be waiting for a core).
  const bool spin = s.spin.load(std::memory_order_relaxed);
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; s.remaining.load(std::memory_order_acquire) > 0; ++k) {
    relax();
    if (!spin ||
        (k >= 1024 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > kSpinSeconds))
      std::this_thread::yield();
  }
  std::exception_ptr error = s.error;
  s.error = nullptr;
  s.busy.store(false, std::memory_order_release);
  if (error) std::rethrow_exception(error);
}

}  // namespace demix::pool
