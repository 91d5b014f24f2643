#pragma once
// The simulation object: owns particles, materials, walls and the neighbour
// list, and advances them one velocity-Verlet step at a time. It knows nothing
// about scenario files, stages or output; those drive it from outside.
//
// One step (see ARCHITECTURE.md):
//   1. half-kick velocities and spins with the old forces, drift positions;
//   2. remove particles that left the domain;
//   3. refresh wall poses for the new time;
//   4. rebuild the neighbour list if a particle moved more than half the skin;
//   5. compute particle-particle and particle-wall contact forces, add gravity;
//   6. half-kick with the new forces.
#include <cstdint>
#include <optional>
#include <vector>

#include "measure/snapshot.hpp"
#include "material/material_table.hpp"
#include "neighbor/neighbor_list.hpp"
#include "sim/chunk_queue.hpp"
#include "sim/range_balance.hpp"
#include "state/particles.hpp"
#include "walls/wall.hpp"

namespace demix {

struct Box {
  Vec3 lo, hi;
  bool contains(const Vec3& x) const {
    return x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
  }
};

struct StepStats {
  std::size_t particle_contacts = 0;
  std::size_t wall_contacts = 0;
  double max_overlap_ratio = 0;  // largest overlap / smaller radius this step
};

class Simulation {
 public:
  Simulation() = default;

  // Set-up.
  MaterialTable& materials() { return materials_; }
  const MaterialTable& materials() const { return materials_; }
  void set_time_step(double dt) { dt_ = dt; }
  void set_gravity(Vec3 g) { gravity_ = g; }
  void set_domain(std::optional<Box> b) { domain_ = b; }
  void set_skin(double s) { nlist_.set_skin(s); }
  // Threads for the force loops and integration. Results are the same to the
  // last bit for any thread count: every particle sums its contributions in
  // the same order (see pair_forces.cpp).
  void set_threads(int n) { threads_ = n < 1 ? 1 : n; }
  int threads() const { return threads_; }
  int add_wall(Wall w);
  // Time tables that Table motions refer to by index (from the scenario).
  void set_motion_tables(std::vector<MotionTable> t) { motion_tables_ = std::move(t); }
  const std::vector<MotionTable>& motion_tables() const { return motion_tables_; }
  // density < 0: the species' density; id < 0: the next free id.
  std::size_t add_particle(int species, double radius, Vec3 x, Vec3 v = {}, double density = -1,
                           std::int64_t id = -1);

  // Advancing.
  void step();
  // Forces for the current state without moving anything (at the start, or
  // after particles were inserted). Contact histories are not advanced, so
  // calling it again at the same instant changes nothing.
  void compute_forces() { compute_forces(0.0); }

  // State.
  const Particles& particles() const { return particles_; }
  Particles& particles() { return particles_; }
  std::vector<Wall>& walls() { return walls_; }
  const std::vector<Wall>& walls() const { return walls_; }
  int find_wall(const std::string& name) const;
  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  double time_step() const { return dt_; }
  Vec3 gravity() const { return gravity_; }
  const StepStats& stats() const { return stats_; }
  std::size_t lost_particles() const { return lost_; }
  // Particles removed by the last step (they left the domain).
  struct Removed {
    std::int64_t id;
    Vec3 x;
  };
  const std::vector<Removed>& last_removed() const { return last_removed_; }
  const NeighborList& neighbors() const { return nlist_; }
  // Contact history of primitive k of wall w, per particle (tests, diagnostics).
  const std::vector<ContactHistory>& wall_history(std::size_t w, std::size_t k) const {
    return wall_hist_[wall_prim_offset_[w] + k];
  }

  // Exact state for checkpoints (materials and settings come from the
  // scenario and are not saved): a restored simulation continues bit for bit.
  void save_state(BinaryWriter& w) const;  // simulation_state.cpp
  void load_state(BinaryReader& r);

  double kinetic_energy() const;  // translational + rotational, J
  Vec3 momentum() const;
  // Smallest Rayleigh time over all particles (0 when empty).
  double rayleigh_time_step() const;
  // Every contact of the current state with its normal force, re-evaluated
  // without touching the run (contact_census.cpp).
  void contact_census(std::vector<ContactRecord>& out) const;

  // Called when particles are added from outside (insertion): the neighbour
  // list is rebuilt before the next force computation.
  void particles_changed();
  // Called when walls were switched on or off or given a new motion.
  void walls_changed() { nlist_.invalidate(); }

 private:
  // history_dt: the time over which tangential and rolling springs advance
  // (dt inside a step, 0 when forces are only recomputed).
  // moved: whether a particle moved more than half the skin since the list
  // was built, when the caller knows (the step's drift checks it); otherwise
  // the neighbour list scans the positions.
  // finish_step: also the step's second half-kick (inside the wall loop, see
  // wall_forces).
  void compute_forces(double history_dt, std::optional<bool> moved = std::nullopt, bool finish_step = false);
  void refresh_wall_poses();
  // Renumber particles along cells of a grid so that neighbours in space are
  // neighbours in memory (see simulation.cpp).
  void sort_spatially();
  void remove_escaped();
  void refresh_kick_factors();
  void second_half_kick(std::size_t begin, std::size_t end);  // particles begin .. end-1
  void particle_forces(double history_dt);           // pair_forces.cpp
  // With kick, also the second half-kick; returns whether it gave it.
  bool wall_forces(double history_dt, bool kick);    // wall_forces.cpp
  // One primitive against a run of its candidates (wall_forces.cpp).
  struct WallPart {
    std::size_t wall, primitive, slot;
    const std::int32_t* list;  // ascending candidates, or null: every particle
    std::size_t count;
  };
  struct WallBlockSum {
    Vec3 force, torque;  // on the wall
  };
  void primitive_run(const WallPart& part, std::size_t from, std::size_t to, double history_dt, WallBlockSum* sums,
                     std::size_t& contacts, double& max_ratio);
  void build_wall_candidates();                      // wall_forces.cpp
  void collect_mesh_triangles(std::size_t w, double margin, bool make_list);  // wall_forces.cpp
  void mesh_wall_forces(std::size_t w, double history_dt, std::size_t& contacts, double& max_ratio);
  bool walls_moved_too_far() const;                  // wall_forces.cpp

  MaterialTable materials_;
  Particles particles_;
  std::vector<Wall> walls_;
  std::vector<MotionTable> motion_tables_;
  std::vector<std::size_t> wall_prim_offset_;
  std::vector<std::vector<ContactHistory>> wall_hist_;  // [primitive][particle]
  std::vector<std::vector<std::uint8_t>> wall_touching_;  // [primitive][particle]: history live
  std::vector<std::vector<Vec3>> wall_slot_normal_;       // [slot][particle]: mesh contact normal, for matching
  // Per-pair results of the threaded pair loop, and per-chunk wall sums.
  // Reactions a thread's pair sweep leaves for particles of a higher range.
  struct Parked {
    std::int32_t j;
    Vec3 force, torque;
  };
  std::vector<std::vector<Parked>> parked_;
  std::vector<std::size_t> bound_;  // row ranges of the threads in the pair loop
  std::uint64_t bound_builds_ = 0;   // list build they were computed for
  // dt/2 over mass and over moment of inertia, per particle and component
  // (3 n each), for the kicks;
  // stale after particles are added, removed, renumbered or loaded.
  std::vector<double> kick_lin_, kick_ang_;
  double kick_half_ = 0;
  bool kick_factors_stale_ = true;
  std::vector<char> drift_moved_;     // per thread share of the drift: a particle moved too far
  std::vector<std::size_t> drift_cut_;  // the threads' shares of the drift: particles cut[t] .. cut[t + 1] - 1
  RangeBalance drift_balance_;          // and their fractions, by the threads' measured speed there
  ChunkQueue drift_chunks_;             // the shares' chunks, taken by whichever thread is free
  RangeBalance balance_;              // the threads' shares of the sweep, by their measured speed
  std::vector<std::size_t> range_contacts_;  // per thread range of the pair loop, then of the wall loop: contacts
  std::vector<double> range_max_ratio_;      // and the deepest overlap / radius
  // Particles per block of a wall's total (wall_forces.cpp): the total
  // depends on it, not on the thread count, and the threads' ranges are cut
  // between blocks.
  static constexpr std::size_t kWallBlock = 256;
  // Particles per run of the wall loop: each primitive's candidates among them,
  // then their second half-kick. Each run of each primitive ends in a partly
  // filled group of lanes: runs of 512 spent 1.7 % more of the dense-bed run
  // in the wall loop than runs of 2048.
  static constexpr std::size_t kWallRun = 2048;
  std::vector<std::size_t> wall_cut_;  // the threads' ranges of the wall loop: particles cut[t] .. cut[t + 1] - 1
  RangeBalance wall_balance_;          // and their fractions, by the threads' measured speeds there
  ChunkQueue wall_chunks_;             // the ranges' runs, taken by whichever thread is free
  std::vector<WallPart> wall_parts_;
  std::vector<WallBlockSum> wall_block_sums_;  // [part * blocks + block]
  std::vector<std::vector<std::int32_t>> wall_candidates_;  // [primitive]: particles near it
  std::vector<char> candidates_valid_;                       // [wall]: lists valid
  // Mesh walls: per candidate (CSR over the wall's list), the triangles it can reach.
  std::vector<std::vector<std::int32_t>> mesh_tri_start_, mesh_tris_;  // [wall]
  std::vector<Pose> candidate_pose_;                         // [wall]: pose when the lists were built
  std::vector<double> candidate_reach_;                      // [wall]: particles' reach from its reference point
  int threads_ = 1;
  std::uint64_t builds_since_sort_ = 0;
  std::int64_t last_sort_step_ = 0;
  NeighborList nlist_;
  double dt_ = 1e-5;
  Vec3 gravity_{0, 0, -9.81};
  std::optional<Box> domain_;
  double time_ = 0;
  std::int64_t step_ = 0;
  std::int64_t next_id_ = 1;
  std::size_t lost_ = 0;
  std::vector<Removed> last_removed_;
  StepStats stats_;
};

}  // namespace demix
