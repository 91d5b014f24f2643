#pragma once
// Particle-wall contact forces: the walls themselves (geometry, motion,
// pose, the force on them), each primitive's contact histories, the
// candidate lists (which particles can reach which primitive before the next
// rebuild), and the wall loop's threads: ranges of particles, chunks handed
// out, wall totals summed per block. Mesh walls are a part of their own
// (mesh_wall_forces.hpp) that this one owns and calls for each run after the
// other walls.
#include <cstdint>
#include <functional>
#include <vector>

#include "io/binary_io.hpp"
#include "material/material_table.hpp"
#include "sim/chunk_queue.hpp"
#include "sim/mesh_wall_forces.hpp"
#include "sim/range_balance.hpp"
#include "sim/shape_wall_forces.hpp"
#include "sim/step_stats.hpp"
#include "sim/wall_slots.hpp"
#include "state/particles.hpp"
#include "walls/wall.hpp"

namespace demix {

class WallForces {
 public:
  // A new wall at its pose at `time`, with empty histories for `particles`.
  int add(Wall w, std::size_t particles, double time);
  std::vector<Wall>& walls() { return walls_; }
  const std::vector<Wall>& walls() const { return walls_; }
  void set_motion_tables(std::vector<MotionTable> t) { tables_ = std::move(t); }
  const std::vector<MotionTable>& motion_tables() const { return tables_; }

  // Particles' lifecycle: the histories follow them.
  void add_particle();
  // A compaction, slot by slot (Simulation::particles_compacted spreads the
  // slots over the threads).
  void compact_slot(std::size_t slot, const std::vector<std::int64_t>& old_to_new) {
    slots_[slot].compact(old_to_new);
  }
  // The candidate lists follow a compaction (when the neighbour list does,
  // NeighborList::compact, instead of a rebuild).
  void compact_candidates(const std::vector<std::int64_t>& old_to_new);
  void reorder(const std::vector<std::int64_t>& order, int threads);

  // Every wall's pose from its motion at `time`.
  void refresh_poses(double time);
  // Whether a wall moved more than half the skin near the particles since
  // its candidate lists were built (then they must be built again).
  bool moved_too_far(double skin) const;
  // Whether every active wall has its candidate lists (a wall switched on
  // since the last build has none, and then checks every particle).
  bool lists_complete() const {
    for (std::size_t w = 0; w < walls_.size(); ++w)
      if (walls_[w].active && !has_list(w)) return false;
    return true;
  }
  // Candidate lists from the current positions (at every neighbour-list build).
  // The same lists for any thread count.
  void build_candidates(const Particles& p, double skin, int threads = 1);
  // Whether particles appended to the store can join the lists as they are
  // (every active wall has its lists and has not moved since they were
  // built), and their joining: in slot order, so every list stays ascending.
  bool can_append() const;
  void append_candidates(const Particles& p, std::size_t first_new, double skin);
  // After a checkpoint load: the mesh walls' triangle lists of the saved
  // candidates, from the current positions.
  void restore_after_load(const Particles& p, double skin);

  // Adds every wall contact's force and torque to the particles and sums the
  // walls' totals. With `after_run`, each run of particles is handed to it as
  // soon as its wall forces are complete (the integrator's second half-kick,
  // while the run is in cache); returns whether it did so (not on one thread
  // with a mesh wall, whose forces then come after the loop).
  // Superquadrics (b, shapes) are handled by the shape part after the
  // sphere loop.
  bool compute(Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes, const MaterialTable& materials,
               double history_dt, int threads, std::int64_t step,
               const std::function<void(std::size_t, std::size_t)>* after_run, StepStats& stats);
  // The superquadrics' wall contacts of the current state (the census).
  void shape_census(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                    const MaterialTable& materials, std::vector<ContactRecord>& out) const {
    shapes_.census(walls_, offset_, slots_, p, b, shapes, materials, out);
  }
  const NarrowPhaseTally& shape_tally() const { return shapes_.tally(); }
  std::size_t shape_candidates() const { return shapes_.candidates(); }
  // The threads' ranges of particles of the last compute: range t is
  // cut[t] .. cut[t + 1] - 1.
  const std::vector<std::size_t>& ranges() const { return cut_; }

  // History slots: wall w's primitive (or mesh slot) k is slot offset(w) + k.
  std::size_t offset(std::size_t w) const { return offset_[w]; }
  const WallSlot& slot(std::size_t s) const { return slots_[s]; }
  std::size_t slot_count() const { return slots_.size(); }

  // Exact state for checkpoints (walls, histories, candidate lists).
  void save(BinaryWriter& w) const;
  void load(BinaryReader& r);

 private:
  // One primitive against a run of its candidates.
  struct Part {
    std::size_t wall, primitive, slot;
    const std::int32_t* list;  // ascending candidates, or null: every particle
    std::size_t count;
  };
  struct BlockSum {
    Vec3 force, torque;  // on the wall
  };
  void primitive_run(Particles& p, const MaterialTable& materials, const Part& part, std::size_t from, std::size_t to,
                     double history_dt, BlockSum* sums, std::size_t& contacts, double& max_ratio);
  bool has_list(std::size_t w) const { return w < candidates_valid_.size() && candidates_valid_[w]; }
  static std::pair<std::size_t, std::size_t> run_of(const Part& part, std::size_t lo, std::size_t hi);
  // An empty list is a list (no candidate), not "every particle": its data()
  // may be null, so it points at this instead.
  static constexpr std::int32_t kNoCandidate = 0;

  std::vector<Wall> walls_;
  std::vector<MotionTable> tables_;  // the time tables Table motions refer to by index
  std::vector<std::size_t> offset_;  // [wall]: its first history slot
  std::vector<WallSlot> slots_;      // [primitive or mesh slot]
  std::vector<std::vector<std::int32_t>> candidates_;  // [slot]: particles near it (a mesh: its first slot)
  std::vector<char> candidates_valid_;                  // [wall]: lists valid
  std::vector<Pose> candidate_pose_;                    // [wall]: pose when the lists were built
  std::vector<double> candidate_reach_;                 // [wall]: particles' reach from its reference point
  MeshWallForces mesh_;
  ShapeWallForces shapes_;
  // Particles per block of a wall's total: the total depends on it, not on
  // the thread count, and the threads' ranges are cut between blocks.
  static constexpr std::size_t kBlock = 256;
  // Particles per run of the wall loop: each primitive's candidates among
  // them, then their second half-kick. Each run of each primitive ends in a
  // partly filled group of lanes: runs of 512 spent 1.7 % more of the
  // dense-bed run in the wall loop than runs of 2048.
  static constexpr std::size_t kRun = 2048;
  std::vector<std::size_t> cut_;  // the threads' ranges of particles
  RangeBalance balance_;          // and their fractions, by the threads' measured speeds
  ChunkQueue chunks_;             // the ranges' runs, taken by whichever thread is free
  std::vector<Part> parts_;
  std::vector<std::vector<std::int32_t>> chunk_lists_;  // [chunk * primitives + primitive]: a list build's share
  std::vector<double> chunk_reach_;                     // a list build's farthest reach, per chunk of particles
  std::vector<Part> meshes_;  // the active mesh walls (primitive 0; slot: the first of theirs)
  std::vector<std::vector<MeshWallRecord>> mesh_records_;  // [block at which a run starts]
  std::vector<double> range_mesh_seconds_;                 // [range]: its time in mesh runs
  std::vector<BlockSum> block_sums_;  // [part * blocks + block]
  std::vector<std::size_t> range_contacts_;  // per range: contacts
  std::vector<double> range_max_ratio_;      // and the deepest overlap / radius
};

}  // namespace demix
