#pragma once
// Forces of triangle-mesh walls. Each candidate particle keeps the triangles
// it can reach before the next rebuild (a cache per wall); each particle's
// resolved contacts (mesh_surface.hpp) are matched to its contact slots by
// normal, so that a contact sliding from one triangle to the next keeps its
// tangential history. The wall loop (wall_forces.hpp) hands runs of
// candidates to threads; what the contacts add to the wall's sums (force,
// torque, per-triangle forces) each run records, and the records are added in
// run order afterwards, which is candidate order: the bits do not depend on
// the thread count.
#include <cstdint>
#include <vector>

#include "material/material_table.hpp"
#include "sim/mesh_candidates.hpp"
#include "sim/wall_slots.hpp"
#include "state/particles.hpp"
#include "walls/wall.hpp"

namespace demix {

// What one mesh contact adds to its wall's sums.
struct MeshWallRecord {
  Vec3 force;           // on the particle (the wall takes minus it)
  Vec3 torque;          // on the wall, about its reference point
  double normal_force;  // |F_n|, to the triangle's load
  std::int32_t triangle, wall;
};

class MeshWallForces {
 public:
  // For wall w (a mesh), the triangles within radius + margin of each
  // particle. make_list: also make `list`, the particles that reach any
  // triangle (a candidate-list build, margin = skin); otherwise keep `list`
  // and collect for its particles (after a checkpoint load, margin = 2 skin:
  // a superset of the build's). The same lists for any thread count.
  void collect(std::size_t w, const Wall& wall, const Particles& p, double margin, bool make_list,
               std::vector<std::int32_t>& list, int threads = 1);
  // Particles first_new .. size-1, appended to the store, join wall w's
  // list (made with margin) with their triangles.
  void append(std::size_t w, const Wall& wall, const Particles& p, double margin, std::size_t first_new,
              std::vector<std::int32_t>& list);
  // Removed particles leave wall w's list and their triangles (the map keeps
  // the order, so the list stays ascending).
  void compact(std::size_t w, const std::vector<std::int64_t>& old_to_new, std::vector<std::int32_t>& list);
  // Wall w's contacts with candidates from .. to-1 of its list (or particles
  // from .. to-1, without a list) through its kMeshSlots history slots: their
  // forces and torques, and what they add to the wall in `records` (null:
  // onto the wall at once, for a loop on one thread, whose runs come in order).
  void run(std::size_t w, Wall& wall, Particles& p, const MaterialTable& materials,
           const std::vector<std::int32_t>* candidates, WallSlot* slots, double history_dt, std::size_t from,
           std::size_t to, std::vector<MeshWallRecord>* records, std::size_t& contacts, double& max_ratio) const;
  // The records' forces, torques and triangle loads onto their walls, in order.
  static void add_records(std::vector<Wall>& walls, const std::vector<MeshWallRecord>& records);

 private:
  // [wall]: per candidate (CSR over the wall's list), the triangles it can reach.
  std::vector<std::vector<std::int32_t>> tri_start_, tris_;
  // List builds, from the triangles; how many triangles each candidate reaches.
  MeshCandidates candidates_;
  std::vector<std::int32_t> counts_;
};

}  // namespace demix
