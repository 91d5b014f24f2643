#pragma once
// Shares of a threaded loop per thread (the pair sweep, the drift, the wall
// loop), corrected by the time each thread took. The pair sweep's cost
// estimate (rows, pairs, contacts) misjudges some rows, and
// the cores of a virtual machine are not equally fast from one minute to the
// next (on the 2-core benchmark machine the second thread's half of the dense
// bed took 15 to 30 % longer than the first's). Each thread's measured speed,
// its share of estimated cost per second, sets the next shares. Only where
// the ranges are cut depends on this; results do not (pair_forces.cpp,
// wall_forces.cpp).
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <vector>

namespace demix {

class RangeBalance {
 public:
  using Clock = std::chrono::steady_clock;

  // Target share of estimated cost for each of `ranges` ranges (equal at first).
  const std::vector<double>& shares(int ranges) {
    if (shares_.size() != static_cast<std::size_t>(ranges)) {
      shares_.assign(ranges, 1.0 / ranges);
      seconds_.assign(ranges, 0.0);
      work_.assign(ranges, 0.0);
    }
    return shares_;
  }

  // Thread t took `s` seconds this step for its range.
  void record(int t, double s) { record(t, s, shares_[t]); }
  // Thread t took `s` seconds this step for `work`, a fraction of the whole:
  // with chunks handed out (chunk_queue.hpp) a thread may do more or less
  // than its range.
  void record(int t, double s, double work) {
    seconds_[t] += s;
    work_[t] += work;
  }
  // Range t began at `start` and has just ended.
  void record_since(int t, Clock::time_point start) {
    record(t, std::chrono::duration<double>(Clock::now() - start).count());
  }

  // Items 0 .. n-1 cut into `ranges` ranges by the shares, each cut at a
  // multiple of `granule`: range t is bounds[t] .. bounds[t + 1] - 1.
  void cut(int ranges, std::size_t n, std::size_t granule, std::vector<std::size_t>& bounds) {
    const std::vector<double>& share = shares(ranges);
    bounds.assign(ranges + 1, n);
    bounds[0] = 0;
    double sum = 0;
    for (int t = 1; t < ranges; ++t) {
      sum += share[t - 1];
      const auto granules = static_cast<std::size_t>(sum * static_cast<double>(n) / static_cast<double>(granule) + 0.5);
      bounds[t] = std::min(n, granules * granule);
    }
  }

  // New shares from the times recorded since the last call: a range whose
  // thread was fast gets more. Half the correction is applied per call, so a
  // one-off delay (an interrupt) does not swing the cut.
  void update() {
    double total = 0;
    for (double s : seconds_) total += s;
    const bool timed = std::all_of(seconds_.begin(), seconds_.end(), [](double s) { return s > 0; });
    if (timed && total > 0) {
      std::vector<double>& speed = seconds_;  // reused in place: no allocation in the time step
      double sum = 0;
      for (std::size_t t = 0; t < shares_.size(); ++t) sum += speed[t] = work_[t] / seconds_[t];
      const double floor = 0.1 / shares_.size();  // never starve a range
      double norm = 0;
      for (std::size_t t = 0; t < shares_.size(); ++t)
        norm += shares_[t] = std::max(floor, 0.5 * shares_[t] + 0.5 * speed[t] / sum);
      for (double& s : shares_) s /= norm;
    }
    std::fill(seconds_.begin(), seconds_.end(), 0.0);
    std::fill(work_.begin(), work_.end(), 0.0);
  }

 private:
  std::vector<double> shares_;
  std::vector<double> seconds_;
  std::vector<double> work_;  // fractions of the whole done, summed like seconds_
};

}  // namespace demix
