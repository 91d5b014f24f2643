// How much a second core adds on this machine right now: a loop of pure
// arithmetic (independent multiply-add chains, no memory traffic, nothing
// shared) timed on one thread, then on two side by side. On two whole cores
// the two threads take the time of one (prints about 2.0). A virtual
// machine's two cores can be one physical core's two hyperthreads, or share
// it with another guest, for minutes at a time; the same loop then gives
// 1.1 to 1.3, and no program gets more from its second thread than that.
//
// Then the price of data the other core wrote: a thread reads 2 MB (a step's
// worth of a device case's positions and forces) that the other thread has
// just written, against 2 MB it wrote itself, and prints how many times as
// long the first read takes: the data comes from the other core's cache or
// from memory instead of this core's own cache. A threaded time step hands
// part of its particles' data from core to core at every loop whose split
// differs from the last one's, so this is part of what its second thread
// costs. (On the benchmark machine, 2026-12-24 around noon: 2.5 to 3.0.)
//
// bench/compare.py runs this around each 2-thread run and prints both figures
// beside the speed-up (bench/README.md).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

namespace {

// Twelve independent chains of four-double vectors (GCC's and Clang's vector
// extension, whatever the instruction set): more multiplies and adds in flight
// than a core's arithmetic units take per cycle, so that a core shared with
// another thread shows as about half the speed. (Scalar chains wait on their
// own latency and run as fast on a shared core.)
typedef double Four __attribute__((vector_size(32)));

double arithmetic(long rounds) {
  constexpr int kChains = 12;
  Four a[kChains];
  for (int k = 0; k < kChains; ++k) a[k] = Four{1.0, 1.1, 1.2, 1.3} + 1e-3 * k;
  const Four m = {0.9999999, 0.9999999, 0.9999999, 0.9999999}, c = {1e-7, 1e-7, 1e-7, 1e-7};
  for (long i = 0; i < rounds; ++i)
    for (Four& x : a) x = x * m + c;
  double s = 0;
  for (const Four& x : a) s += x[0] + x[1] + x[2] + x[3];
  return s;
}

double seconds_of(int threads, long rounds) {
  volatile double sink = 0;
  const auto start = std::chrono::steady_clock::now();
  std::thread other;
  if (threads > 1) other = std::thread([&] { sink = sink + arithmetic(rounds); });
  sink = sink + arithmetic(rounds);
  if (other.joinable()) other.join();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

// Reads of 2 MB written by the other thread over reads of 2 MB written by
// this one, in turns: the other thread writes, this one reads; this one
// writes, this one reads.
// Eight sums side by side, so that the read waits on memory, not on its adds.
double read_all(const std::vector<Four>& data) {
  Four a[8] = {};
  for (std::size_t i = 0; i + 8 <= data.size(); i += 8)
    for (int k = 0; k < 8; ++k) a[k] += data[i + k];
  double s = 0;
  for (const Four& x : a) s += x[0] + x[1] + x[2] + x[3];
  return s;
}

double handover_ratio() {
  std::vector<Four> data(1 << 16, Four{1, 1, 1, 1});
  std::atomic<int> turn{0};
  constexpr int kRounds = 100;
  std::thread writer([&] {
    for (int r = 0; r < kRounds; ++r) {
      while (turn.load(std::memory_order_acquire) != 2 * r) {
      }
      for (Four& x : data) x += 1.0;
      turn.store(2 * r + 1, std::memory_order_release);
    }
  });
  using Clock = std::chrono::steady_clock;
  double others = 0, own = 0, sum = 0;
  for (int r = 0; r < kRounds; ++r) {
    while (turn.load(std::memory_order_acquire) != 2 * r + 1) {
    }
    auto t0 = Clock::now();
    sum += read_all(data);
    others += std::chrono::duration<double>(Clock::now() - t0).count();
    for (Four& x : data) x += 1.0;
    t0 = Clock::now();
    sum += read_all(data);
    own += std::chrono::duration<double>(Clock::now() - t0).count();
    turn.store(2 * r + 2, std::memory_order_release);
  }
  writer.join();
  volatile double sink = sum;
  (void)sink;
  return others / own;
}

int main() {
  // In turns, one thread then two, ten times: the machine's state can change
  // within a second, and turns give both the same mix of it.
  const long rounds = 20'000'000;  // about 0.04 s on one thread
  double one = 0, two = 0;
  for (int turn = 0; turn < 10; ++turn) {
    one += seconds_of(1, rounds);
    two += seconds_of(2, rounds);
  }
  std::printf("%.2f %.2f\n", 2 * one / two, handover_ratio());
  return 0;
}
