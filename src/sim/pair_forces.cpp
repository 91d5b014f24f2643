// Particle-particle forces over the half neighbour list.
//
// Every particle sums its pair contributions in one canonical order: first
// its own row (pairs (i, j), j > i, by descending j), then the pairs where it
// is the second member, by descending first member. One walk over the pairs
// from the last to the first (the rows are stored one after the other, each
// by ascending j) produces exactly that order. The walk is one loop over the
// pairs, each pair's first member read from the list (NeighborList::first):
// a loop over the rows with an inner loop over each row's pairs ended every
// row with a mispredicted branch, the rows' lengths being irregular (on the
// dense bed, the single loop ran the whole run 16 % faster).
//
// With several threads the rows are cut into contiguous ranges, one per
// thread, of shares of estimated cost set by each thread's measured speed
// (range_balance.hpp), and each thread walks its range's pairs from last
// to first. A reaction on a particle of the same range is added at once; one on
// a particle of a higher range (few, since particles are numbered along space)
// is parked in the thread's list, in sweep order. After the sweep the lists
// are applied from the highest range down to the lowest. Every particle thus
// receives the same additions in the same order as in the one-thread sweep:
// forces are the same to the last bit for any number of threads, without
// atomics.
//
// Within a range, the touching pairs are staged in a PairBatch in sweep order
// and their contact law evaluated on SIMD lanes (pair_batch.hpp); the results
// are then added in that same order.
#include "sim/pair_forces.hpp"

#include <algorithm>

#include "core/parallel.hpp"
#include "sim/pair_batch.hpp"

namespace demix {

// Range boundaries by estimated cost, in units of one pair's distance check:
// kRowCost per row, and kContactCost for each pair that touched at the last
// step (its contact law). Both were set by timing each thread's share of the
// sweep on the dense bed (with pairs alone the shares were 14 % apart); the
// threads' measured speeds correct what the estimate misses. Any boundaries
// give the same results.
// Recomputed every 50 steps and after a rebuild: the load changes slowly,
// and the serial scan would otherwise idle the other threads each step. The
// shares of cost come from the threads' measured speeds (range_balance.hpp).
void PairForces::cut_ranges(const NeighborList& nlist, std::size_t n, int ranges, std::int64_t step) {
  const auto& rs = nlist.row_start();
  constexpr std::uint32_t kRowCost = 4, kContactCost = 3;
  const std::uint8_t* touched = nlist.touching().data();
  const bool same_build = bound_.size() == static_cast<std::size_t>(ranges) + 1 && bound_builds_ == nlist.builds();
  // Particles appended since (a pour's batch, NeighborList::append): the
  // last range takes them until the next recomputation, which would otherwise
  // scan every row at every step of a pour, alone on one thread. Particles
  // removed (a silo's outflow, NeighborList::compact): the ranges end at the
  // last row, which shifts them by the few rows gone.
  if (same_build && step % 50 != 0 && bound_.back() != n) {
    if (bound_.back() < n) {
      bound_.back() = n;
    } else {
      for (std::size_t& b : bound_) b = std::min(b, n);
    }
  }
  if (bound_.size() != static_cast<std::size_t>(ranges) + 1 || bound_.back() != n || bound_builds_ != nlist.builds() ||
      step % 50 == 0) {
    bound_.assign(ranges + 1, n);
    bound_[0] = 0;
    bound_builds_ = nlist.builds();
    if (ranges > 1) {
      balance_.update();
      const std::vector<double>& share = balance_.shares(ranges);
      // Each row's cost on the threads (a scan of every pair's touching flag,
      // which alone kept the other thread idle); integers, so their sums do
      // not depend on the order they are taken in.
      row_cost_.resize(n);
      cost_sums_.assign(ranges, 0.0);
      parallel_for(ranges, static_cast<std::size_t>(ranges), [&](std::size_t t) {
        std::uint64_t sum = 0;
        for (std::size_t i = n * t / ranges; i < n * (t + 1) / ranges; ++i) {
          std::uint32_t contacts_in_row = 0;
          for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) contacts_in_row += touched[k];
          row_cost_[i] = kRowCost + static_cast<std::uint32_t>(rs[i + 1] - rs[i]) + kContactCost * contacts_in_row;
          sum += row_cost_[i];
        }
        cost_sums_[t] = static_cast<double>(sum);
      });
      double total = 0;
      for (double s : cost_sums_) total += s;
      double sum = 0, cut = total * share[0];
      int t = 1;
      for (std::size_t i = 0; i < n && t < ranges; ++i) {
        sum += row_cost_[i];
        while (t < ranges && sum >= cut) {
          bound_[t] = i + 1;
          cut += total * share[t++];
        }
      }
    }
  }
}

void PairForces::compute(Particles& p, const MaterialTable& materials, NeighborList& nlist, Vec3 gravity,
                         const double* weight_mass, double history_dt, int threads, std::int64_t step,
                         StepStats& stats) {
  const auto& rs = nlist.row_start();
  const auto& col = nlist.col();
  Vec3* tangential = nlist.tangential().data();
  Vec3* rolling = nlist.rolling().data();
  auto& touching = nlist.touching();
  const std::size_t n = p.size();
  const int ranges = threads > 1 && n >= kThreadedSweepFrom ? threads : 1;
  cut_ranges(nlist, n, ranges, step);
  const std::vector<std::size_t>& bound = bound_;
  parked_.resize(ranges);

  std::vector<std::size_t>& contacts = range_contacts_;
  std::vector<double>& max_ratio = range_max_ratio_;
  contacts.assign(ranges, 0);
  max_ratio.assign(ranges, 0.0);

  if (ranges > 1) balance_.shares(ranges);
  parallel_for(ranges, static_cast<std::size_t>(ranges), [&](std::size_t t) {
    const auto start = RangeBalance::Clock::now();
    auto& parked = parked_[t];
    parked.clear();
    const std::size_t lo = bound[t], hi = bound[t + 1];
    std::size_t count = 0;
    Vec3* force = p.force.data();
    Vec3* torque = p.torque.data();
    const double* mass = weight_mass ? weight_mass : p.mass.data();
    PairBatch batch(p, materials, tangential, rolling, history_dt);
    auto apply = [&](std::size_t staged) {
      batch.set_size(staged);
      batch.evaluate();
      for (std::size_t c = 0; c < staged; ++c) {
        const auto i = static_cast<std::size_t>(batch.i(c)), j = static_cast<std::size_t>(batch.j(c));
        const Vec3 f = batch.force(c);
        force[i] += f;
        torque[i] += batch.torque_i(c);
        if (j < hi) {
          force[j] -= f;
          torque[j] += batch.torque_j(c);
        } else {
          parked.push_back({static_cast<std::int32_t>(j), f, batch.torque_j(c)});
        }
      }
      count += staged;
    };
    // Everything the loop reads is a local here, not a reference into the
    // closure: the stores to `live` are char stores, which may alias any
    // object, so through the closure every pointer and the row's end would be
    // reloaded from memory after each one (3 % of a dense-bed run).
    const Vec3* const x = p.x.data();
    const double* const radius = p.radius.data();
    const std::int32_t* const row = rs.data();
    const std::int32_t* const column = col.data();
    const std::int32_t* const first = nlist.first().data();
    std::uint8_t* const live = touching.data();
    Vec3* const tangent_history = tangential;
    Vec3* const rolling_history = rolling;
    std::int32_t* si = batch.slots_i();
    std::int32_t* sj = batch.slots_j();
    std::int32_t* sk = batch.slots_k();
    std::size_t staged = 0;
    // Every particle of the range starts at its weight: nothing is added to
    // it before the walk (reactions on it from lower ranges are parked).
    for (std::size_t i = lo; i < hi; ++i) {
      force[i] = gravity * mass[i];
      torque[i] = {};
    }
    // Stage the touching pairs without a branch on touching (it is as likely
    // as not, so a branch would be mispredicted half the time), in stretches
    // too short to fill the batch, so that no pair tests the batch's room.
    const std::int32_t k_lo = row[lo];
    for (std::int32_t k = row[hi]; k > k_lo;) {
      const std::int32_t stretch_end = std::max(k_lo, k - static_cast<std::int32_t>(PairBatch::kCapacity - staged));
      for (; k > stretch_end;) {
        --k;
        const std::int32_t i = first[k], j = column[k];
        const double rsum = radius[i] + radius[j];
        const bool in = norm2(x[i] - x[j]) < rsum * rsum;
        __builtin_prefetch(&tangent_history[k], 1);  // read by the batch soon: 4 % on the dense bed
        si[staged] = i;
        sj[staged] = j;
        sk[staged] = k;
        staged += in;
        const std::uint8_t was = live[k];
        live[k] = in;
        if (was > static_cast<std::uint8_t>(in)) {  // ended: forget its history
          tangent_history[k] = {};
          rolling_history[k] = {};
        }
      }
      if (staged == PairBatch::kCapacity) {
        apply(staged);
        staged = 0;
      }
    }
    apply(staged);
    contacts[t] = count;
    max_ratio[t] = batch.max_overlap_ratio();
    if (ranges > 1) balance_.record_since(static_cast<int>(t), start);
  });
  // The parked reactions, highest range first. Every target lies above the
  // first range; on the threads each takes a stretch of the targets and goes
  // through all the lists in that order, applying those in its stretch, so
  // every particle receives them in the one-thread order. Alone, on the
  // silo benchmark's 12,000 spheres, they kept the other thread idle for
  // 8 us a step.
  std::size_t parked = 0;
  for (int t = 0; t + 1 < ranges; ++t) parked += parked_[t].size();
  const std::size_t first_target = bound[1];
  for_chunks(threads, n - first_target, chunk_count(threads, parked, kThreadedScanFrom),
             [&](std::size_t, std::size_t from, std::size_t to) {
               const std::size_t lo = first_target + from, hi = first_target + to;
               for (int t = ranges - 1; t-- > 0;)
                 for (const Parked& q : parked_[t]) {
                   const auto j = static_cast<std::size_t>(q.j);
                   if (j < lo || j >= hi) continue;
                   p.force[j] -= q.force;
                   p.torque[j] += q.torque;
                 }
             });
  std::size_t all = 0;
  for (int t = 0; t < ranges; ++t) {
    all += contacts[t];
    stats.max_overlap_ratio = std::max(stats.max_overlap_ratio, max_ratio[t]);
  }
  stats.particle_contacts = all;
}

}  // namespace demix
