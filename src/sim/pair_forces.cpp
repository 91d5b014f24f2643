// Particle-particle forces over the half neighbour list.
//
// Every particle sums its pair contributions in one canonical order: first
// its own row (pairs (i, j), j > i, by ascending j), then the pairs where it
// is the second member (by descending first member). The serial loop gets
// that order for free by walking the rows from the last to the first. The
// threaded loop evaluates rows in parallel, adds each row's forces to its own
// particle directly and parks the reactions on the second members in a
// per-pair buffer; a second parallel pass adds the parked reactions in the
// same descending order. So forces are the same to the last bit for any
// number of threads, with no atomics.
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
  for (std::size_t i = rs.empty() ? 0 : rs.size() - 1; i-- > 0;) {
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
  reaction_force_.resize(col.size());
  reaction_torque_.resize(col.size());
  std::size_t contacts = 0;
  double max_ratio = 0;
#pragma omp parallel num_threads(threads_)
  {
#pragma omp for schedule(dynamic, 256) reduction(+ : contacts) reduction(max : max_ratio)
    for (std::int64_t i = 0; i < n; ++i) {
      Vec3 f = gravity_ * p.mass[i];
      Vec3 t{};
      for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) {
        ContactResult c;
        double ratio;
        if (!pair_contact(p, materials_, static_cast<std::size_t>(i), static_cast<std::size_t>(col[k]), hist[k],
                          touching[k], history_dt, c, ratio))
          continue;
        f += c.force;
        t += c.torque_i;
        reaction_force_[k] = c.force;
        reaction_torque_[k] = c.torque_j;
        ++contacts;
        max_ratio = std::max(max_ratio, ratio);
      }
      p.force[i] = f;
      p.torque[i] = t;
    }
#pragma omp for schedule(static)
    for (std::int64_t j = 0; j < n; ++j) {
      Vec3 f = p.force[j];
      Vec3 t = p.torque[j];
      for (std::int32_t r = rev_start[j + 1]; r-- > rev_start[j];) {
        const std::int32_t k = rev_pair[r];
        if (!touching[k]) continue;
        f -= reaction_force_[k];
        t += reaction_torque_[k];
      }
      p.force[j] = f;
      p.torque[j] = t;
    }
  }
  stats_.particle_contacts = contacts;
  stats_.max_overlap_ratio = std::max(stats_.max_overlap_ratio, max_ratio);
}

}  // namespace demix
