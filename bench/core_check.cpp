// How much a second core adds on this machine right now: a loop of pure
// arithmetic (independent multiply-add chains, no memory traffic, nothing
// shared) timed on one thread, then on two side by side. On two whole cores
// the two threads take the time of one (prints about 2.0). A virtual
// machine's two cores can be one physical core's two hyperthreads, or share
// it with another guest, for minutes at a time; the same loop then gives
// 1.1 to 1.3, and no program gets more from its second thread than that.
// bench/compare.py runs this around each 2-thread run and prints the figure
// beside the speed-up (bench/README.md).
#include <chrono>
#include <cstdio>
#include <thread>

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

int main() {
  // In turns, one thread then two, ten times: the machine's state can change
  // within a second, and turns give both the same mix of it.
  const long rounds = 20'000'000;  // about 0.04 s on one thread
  double one = 0, two = 0;
  for (int turn = 0; turn < 10; ++turn) {
    one += seconds_of(1, rounds);
    two += seconds_of(2, rounds);
  }
  std::printf("%.2f\n", 2 * one / two);
  return 0;
}
