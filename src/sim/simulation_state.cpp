// Checkpoint state of a Simulation: particles, walls (their geometry may have
// been moved by bake_pose), contact histories of pairs and walls, the
// neighbour list and the counters that decide when things happen.
#include "sim/simulation.hpp"

namespace demix {

void Simulation::save_state(BinaryWriter& w) const {
  const Particles& p = particles_;
  w.put_vector(p.id);
  w.put_vector(p.species);
  w.put_vector(p.radius);
  w.put_vector(p.mass);
  w.put_vector(p.inertia);
  w.put_vector(p.x);
  w.put_vector(p.v);
  w.put_vector(p.omega);
  w.put_vector(p.force);
  w.put_vector(p.torque);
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
  w.put_vector(wall_prim_offset_);
  w.put<std::uint64_t>(wall_hist_.size());
  for (std::size_t k = 0; k < wall_hist_.size(); ++k) {
    w.put_vector(wall_hist_[k]);
    w.put_vector(wall_touching_[k]);
    w.put_vector(wall_slot_normal_[k]);
  }
  w.put<std::uint64_t>(wall_candidates_.size());
  for (const auto& c : wall_candidates_) w.put_vector(c);
  w.put_vector(candidates_valid_);
  w.put_vector(candidate_pose_);
  w.put_vector(candidate_reach_);
  nlist_.save(w);
  w.put(time_);
  w.put(step_);
  w.put(next_id_);
  w.put(lost_);
  w.put(stats_);
  w.put(builds_since_sort_);
  w.put(last_sort_step_);
}

void Simulation::load_state(BinaryReader& r) {
  Particles& p = particles_;
  r.get_vector(p.id);
  r.get_vector(p.species);
  r.get_vector(p.radius);
  r.get_vector(p.mass);
  r.get_vector(p.inertia);
  r.get_vector(p.x);
  r.get_vector(p.v);
  r.get_vector(p.omega);
  r.get_vector(p.force);
  r.get_vector(p.torque);
  kick_factors_stale_ = true;
  const auto nw = r.get<std::uint64_t>();
  if (nw != walls_.size()) throw RunError("checkpoint has a different set of walls than the scenario");
  for (Wall& wall : walls_) {
    if (r.get_string() != wall.name) throw RunError("checkpoint walls do not match the scenario's");
    r.get(wall.species);
    r.get_vector(wall.primitives);
    r.get(wall.motion);
    r.get(wall.active);
    r.get(wall.pose);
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
  r.get_vector(wall_prim_offset_);
  wall_hist_.resize(r.get<std::uint64_t>());
  wall_touching_.resize(wall_hist_.size());
  wall_slot_normal_.resize(wall_hist_.size());
  for (std::size_t k = 0; k < wall_hist_.size(); ++k) {
    r.get_vector(wall_hist_[k]);
    r.get_vector(wall_touching_[k]);
    r.get_vector(wall_slot_normal_[k]);
  }
  wall_candidates_.resize(r.get<std::uint64_t>());
  for (auto& c : wall_candidates_) r.get_vector(c);
  r.get_vector(candidates_valid_);
  r.get_vector(candidate_pose_);
  r.get_vector(candidate_reach_);
  nlist_.load(r);
  r.get(time_);
  r.get(step_);
  r.get(next_id_);
  r.get(lost_);
  r.get(stats_);
  r.get(builds_since_sort_);
  r.get(last_sort_step_);
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].mesh && w < candidates_valid_.size() && candidates_valid_[w])
      collect_mesh_triangles(w, 2 * nlist_.skin(), false);
}

}  // namespace demix
