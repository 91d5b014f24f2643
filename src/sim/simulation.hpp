#pragma once
// The simulation: owns the parts of a time step and runs them in order. It
// knows nothing about scenario files, stages or output; those drive it from
// outside.
//
// The parts, each owning its state and its threads (ARCHITECTURE.md):
//   Particles     the particle store (state/particles.hpp)
//   SphereVerlet  the integrator of free spheres: kicks, drift, the rebuild rule's check
//   Bodies        rigid bodies (state/bodies.hpp), whose surfaces are particles
//   RigidBodyVerlet  their integrator, beside SphereVerlet
//   Domain        removes particles that left the domain box
//   NeighborList  pairs within reach, and their contact histories
//   SpatialOrder  when to renumber particles along space
//   PairForces    particle-particle contacts of spheres
//   ShapePairForces  contacts of superquadrics with each other and with spheres
//   WallForces    particle-wall contacts, the walls and their motion
//                 (with MeshWallForces for triangle meshes)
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
#include "sim/domain.hpp"
#include "shape/clump.hpp"
#include "shape/species_shape.hpp"
#include "sim/pair_forces.hpp"
#include "sim/rigid_body_verlet.hpp"
#include "sim/shape_pair_forces.hpp"
#include "sim/spatial_order.hpp"
#include "sim/sphere_verlet.hpp"
#include "sim/step_stats.hpp"
#include "sim/step_times.hpp"
#include "sim/wall_forces.hpp"
#include "state/bodies.hpp"
#include "state/particles.hpp"
#include "walls/wall.hpp"

namespace demix {

class Simulation {
 public:
  Simulation() = default;

  // Set-up.
  MaterialTable& materials() { return materials_; }
  const MaterialTable& materials() const { return materials_; }
  void set_time_step(double dt) { dt_ = dt; }
  void set_gravity(Vec3 g) { gravity_ = g; }
  void set_domain(std::optional<Box> b) { domain_.set_box(b); }
  void set_skin(double s) { nlist_.set_skin(s); }
  // Threads for the force loops and integration. Results are the same to the
  // last bit for any thread count: every particle sums its contributions in
  // the same order (see pair_forces.cpp).
  void set_threads(int n) { threads_ = n < 1 ? 1 : n; }
  int threads() const { return threads_; }
  int add_wall(Wall w) { return walls_.add(std::move(w), particles_.size(), time_); }
  // Time tables that Table motions refer to by index (from the scenario).
  void set_motion_tables(std::vector<MotionTable> t) { walls_.set_motion_tables(std::move(t)); }
  const std::vector<MotionTable>& motion_tables() const { return walls_.motion_tables(); }
  // density < 0: the species' density; id < 0: the next free id.
  std::size_t add_particle(int species, double radius, Vec3 x, Vec3 v = {}, double density = -1,
                           std::int64_t id = -1);

  // The shape of a species' particles (spheres unless set).
  void set_species_shape(int species, SpeciesShape shape) {
    if (shapes_.size() <= static_cast<std::size_t>(species)) shapes_.resize(species + 1);
    shapes_[species] = std::move(shape);
  }
  const SpeciesShape& species_shape(int species) const {
    static const SpeciesShape sphere;
    return static_cast<std::size_t>(species) < shapes_.size() ? shapes_[species] : sphere;
  }
  // A particle of `species` with volume-equivalent diameter d at x: a
  // sphere, or its species' body with orientation q.
  void add_grain(int species, double d, Vec3 x, Quaternion q, Vec3 v = {}, Vec3 omega = {}, double density = -1,
                 std::int64_t id = -1);
  // A rigid clump of spheres (shape: body frame, volume and moments for
  // density 1; shape_id: the species' template, kept for output) with its
  // centre of mass at x and orientation q; omega in the world frame. Its
  // particles share its id. Returns the body's index.
  std::size_t add_clump(int species, const ClumpShape& shape, int shape_id, double scale, Vec3 x, Quaternion q,
                        Vec3 v = {}, Vec3 omega = {}, double density = -1, std::int64_t id = -1);

  // A rigid superquadric (shape: half-axes and exponents; unit: its mass
  // properties for density 1, principal in its body frame) with its centre
  // at x and orientation q. Its one particle is its bounding sphere.
  std::size_t add_superquadric(int species, const Superquadric& shape, const MassProperties& unit, int shape_id,
                               double scale, Vec3 x, Quaternion q, Vec3 v = {}, Vec3 omega = {}, double density = -1,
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
  const Bodies& bodies() const { return bodies_; }
  Bodies& bodies() { return bodies_; }
  std::vector<Wall>& walls() { return walls_.walls(); }
  const std::vector<Wall>& walls() const { return walls_.walls(); }
  int find_wall(const std::string& name) const;
  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  double time_step() const { return dt_; }
  Vec3 gravity() const { return gravity_; }
  const StepStats& stats() const { return stats_; }
  // Wall time by part of the step since the simulation was made (step_times.hpp);
  // the run loop adds its own parts (insertion, probes, output, checkpoints).
  StepTimes& times() { return times_; }
  const StepTimes& times() const { return times_; }
  std::size_t lost_particles() const { return domain_.lost(); }
  // Particles removed by the last step (they left the domain).
  using Removed = Domain::Removed;
  const std::vector<Removed>& last_removed() const { return domain_.last_removed(); }
  const NeighborList& neighbors() const { return nlist_; }
  // The superquadric narrow phase's work so far: pairs, and against walls.
  const NarrowPhaseTally& shape_pair_tally() const { return shape_pairs_.tally(); }
  std::size_t shape_pair_count() const { return shape_pairs_.pairs(); }
  std::size_t shape_wall_candidates() const { return walls_.shape_candidates(); }
  const NarrowPhaseTally& shape_wall_tally() const { return walls_.shape_tally(); }
  // Contact history of primitive k of wall w, per particle (tests, diagnostics).
  const std::vector<ContactHistory>& wall_history(std::size_t w, std::size_t k) const {
    return walls_.slot(walls_.offset(w) + k).hist;
  }

  // Exact state for checkpoints (materials and settings come from the
  // scenario and are not saved): a restored simulation continues bit for bit.
  // Each part saves and loads its own (simulation_state.cpp).
  void save_state(BinaryWriter& w) const;
  void load_state(BinaryReader& r);

  // Of free spheres and bodies (a body's particles move with it).
  double kinetic_energy() const;  // translational + rotational, J
  Vec3 momentum() const;
  Vec3 angular_momentum() const;  // about the origin
  // Smallest Rayleigh time over all particles (0 when empty).
  double rayleigh_time_step() const;
  // Every contact of the current state with its normal force, re-evaluated
  // without touching the run (contact_census.cpp).
  void contact_census(std::vector<ContactRecord>& out) const;

  // Called when particles are added from outside (insertion), or their
  // masses or bodies changed: the neighbour list is rebuilt before the next
  // force computation.
  void particles_changed();
  // Called when spheres first_new .. size-1 were added (add_particle) and
  // nothing else changed: they join the neighbour and wall lists when they
  // can, else the lists are rebuilt before the next force computation.
  void particles_appended(std::size_t first_new);
  // Spheres first_new .. size-1, just inserted clear of everything, get
  // their weight as their force (what a force computation would give them);
  // false, changing nothing, if any is not a free sphere.
  bool weigh_new_spheres(std::size_t first_new);
  // Called when walls were switched on or off or given a new motion.
  void walls_changed() { nlist_.invalidate(); }

 private:
  // history_dt: the time over which tangential and rolling springs advance
  // (dt inside a step, 0 when forces are only recomputed).
  // moved: whether a particle moved more than half the skin since the list
  // was built, when the caller knows (the step's drift checks it); otherwise
  // the neighbour list scans the positions.
  // finish_step: also the step's second half-kick (inside the wall loop, see
  // wall_forces.cpp).
  void compute_forces(double history_dt, std::optional<bool> moved = std::nullopt, bool finish_step = false);
  // Rebuild the neighbour list and the walls' candidate lists, renumbering
  // the particles along space first when that is due.
  void rebuild_lists();
  // The particle store was compacted (old slot i is now map[i], -1: gone) or
  // reordered (new slot k holds old slot order[k]): every part that keeps
  // per-particle state follows.
  void particles_compacted(const std::vector<std::int64_t>& map);
  void particles_reordered(const std::vector<std::int64_t>& order, const std::vector<std::int64_t>& map);
  // Renumber the bodies in the order their first particles have in the store.
  void bodies_follow_particles();

  MaterialTable materials_;
  std::vector<SpeciesShape> shapes_;  // [species]
  Particles particles_;
  SphereVerlet integrator_;
  Bodies bodies_;
  RigidBodyVerlet body_integrator_;
  Domain domain_;
  NeighborList nlist_;
  SpatialOrder order_;
  PairForces pairs_;
  ShapePairForces shape_pairs_;
  WallForces walls_;
  int threads_ = 1;
  double dt_ = 1e-5;
  Vec3 gravity_{0, 0, -9.81};
  double time_ = 0;
  std::int64_t step_ = 0;
  std::int64_t next_id_ = 1;
  StepStats stats_;
  StepTimes times_;
};

}  // namespace demix
