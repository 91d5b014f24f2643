// Particle-particle forces over the half neighbour list.
//
// Every particle sums its pair contributions in one canonical order: first
// its own row (pairs (i, j), j > i, by ascending j), then the pairs where it
// is the second member, by descending first member. A sweep over the rows
// from last to first produces exactly that order.
//
// With several threads the rows are cut into contiguous ranges holding equal
// numbers of pairs, one per thread, and each thread sweeps its range from last
// to first. A reaction on a particle of the same range is added at once; one on
// a particle of a higher range (few, since particles are numbered along space)
// is parked in the thread's list, in sweep order. After the sweep the lists
// are applied from the highest range down to the lowest. Every particle thus
// receives the same additions in the same order as in the one-thread sweep:
// forces are the same to the last bit for any number of threads, without
// atomics.
#include <algorithm>

#include "core/parallel.hpp"
#include "sim/pair_kernel.hpp"
#include "sim/simulation.hpp"

namespace demix {

void Simulation::particle_forces(double history_dt) {
  Particles& p = particles_;
  const auto& rs = nlist_.row_start();
  const auto& col = nlist_.col();
  auto& hist = nlist_.history();
  auto& touching = nlist_.touching();
  const std::size_t n = p.size();
  const int ranges = threads_ > 1 && n > 1000 ? threads_ : 1;

  // Range boundaries by pair count.
  std::vector<std::size_t> bound(ranges + 1, n);
  bound[0] = 0;
  const double total = rs.empty() ? 0.0 : static_cast<double>(rs.back());
  for (int t = 1; t < ranges; ++t) {
    const auto target = static_cast<std::int32_t>(total * t / ranges);
    bound[t] = static_cast<std::size_t>(std::lower_bound(rs.begin(), rs.end() - 1, target) - rs.begin());
    bound[t] = std::max(bound[t], bound[t - 1]);
  }
  parked_.resize(ranges);
  std::vector<std::size_t> contacts(ranges, 0);
  std::vector<double> max_ratio(ranges, 0.0);

  parallel_for(ranges, static_cast<std::size_t>(ranges), [&](std::size_t t) {
    auto& parked = parked_[t];
    parked.clear();
    const std::size_t lo = bound[t], hi = bound[t + 1];
    std::size_t count = 0;
    double ratio_max = 0;
    for (std::size_t i = hi; i-- > lo;) {
      for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) {
        const std::size_t j = static_cast<std::size_t>(col[k]);
        ContactResult c;
        double ratio;
        if (!pair_contact(p, materials_, i, j, hist[k], touching[k], history_dt, c, ratio)) continue;
        p.force[i] += c.force;
        p.torque[i] += c.torque_i;
        if (j < hi) {
          p.force[j] -= c.force;
          p.torque[j] += c.torque_j;
        } else {
          parked.push_back({static_cast<std::int32_t>(j), c.force, c.torque_j});
        }
        ++count;
        ratio_max = std::max(ratio_max, ratio);
      }
    }
    contacts[t] = count;
    max_ratio[t] = ratio_max;
  });
  for (int t = ranges - 1; t-- > 0;)
    for (const Parked& q : parked_[t]) {
      p.force[q.j] -= q.force;
      p.torque[q.j] += q.torque;
    }
  std::size_t all = 0;
  for (int t = 0; t < ranges; ++t) {
    all += contacts[t];
    stats_.max_overlap_ratio = std::max(stats_.max_overlap_ratio, max_ratio[t]);
  }
  stats_.particle_contacts = all;
}

}  // namespace demix
