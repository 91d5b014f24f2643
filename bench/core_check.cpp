// What a second core adds on this machine right now, two figures:
//
// 1. Arithmetic: independent multiply-add chains held in registers, nothing
//    shared, timed on one thread and then on two side by side. On two whole
//    cores the two threads take the time of one (about 2.0). Two
//    hyperthreads of one physical core share its arithmetic units (about
//    1.1 to 1.3), and no program gets more from its second thread than that.
// 2. Handover: a thread reads 2 MB (about a step's positions and forces of a
//    device case) that the other thread has just written, against 2 MB it
//    wrote itself; printed is how many times as long the first read takes
//    (its data comes from the other core's cache or from memory). A threaded
//    time step hands part of its particles' data from core to core, so this
//    is part of what its second thread costs. On the benchmark machine,
//    2026-12-24 around noon: 2.5 to 3.2, while the arithmetic gave 2.0.
//
// bench/compare.py runs this around each multi-thread run and prints both
// beside the speed-up (bench/README.md).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace {

using Clock = std::chrono::steady_clock;

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Four-double vectors (GCC's and Clang's vector extension): with AVX a chain
// is one register; more multiplies and adds are in flight than a core's units
// take per cycle, so a shared core shows as about half the speed. (Scalar
// chains wait on their own latency and run as fast on a shared core.) Without
// AVX a vector is two registers: half the chains keep them all in registers.
typedef double Four __attribute__((vector_size(32)));
#if defined(__AVX__)
constexpr int kChains = 12;
#else
constexpr int kChains = 6;
#endif

volatile long g_rounds = 20'000'000;  // read at each call: no call can stand for another

[[gnu::noinline]] double arithmetic() {
  const long rounds = g_rounds;
  Four a[kChains];
  for (int k = 0; k < kChains; ++k) a[k] = Four{1.0, 1.1, 1.2, 1.3} + 1e-3 * k;
  const Four m = {0.9999999, 0.9999999, 0.9999999, 0.9999999}, c = {1e-7, 1e-7, 1e-7, 1e-7};
  for (long i = 0; i < rounds; ++i)
    for (Four& x : a) x = x * m + c;
  double s = 0;
  for (const Four& x : a) s += x[0] + x[1] + x[2] + x[3];
  return s;
}

double seconds_of(int threads, double& sink) {
  const auto start = Clock::now();
  double other_result = 0;
  std::thread other;
  if (threads > 1) other = std::thread([&] { other_result = arithmetic(); });
  const double own_result = arithmetic();
  if (other.joinable()) other.join();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  sink += own_result + other_result;
  return seconds;
}

// Eight sums side by side, so that the read waits on memory, not on its adds.
[[gnu::noinline]] double read_all(const std::vector<Four>& data) {
  Four a[8] = {};
  for (std::size_t i = 0; i + 8 <= data.size(); i += 8)
    for (int k = 0; k < 8; ++k) a[k] += data[i + k];
  double s = 0;
  for (const Four& x : a) s += x[0] + x[1] + x[2] + x[3];
  return s;
}

// In turns: the other thread writes and this one reads; this one writes and
// reads. The reads' times, other's over own.
double handover_ratio(double& sink) {
  std::vector<Four> data(1 << 16, Four{1, 1, 1, 1});  // 2 MB
  std::atomic<int> turn{0};
  constexpr int kRounds = 100;
  std::thread writer([&] {
    for (int r = 0; r < kRounds; ++r) {
      while (turn.load(std::memory_order_acquire) != 2 * r) relax();
      for (Four& x : data) x += 1.0;
      turn.store(2 * r + 1, std::memory_order_release);
    }
  });
  double others = 0, own = 0;
  for (int r = 0; r < kRounds; ++r) {
    while (turn.load(std::memory_order_acquire) != 2 * r + 1) relax();
    auto t0 = Clock::now();
    sink += read_all(data);
    others += std::chrono::duration<double>(Clock::now() - t0).count();
    for (Four& x : data) x += 1.0;
    t0 = Clock::now();
    sink += read_all(data);
    own += std::chrono::duration<double>(Clock::now() - t0).count();
    turn.store(2 * r + 2, std::memory_order_release);
  }
  writer.join();
  return others / own;
}

}  // namespace

int main() {
  // One thread then two, in ten turns: the machine's state can change within
  // a second, and turns give both the same mix of it.
  double sink = 0, one = 0, two = 0;
  for (int turn = 0; turn < 10; ++turn) {
    one += seconds_of(1, sink);
    two += seconds_of(2, sink);
  }
  const double handover = handover_ratio(sink);
  std::printf("%.2f %.2f\n", 2 * one / two, handover);
  if (sink == 0.123456789) std::fprintf(stderr, "%g\n", sink);  // the results are used
  return 0;
}
