#pragma once
// Particle-particle contact forces over the half neighbour list: the sweep,
// its SIMD batches (pair_batch.hpp), the threads' row ranges and their
// balance, and the reactions parked for a higher range. The pairs' contact
// histories live beside the pairs in the neighbour list, which carries them
// across rebuilds; this part advances them.
#include <cstdint>
#include <vector>

#include "material/material_table.hpp"
#include "neighbor/neighbor_list.hpp"
#include "sim/range_balance.hpp"
#include "sim/step_stats.hpp"
#include "state/particles.hpp"

namespace demix {

class PairForces {
 public:
  // Starts every particle's force at its weight (weight_mass g; null:
  // its mass) and its torque at zero,
  // then adds every touching pair's contact force and torques, and counts the
  // contacts and the deepest overlap into `stats`. history_dt: the time over
  // which the tangential and rolling springs advance (0: forces only).
  // `step` paces the re-cutting of the threads' ranges.
  void compute(Particles& p, const MaterialTable& materials, NeighborList& nlist, Vec3 gravity,
               const double* weight_mass, double history_dt, int threads, std::int64_t step, StepStats& stats);

 private:
  // A reaction a thread's sweep leaves for a particle of a higher range.
  struct Parked {
    std::int32_t j;
    Vec3 force, torque;
  };
  void cut_ranges(const NeighborList& nlist, std::size_t n, int ranges, std::int64_t step);

  std::vector<std::vector<Parked>> parked_;  // [thread]
  std::vector<std::size_t> bound_;           // row ranges of the threads
  std::uint64_t bound_builds_ = 0;           // list build they were computed for
  std::vector<std::uint32_t> row_cost_;      // cut_ranges' estimate for each row
  std::vector<double> cost_sums_;            // and its sum over each thread's part of the rows
  RangeBalance balance_;                     // the threads' shares of the sweep, by their measured speed
  std::vector<std::size_t> range_contacts_;  // per range: contacts
  std::vector<double> range_max_ratio_;      // and the deepest overlap / radius
};

}  // namespace demix
