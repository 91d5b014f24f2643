// Checkpoint state of the walls: their geometry (moved by bake_pose), motion,
// pose and forces, every history slot, and the candidate lists.
#include "core/error.hpp"
#include "sim/wall_forces.hpp"

namespace demix {

void WallForces::save(BinaryWriter& w) const {
  w.put<std::uint64_t>(walls_.size());
  for (const Wall& wall : walls_) {
    w.put_string(wall.name);
    w.put(wall.species);
    w.put_vector(wall.primitives);
    w.put(wall.motion);
    w.put(wall.active);
    w.put(wall.pose);
    w.put(wall.force);
    w.put(wall.torque);
    w.put<std::uint8_t>(wall.mesh ? 1 : 0);
    if (wall.mesh) {
      w.put_vector(wall.mesh->mesh().vertices);
      w.put_vector(wall.mesh->mesh().triangles);
      w.put_vector(wall.triangle_force);
    }
  }
  w.put_vector(offset_);
  w.put<std::uint64_t>(slots_.size());
  for (const WallSlot& s : slots_) {
    w.put_vector(s.hist);
    w.put_vector(s.touching);
    w.put_vector(s.normal);
  }
  w.put<std::uint64_t>(candidates_.size());
  for (const auto& c : candidates_) w.put_vector(c);
  w.put_vector(candidates_valid_);
  w.put_vector(candidate_pose_);
  w.put_vector(candidate_reach_);
}

void WallForces::load(BinaryReader& r) {
  const auto nw = r.get<std::uint64_t>();
  if (nw != walls_.size()) throw RunError("checkpoint has a different set of walls than the scenario");
  for (Wall& wall : walls_) {
    if (r.get_string() != wall.name) throw RunError("checkpoint walls do not match the scenario's");
    r.get(wall.species);
    r.get_vector(wall.primitives);
    r.get(wall.motion);
    r.get(wall.active);
    Pose pose;
    r.get(pose);
    wall.set_pose(pose);
    r.get(wall.force);
    r.get(wall.torque);
    if (r.get<std::uint8_t>()) {
      TriangleMesh m;
      r.get_vector(m.vertices);
      r.get_vector(m.triangles);
      wall.mesh = std::make_shared<const MeshSurface>(std::move(m));
      r.get_vector(wall.triangle_force);
    }
  }
  r.get_vector(offset_);
  slots_.resize(r.get<std::uint64_t>());
  for (WallSlot& s : slots_) {
    r.get_vector(s.hist);
    r.get_vector(s.touching);
    r.get_vector(s.normal);
  }
  candidates_.resize(r.get<std::uint64_t>());
  for (auto& c : candidates_) r.get_vector(c);
  r.get_vector(candidates_valid_);
  r.get_vector(candidate_pose_);
  r.get_vector(candidate_reach_);
}

}  // namespace demix
