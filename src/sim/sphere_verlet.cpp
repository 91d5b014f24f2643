#include "sim/sphere_verlet.hpp"

#include <algorithm>

#include "core/parallel.hpp"

namespace demix {
namespace {

// A half-kick over particles begin .. end-1 and, with Drift, the drift after
// it; on the doubles of the vectors and with every array and constant a
// parameter: then the compiler vectorises the loop (a Vec3 copy is an
// aggregate it does not put into vector registers, and a value reached through
// a reference or a member is reloaded every iteration). Distinct arrays:
// __restrict spares run-time overlap checks. lin and ang are dt/2 over mass
// and over moment of inertia, once per component (refresh): the kick then
// walks every array alike, where one factor per particle made the compiler
// shuffle the vectors' components apart and back (the drift's share of the
// dense-bed profile: 8.0 % against 5.5 %). The rule on moved particles goes
// over each run of particles again while it is in cache.
// With Check, also finds whether a particle moved more than sqrt(limit2)
// from its place at_build (bit 0 of the answer); with Bounds, whether one is
// now outside the box lo_hi (lo x, y, z, hi x, y, z; bit 1): the domain's
// removal then looks for it, where it scanned every particle every step (2 %
// of the drum benchmark's run).
// free_blocks (null: every particle is free) flags the blocks of
// SphereVerlet::kBlock particles that hold a free one: a run without one is
// skipped, for a rigid body's particles move with their body and the kick has
// nothing to do there (its zero factors would leave the velocities as they
// are, and the body places its particles over the drift; its own first half
// applies the rebuild rule to them). The settled 10,000-clump bed of
// bench/clumps, 2,000 steps on one thread: 3.26 s where it took 3.71.
template <bool Drift, bool Check, bool Bounds>
int kick(std::size_t begin, std::size_t end, double* __restrict x, double* __restrict v, double* __restrict omega,
         const double* __restrict force, const double* __restrict torque, const double* __restrict lin,
         const double* __restrict ang, const double dt, const double* __restrict at_build, const double limit2,
         const char* __restrict free_blocks, const double* __restrict lo_hi) {
  static_assert(Drift || (!Check && !Bounds), "the rules are checked on drifted positions");
  int moved = 0, left = 0;
  constexpr std::size_t kRun = 256;
  constexpr std::size_t kBlock = SphereVerlet::kBlock;
  for (std::size_t r = begin; r < end; r += kRun) {
    const std::size_t r_end = std::min(end, r + kRun);
    if (free_blocks) {
      bool any = false;
      for (std::size_t b = r / kBlock; b <= (r_end - 1) / kBlock; ++b) any |= free_blocks[b] != 0;
      if (!any) continue;
    }
    for (std::size_t c = 3 * r; c < 3 * r_end; ++c) {
      v[c] += force[c] * lin[c];
      omega[c] += torque[c] * ang[c];
      if constexpr (Drift) x[c] += v[c] * dt;
    }
    if constexpr (Check) {
      for (std::size_t i = r; i < r_end; ++i) {
        const std::size_t c = 3 * i;
        const double dx = x[c] - at_build[c], dy = x[c + 1] - at_build[c + 1], dz = x[c + 2] - at_build[c + 2];
        moved |= dx * dx + dy * dy + dz * dz > limit2;
      }
    }
    if constexpr (Bounds) {
      // As Box::contains, so that a NaN position counts as outside.
      const double lx = lo_hi[0], ly = lo_hi[1], lz = lo_hi[2], hx = lo_hi[3], hy = lo_hi[4], hz = lo_hi[5];
      for (std::size_t i = r; i < r_end; ++i) {
        const std::size_t c = 3 * i;
        const int in =
            (x[c] >= lx) & (x[c] <= hx) & (x[c + 1] >= ly) & (x[c + 1] <= hy) & (x[c + 2] >= lz) & (x[c + 2] <= hz);
        left |= in ^ 1;
      }
    }
  }
  return moved | (left << 1);
}
static_assert(sizeof(Vec3) == 3 * sizeof(double), "kick walks the vectors' doubles");

}  // namespace

// dt/2 over each particle's mass and moment of inertia, three times over
// (once per component, see kick). The same quotients every step while the
// particles, their order and dt stay: kept, they spare the kicks two divisions
// per particle, which were their cost (dense-bed benchmark: the drift's share
// of the profile went from 9.9 to 6.5 %).
void SphereVerlet::refresh(const Particles& p, double dt) {
  const std::size_t n = p.size();
  const double half = 0.5 * dt;
  if (!stale_ && half_ == half && lin_.size() == 3 * n) return;
  // Spheres appended since: only theirs (a pour adds a batch every step, and
  // all n quotients each time were 3 % of the pour benchmark).
  bool keep = !stale_ && half_ == half && lin_.size() < 3 * n;
  for (std::size_t i = lin_.size() / 3; keep && i < n; ++i) keep = p.body[i] < 0;
  const std::size_t from = keep ? lin_.size() / 3 : 0;
  lin_.resize(3 * n);
  ang_.resize(3 * n);
  if (!keep)
    free_blocks_.assign((n + kBlock - 1) / kBlock, 0);
  else if (!free_blocks_.empty())
    free_blocks_.resize((n + kBlock - 1) / kBlock, 0);
  bool all_free = keep ? free_blocks_.empty() : true;
  for (std::size_t i = from; i < n; ++i) {
    // A rigid body's particles move with their body (rigid_body_verlet.hpp):
    // zero factors leave them to it, and runs of them are skipped.
    const bool free = p.body[i] < 0;
    lin_[3 * i] = lin_[3 * i + 1] = lin_[3 * i + 2] = free ? half / p.mass[i] : 0.0;
    ang_[3 * i] = ang_[3 * i + 1] = ang_[3 * i + 2] = free ? half / p.inertia[i] : 0.0;
    if (!free_blocks_.empty()) free_blocks_[i / kBlock] |= static_cast<char>(free);
    all_free = all_free && free;
  }
  if (all_free) free_blocks_.clear();
  half_ = half;
  stale_ = false;
}

// The drift also applies the neighbour list's rebuild rule to each particle
// it moves: one pass over the positions instead of two. The answer is an OR
// over the threads' shares, so it does not depend on the split. The shares
// are of particles, set by each thread's measured speed here (as for the pair
// sweep, range_balance.hpp): the same number of particles took one thread of
// the benchmark machine 1.45 times as long as the other. A thread done with
// its share takes chunks of the others' (chunk_queue.hpp).
bool SphereVerlet::first_half(Particles& p, const NeighborList& nlist, double dt, int threads, std::int64_t step,
                              const Box* box) {
  const std::size_t n = p.size();
  refresh(p, dt);
  const bool check = nlist.covers(p);
  const double lo_hi[6] = {box ? box->lo.x : 0, box ? box->lo.y : 0, box ? box->lo.z : 0,
                           box ? box->hi.x : 0, box ? box->hi.y : 0, box ? box->hi.z : 0};
  const int shares = n >= kThreadedScanFrom ? std::max(threads, 1) : 1;
  if (step % 50 == 0) balance_.update();
  balance_.cut(shares, n, 64, cut_);  // at multiples of 64: whole vectors
  moved_.assign(shares, 0);
  constexpr std::size_t kDriftChunk = 512;  // a few microseconds of the dense bed's drift
  if (shares > 1) chunks_.reset(cut_, kDriftChunk);
  parallel_for(shares, static_cast<std::size_t>(shares), [&](std::size_t s) {
    const auto start = RangeBalance::Clock::now();
    const auto run = check ? (box ? kick<true, true, true> : kick<true, true, false>)
                           : (box ? kick<true, false, true> : kick<true, false, false>);
    auto drift = [&](std::size_t begin, std::size_t end) {
      return run(begin, end, &p.x.data()->x, &p.v.data()->x, &p.omega.data()->x, &p.force.data()->x,
                 &p.torque.data()->x, lin_.data(), ang_.data(), dt, check ? &nlist.positions_at_build()->x : nullptr,
                 nlist.moved_limit2(), free_blocks(), lo_hi);
    };
    if (shares == 1) {
      moved_[s] = static_cast<char>(drift(0, n));
      return;
    }
    int moved = 0;
    std::size_t begin, end, done = 0;
    while (chunks_.next(s, begin, end)) {
      moved |= drift(begin, end);
      done += end - begin;
    }
    moved_[s] = static_cast<char>(moved);
    balance_.record(static_cast<int>(s), std::chrono::duration<double>(RangeBalance::Clock::now() - start).count(),
                    static_cast<double>(done) / static_cast<double>(n));
  });
  int any = 0;
  for (char m : moved_) any |= m;
  left_ = (any & 2) != 0;
  return (any & 1) != 0;
}

void SphereVerlet::second_half(Particles& p, std::size_t begin, std::size_t end) const {
  kick<false, false, false>(begin, end, nullptr, &p.v.data()->x, &p.omega.data()->x, &p.force.data()->x,
                            &p.torque.data()->x, lin_.data(), ang_.data(), half_, nullptr, 0, free_blocks(), nullptr);
}

}  // namespace demix
