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
#include <array>
#include <cstdint>
#include <vector>

#include "material/material_table.hpp"
#include "measure/snapshot.hpp"
#include "shape/species_shape.hpp"
#include "sim/shape_pair_forces.hpp"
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
               double history_dt, std::size_t& contacts, double& max_ratio);
  // The contacts of the current state on copies of their histories.
  void census(const std::vector<Wall>& walls, const std::vector<std::size_t>& offset,
              const std::vector<WallSlot>& slots, const Particles& p, const Bodies& b,
              const std::vector<SpeciesShape>& shapes, const MaterialTable& m, std::vector<ContactRecord>& out) const;
  const NarrowPhaseTally& tally() const { return tally_; }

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
};

}  // namespace demix
