// Particle-particle forces over the half neighbour list.
//
// Serial: each pair adds its force to i and subtracts it from j as it goes.
// Threaded: the pairs are evaluated in parallel into a per-pair buffer, then
// each particle sums, in parallel, first the pairs where it is the second
// member (by ascending first member), then its own row (by ascending partner).
// That is exactly the order in which the serial loop reaches it, so forces
// are the same to the last bit for any number of threads.
#include <algorithm>

#include "sim/pair_kernel.hpp"
#include "sim/simulation.hpp"

namespace demix {

void Simulation::particle_forces(double history_dt) {
  Particles& p = particles_;
  const auto& rs = nlist_.row_start();
  const auto& col = nlist_.col();
  auto& hist = nlist_.history();
  auto& touching = nlist_.touching();
  std::size_t contacts = 0;
  double max_ratio = 0;
  for (std::size_t i = 0; i + 1 < rs.size(); ++i) {
    for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(col[k]);
      ContactResult c;
      double ratio;
      if (!pair_contact(p, materials_, i, j, hist[k], touching[k], history_dt, c, ratio)) continue;
      p.force[i] += c.force;
      p.force[j] -= c.force;
      p.torque[i] += c.torque_i;
      p.torque[j] += c.torque_j;
      ++contacts;
      max_ratio = std::max(max_ratio, ratio);
    }
  }
  stats_.particle_contacts = contacts;
  stats_.max_overlap_ratio = std::max(stats_.max_overlap_ratio, max_ratio);
}

void Simulation::particle_forces_threaded(double history_dt) {
  Particles& p = particles_;
  const auto& rs = nlist_.row_start();
  const auto& col = nlist_.col();
  auto& hist = nlist_.history();
  auto& touching = nlist_.touching();
  const auto& rev_start = nlist_.rev_start();
  const auto& rev_pair = nlist_.rev_pair();
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  pair_result_.resize(col.size());
  std::size_t contacts = 0;
  double max_ratio = 0;
#pragma omp parallel num_threads(threads_)
  {
#pragma omp for schedule(dynamic, 512) reduction(+ : contacts) reduction(max : max_ratio)
    for (std::int64_t i = 0; i < n; ++i)
      for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) {
        double ratio;
        if (pair_contact(p, materials_, static_cast<std::size_t>(i), static_cast<std::size_t>(col[k]), hist[k],
                         touching[k], history_dt, pair_result_[k], ratio)) {
          ++contacts;
          max_ratio = std::max(max_ratio, ratio);
        }
      }
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      Vec3 f = gravity_ * p.mass[i];
      Vec3 t{};
      for (std::int32_t r = rev_start[i]; r < rev_start[i + 1]; ++r) {
        const std::int32_t k = rev_pair[r];
        if (!touching[k]) continue;
        f -= pair_result_[k].force;
        t += pair_result_[k].torque_j;
      }
      for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) {
        if (!touching[k]) continue;
        f += pair_result_[k].force;
        t += pair_result_[k].torque_i;
      }
      p.force[i] = f;
      p.torque[i] = t;
    }
  }
  stats_.particle_contacts = contacts;
  stats_.max_overlap_ratio = std::max(stats_.max_overlap_ratio, max_ratio);
}

}  // namespace demix
