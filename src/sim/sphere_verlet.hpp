#pragma once
// The integrator of free spheres: velocity Verlet, LAMMPS/LIGGGHTS's
// `nve/sphere`, second order in dt. One step is
//   first_half:  v += dt/2 F/m, omega += dt/2 T/I, x += dt v   (old forces)
//   ... the forces at the new positions ...
//   second_half: v += dt/2 F/m, omega += dt/2 T/I              (new forces)
// The first half also applies the neighbour list's rebuild rule to each
// particle as it moves it. The second half runs over ranges of particles, so
// the wall loop can give it to each run of particles while they are in cache
// (wall_forces.cpp).
//
// It owns what only the kicks need: dt/2 over mass and over moment of
// inertia per particle and component, and its thread shares of the drift. A
// rigid-body integrator stands beside it for the bodies' own state.
#include <cstdint>
#include <vector>

#include "neighbor/neighbor_list.hpp"
#include "sim/chunk_queue.hpp"
#include "sim/domain.hpp"
#include "sim/range_balance.hpp"
#include "state/particles.hpp"

namespace demix {

class SphereVerlet {
 public:
  // Particles per flag of free_blocks_.
  static constexpr std::size_t kBlock = 64;
  // Particles were added, removed, renumbered or loaded: the kept quotients
  // no longer match their slots.
  void particles_changed() { stale_ = true; }
  // Free spheres were appended at the end of the store (an insertion): the
  // kept quotients of the others still hold, and refresh adds theirs.
  void particles_appended() {}
  // dt/2 over mass and over inertia, once per component, when stale or dt changed.
  void refresh(const Particles& p, double dt);
  // Half-kick with the forces of the last step, then drift, on `threads`
  // threads (`step`: the step's number, which paces the re-balancing). Returns
  // whether a particle moved more than half the skin since the list was built
  // (false when the list does not cover the particles: the caller rebuilds then).
  // With a box (the domain's), also notes whether a free particle is now
  // outside it (spheres_left).
  bool first_half(Particles& p, const NeighborList& nlist, double dt, int threads, std::int64_t step,
                  const Box* box = nullptr);
  // After first_half with a box: some free particle may be outside it (a
  // rigid body's, in a run with free ones, may also have set it).
  bool spheres_left() const { return left_; }
  // Half-kick with the new forces of particles begin .. end-1.
  void second_half(Particles& p, std::size_t begin, std::size_t end) const;

 private:
  // dt/2 over mass and over moment of inertia, per particle and component
  // (3 n each).
  std::vector<double> lin_, ang_;
  // Per block of kBlock particles: it holds a free one (not a rigid body's).
  // Empty when every particle is free.
  std::vector<char> free_blocks_;
  const char* free_blocks() const { return free_blocks_.empty() ? nullptr : free_blocks_.data(); }
  double half_ = 0;
  bool stale_ = true;
  bool left_ = true;
  std::vector<char> moved_;       // per thread share of the drift: a particle moved too far
  std::vector<std::size_t> cut_;  // the threads' shares of the drift: particles cut[t] .. cut[t + 1] - 1
  RangeBalance balance_;          // and their fractions, by the threads' measured speed there
  ChunkQueue chunks_;             // the shares' chunks, taken by whichever thread is free
};

}  // namespace demix
