#pragma once
// Contacts of superquadrics with walls, beside the sphere wall loop (which
// leaves them out): each analytic primitive through
// shape/superquadric_primitive.hpp, each mesh wall's candidate triangles
// together through superquadric_mesh_contacts: the triangles of a flat region
// (joined through the mesh's neighbours) that holds the particle's face
// contact give no other (a flat region of many triangles is the analytic
// plane's one contact, as for spheres, mesh_wall_forces.hpp, and their edges
// are not searched: on study 002's meshed drum the walls took a quarter of
// the time they took when every such edge was searched), then the touching
// triangles' contacts, deepest first, keep one per direction, at most
// Wall::kMeshSlots, matched to the particle's history slots by normal.
//
// The contact law is the pair's, with the lever arm from the centre of mass
// to the particle's deepest point (a sphere's radius along the normal, the
// sphere wall path's convention), and the wall's velocity at the contact
// point. WallForces owns this part and its history slots.
//
// On several threads the candidates of all walls, wall after wall, go in
// chunks to whichever thread is free; each contact's additions (to its
// particle, to its wall's force and torque, to a triangle's load) are
// recorded and then added in the order of one thread's loop, so the same
// bits for any thread count (tests/superquadric_threads_test.cpp).
#include <array>
#include <cstdint>
#include <vector>

#include "material/material_table.hpp"
#include "measure/snapshot.hpp"
#include "shape/species_shape.hpp"
#include "sim/shape_pair_forces.hpp"
#include "sim/wall_contact.hpp"
#include "sim/wall_slots.hpp"
#include "state/bodies.hpp"
#include "state/particles.hpp"
#include "walls/wall.hpp"

namespace demix {

class ShapeWallForces {
 public:
  // The superquadrics within their bounding radius plus `margin` of each
  // active wall, and for mesh walls their triangles (at every candidate-list
  // build, margin = skin; after a checkpoint load, 2 skin: a superset).
  void build(const std::vector<Wall>& walls, const Particles& p, double margin);
  bool any() const { return any_; }
  // Adds the contacts of every candidate with its wall; `slots` are the
  // walls' history slots (wall w's first at offset[w]).
  void compute(std::vector<Wall>& walls, const std::vector<std::size_t>& offset, std::vector<WallSlot>& slots,
               Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes, const MaterialTable& m,
               double history_dt, int threads, std::size_t& contacts, double& max_ratio);
  // The contacts of the current state on copies of their histories.
  void census(const std::vector<Wall>& walls, const std::vector<std::size_t>& offset,
              const std::vector<WallSlot>& slots, const Particles& p, const Bodies& b,
              const std::vector<SpeciesShape>& shapes, const MaterialTable& m, std::vector<ContactRecord>& out) const;
  const NarrowPhaseTally& tally() const { return tally_; }
  // The candidates of all walls at the last compute().
  std::size_t candidates() const { return item_start_.empty() ? 0 : item_start_.back(); }

 private:
  static constexpr int kMaxFound = 16;  // contacts of one particle with one wall (a box has 6 faces)
  struct Found {
    Vec3 normal, point, particle_point;  // wall's local frame
    double overlap;
    std::int32_t triangle;  // -1: a primitive
    int primitive;
  };
  // One particle against one wall: its contacts (local frame), at most
  // Wall::kMeshSlots for a mesh.
  int contacts_of(const Wall& wall, std::size_t w, std::size_t q, const PlacedSuperquadric& local, Found* out,
                  NarrowPhaseTally& tally) const;
  // What a run of candidates sums besides the forces.
  struct Sums {
    std::size_t contacts = 0;
    double max_ratio = 0;
    NarrowPhaseTally tally;
  };
  // One contact's additions, kept for after the threads (Recorded).
  struct Record {
    Vec3 force, torque, wall_torque;
    double normal_force;
    std::int32_t particle, wall, triangle;
  };
  struct Direct;
  struct Recorded;
  // Candidate q of wall w: its contacts, their histories and laws, and
  // their additions to the adder.
  template <class Adder>
  void candidate(std::vector<Wall>& walls, std::size_t w, std::size_t q, const WallPoseView& view,
                 const Mat3& to_local, WallSlot* slot, Particles& p, const Bodies& b,
                 const std::vector<SpeciesShape>& shapes, const MaterialTable& m, double history_dt, Adder& adder,
                 Sums& sums) const;
  // The particle at its pose in the wall's own frame (to_local: the
  // transpose of the wall's rotation).
  static PlacedSuperquadric local_pose(const Wall& wall, const Mat3& to_local, const Particles& p, const Bodies& b,
                                       std::size_t i);

  bool any_ = false;
  std::vector<std::vector<std::int32_t>> candidates_;        // [wall]: superquadric particles near it
  // [wall] analytic: beside candidates_, bit k set for the primitives k the
  // particle is near (the last bit stands for every primitive from it on).
  static constexpr std::size_t kMaskBits = 32;
  std::vector<std::vector<std::uint32_t>> near_;
  std::vector<std::vector<std::int32_t>> tri_start_, tris_;  // [wall] mesh: per candidate (CSR), its triangles
  std::vector<std::vector<std::array<int, 3>>> adjacent_;     // [wall] mesh: beside tris_, each one's neighbours among them
  NarrowPhaseTally tally_;
  // compute()'s scratch: where each wall's candidates start in the sequence
  // of all walls', the walls' poses and rotations, the threads' records.
  std::vector<std::size_t> item_start_;
  std::vector<WallPoseView> views_;
  std::vector<Mat3> to_local_;
  std::vector<std::vector<Record>> chunk_records_;
  std::vector<Sums> chunk_sums_;
};

}  // namespace demix
