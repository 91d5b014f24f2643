#pragma once
// Contacts of superquadrics with each other and with spheres: the pairs the
// neighbour list found by bounding sphere and set aside (NeighborList::
// shape_pairs), a cheap rejection by oriented boxes, then the narrow phase of
// shape/superquadric_contact.hpp (growth distance sigma*, midway point X,
// normal n), and the pair's contact law as for spheres (contact_law.hpp).
//
// The elastic force derives from a potential, so that elastic collisions
// keep their energy and every collision its angular momentum: the overlap is
//   delta = (1 - sigma*) L,
// L the contact's length scale n . (c_i - c_j) / sigma* when it began, the
// centres' distance at which the bodies would just touch (kept while the
// contact lasts; for spheres L = r_i + r_j and delta is r_i + r_j - d), and
// the normal force, minus the gradient of U(delta), acts on both bodies at X
// with magnitude U'(delta) L mu |grad g_i(X)| (the envelope theorem on
// sigma* = min_X max(g_i, g_j), whose multiplier is mu; Ong & Gilbert 1996's
// growth distance). The law is evaluated at the overlap whose elastic force
// is that one. The tangential force acts at the contact point between the
// witness points (as for spheres), where the relative velocity is taken.
// (With the overlap of the projections on n at that point as the overlap,
// the force is not a gradient: elastic collisions of blocky particles then
// gained or lost 0.1 to 1 % of their energy each.)
//
// The pairs that touched at the last step (most of a settled bed's) go
// through the narrow phase kLanes at a time on the SIMD lanes
// (touching_on_lanes) and on to their law on the same lanes (law_on_lanes);
// a pair's result does not depend on its batch.
//
// Each pair keeps its tangential and rolling history and the narrow phase's
// warm start, carried across rebuilds by pair key and across renumberings by
// the slot map. The pairs are evaluated on all threads, in chunks taken by
// whichever thread is free (each pair alone, into its own result; the law
// kLanes pairs at a time, a lane per pair), and each thread then adds its own
// particles' results, in pair order per particle; on one thread a window of
// 1024 pairs at a time, added in the same order: the same bits for any
// thread count.
#include <cstdint>
#include <vector>

#include "io/binary_io.hpp"
#include "material/material_table.hpp"
#include "measure/snapshot.hpp"
#include "neighbor/neighbor_list.hpp"
#include "shape/species_shape.hpp"
#include "shape/superquadric_contact.hpp"
#include "sim/pair_kernel.hpp"
#include "sim/step_stats.hpp"
#include "state/bodies.hpp"
#include "state/particles.hpp"

namespace demix {

// The narrow phase's work, summed over a run (the benchmark reports it).
struct NarrowPhaseTally {
  std::uint64_t calls = 0, contacts = 0, iterations = 0, fallbacks = 0, unconverged = 0;
  std::uint64_t on_lanes = 0;  // calls solved on the SIMD lanes
  std::int32_t max_iterations = 0;
  double seconds = 0;  // wall time in the narrow phase
  void add(const NarrowPhaseCounts& c) {
    ++calls;
    iterations += static_cast<std::uint64_t>(c.iterations);
    fallbacks += c.fallback_iterations > 0;
    unconverged += !c.converged;
    on_lanes += c.on_lanes;
    max_iterations = std::max(max_iterations, c.iterations + c.fallback_iterations);
  }
  void merge(const NarrowPhaseTally& o) {
    calls += o.calls;
    contacts += o.contacts;
    iterations += o.iterations;
    fallbacks += o.fallbacks;
    unconverged += o.unconverged;
    on_lanes += o.on_lanes;
    max_iterations = std::max(max_iterations, o.max_iterations);
    seconds += o.seconds;
  }
};

// What the shape pairs read of one particle, gathered once per step into
// one record of three cache lines: the pairs' second members come in no
// order the prefetcher follows, and read from the particles' own arrays
// (position, velocity, spin, mass, radius, species, ...) they were a dozen
// cache misses each, a third of the bookkeeping's time on the settled
// superquadric bed.
struct alignas(64) ShapeMember {
  PlacedSuperquadric placed;  // centre: the particle's position; shape and rotation: superquadrics only
  Vec3 v, omega;
  double radius = 0;  // the bounding sphere's (a sphere's own)
  double r_eq = 0;    // the volume-equivalent sphere's
  double mass = 0;
  std::int32_t species = 0;
  std::uint8_t shaped = 0;
};
static_assert(sizeof(ShapeMember) == 192);

class ShapePairForces {
 public:
  // Adds the contact forces of every shape pair to its particles (called
  // after PairForces, which starts the forces at the weights).
  void compute(Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes, const MaterialTable& m,
               const NeighborList& nlist, double history_dt, int threads, StepStats& stats);
  // The particles were renumbered or compacted: old slot i is now map[i] (-1: gone).
  void remap(const std::vector<std::int64_t>& old_to_new);
  // The contacts of the current state, re-evaluated on copies of their
  // histories (the census: nothing in the run changes).
  void census(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes, const MaterialTable& m,
              std::vector<ContactRecord>& out) const;
  const NarrowPhaseTally& tally() const { return tally_; }
  std::size_t pairs() const { return pairs_.size(); }

  void save(BinaryWriter& w) const;
  void load(BinaryReader& r);

 private:
  struct Pair {
    std::uint64_t key = 0;  // i << 32 | j, i < j
    ContactHistory history;
    PairWarmStart warm;
    double length = 0;  // the contact's length scale, fixed when it began (below)
    std::uint8_t touching = 0;
  };
  // One pair's contact as the step applies it (force on i, j gets -force).
  struct Result {
    Vec3 force, torque_i, torque_j;
    double overlap_ratio = 0;
    std::uint8_t touching = 0;
  };
  // The same with what the census records.
  struct Detail : Result {
    double normal_force = 0;
    Vec3 point, normal;
  };
  // Follow the neighbour list's last build: its shape pairs, with the
  // history of those that were there before.
  void follow(const NeighborList& nlist);
  // in_pairs_ from pairs_ (whenever pairs_ changes: follow, remap, load).
  void mark_members();
  // The contacts of pairs[0 .. count-1] into results[0 .. count-1] (Result
  // or Detail), each pair alone (its narrow phase on the SIMD lanes or not,
  // then its law, on the lanes beside others but on its own lane); null
  // history_dt: forces only.
  // members: every particle's ShapeMember, by particle.
  template <class Out>
  static void evaluate_range(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                             const MaterialTable& m, const ShapeMember* members, Pair* pairs, std::size_t count,
                             double history_dt, Out* results, NarrowPhaseTally& tally);
  // A touching contact between its narrow phase and its law: the law's
  // geometry, and what the torques need.
  template <class Out>
  struct Staged {
    ContactGeometry g;        // g.overlap holds delta: apply_laws gives the law delta kappa^(2/3) (Hertz) or delta kappa
    double kappa = 1;         // stage()'s factor of the potential's force (> 0), its power taken on the lanes
    Vec3 midway_i, midway_j;  // the midway point from i's and j's centres
    Vec3 ri, rj;              // the contact point from i's and j's centres
    Vec3 point;               // the contact point (the census's)
    double overlap_ratio = 0;
    Pair* pair = nullptr;
    Out* out = nullptr;       // its Result or Detail
    int law = 0;              // MaterialTable::law_id
  };
  // One pair's contact from its narrow phase's c: false, with out.touching 0,
  // when the pair does not touch; otherwise its law's input in s.
  template <class Out>
  static bool stage(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                    const MaterialTable& m, const ShapeMember* members, Pair& pair, const PairContact& c, Out& out,
                    Staged<Out>& s);
  // The pairs of one touching_on_lanes batch (pairs[which[l]], swap[l]: the
  // pair's i is the sphere, the lanes' second body) that it solved on the
  // lanes and found touching: the rest of stage() and the law on the same
  // lanes, into their results and histories, without a PairContact or a
  // Staged record per pair (shape_pair_lanes.cpp). Returns the lanes it took
  // (bit l); the others go through stage() with t.contact(l).
  template <class Out>
  static unsigned law_on_lanes(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                               const MaterialTable& m, const ShapeMember* members, Pair* pairs,
                               const std::size_t* which, const std::uint8_t* swap, const TouchingLanes& t,
                               double history_dt, Out* results, GroupLaws& laws);
  // stage()'s contact radius R* and Ai et al.'s rolling inertia (0 unless the
  // law is Epsd) of the pair (i, j) with witness points point_i, point_j.
  static double contact_radius(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                               const ShapeMember* members, std::size_t i, std::size_t j, const Vec3& point_i,
                               const Vec3& point_j);
  static double rolling_inertia(const Particles& p, const PairParams& law, const ShapeMember* members,
                                std::size_t i, std::size_t j, const Vec3& point_i, const Vec3& point_j);
  // The law of staged[0 .. count-1], into their results and histories.
  template <class Out>
  static void apply_laws(const MaterialTable& m, Staged<Out>* staged, std::size_t count, double history_dt,
                         GroupLaws& laws);
  // Adds results[0 .. count-1], those of pairs_[first ..], to their particles, in pair order.
  void apply(Particles& p, std::size_t first, std::size_t count, const Result* results, StepStats& stats);
  // apply() of every pair's result in results_ on `threads` threads, each
  // adding its own particles' (touch_list_), the same operations in the same
  // order per particle.
  void apply_by_particle(Particles& p, int threads, StepStats& stats);
  // touch_start_ and touch_list_ from pairs_.
  void index_touches();

  std::vector<Pair> pairs_;
  std::uint64_t builds_seen_ = ~std::uint64_t{0};
  bool remapped_ = false;  // pairs_ follow a renumbering the list has not been built for yet
  std::vector<Result> results_;  // every pair's before they are added (one thread: a window's)
  std::vector<ShapeMember> members_;
  std::vector<std::uint8_t> in_pairs_;  // [particle] 1: in some pair of pairs_ (its member record is needed)
  std::vector<NarrowPhaseTally> thread_tally_;  // one thread: [0]; several: per chunk of pairs
  // Per particle (CSR), the pairs it is in, ascending: entry 2k for pair k's
  // first member, 2k + 1 for its second (apply_by_particle).
  std::vector<std::uint32_t> touch_start_, touch_list_, touch_cursor_;
  bool touches_indexed_ = false;
  struct ApplySums {
    std::size_t contacts = 0;
    double max_ratio = 0;
  };
  std::vector<ApplySums> apply_sums_;
  NarrowPhaseTally tally_;
};

// The effective contact radius R* of a superquadric contact (and of a
// superquadric against a wall, kappa_j = 0): the volume-equivalent spheres'
// R*, or, by the species' choice, from the local curvatures at the contact
// point, capped (shape/superquadric.hpp, curvature_limited_radius).
double shape_contact_radius(const SpeciesShape& shape_i, const Superquadric* sq_i, const Vec3& point_in_i, double r_eq_i,
                            const Superquadric* sq_j, const Vec3& point_in_j, double r_eq_j);

}  // namespace demix
