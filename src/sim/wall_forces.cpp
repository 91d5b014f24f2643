// Particle-wall forces.
//
// Each wall checks only the particles on its candidate lists (below). Each (wall,
// primitive) is visited in order, so every particle adds its wall forces in the
// same order whatever the thread count; a wall's total force and torque are
// summed over fixed chunks of its list and then over chunks in order, so the
// totals do not depend on the thread count either.
#include <algorithm>

#include "contact/contact_law.hpp"
#include "core/parallel.hpp"
#include "sim/simulation.hpp"
#include "sim/wall_batch.hpp"
#include "sim/wall_contact.hpp"

namespace demix {
namespace {

// Candidates per chunk of the threaded wall loops. A wall's total force is
// summed per chunk and then over chunks in order, so it depends on this size
// but not on the thread count. Small enough that the threads share even a
// short list evenly: a side wall of the dense-bed benchmark has about 700
// candidates, which chunks of 256 split 2:1 between two threads (64: 6:5, and
// 5 % more two-thread speed on the dense bed).
constexpr std::size_t kChunk = WallBatch::kCapacity;

}  // namespace

// Candidate lists. Every active wall keeps, per primitive, the particles
// within their radius plus the skin of it at the last neighbour-list build,
// with the wall at its pose then. The list stays valid while no particle has
// moved more than half the skin (the neighbour list's own rule) and no point of
// the wall near the particles has moved more than half the skin
// (walls_moved_too_far): a particle not on the list cannot reach the wall.
void Simulation::build_wall_candidates() {
  const Particles& p = particles_;
  const double skin = nlist_.skin();
  wall_candidates_.assign(wall_hist_.size(), {});
  candidate_pose_.assign(walls_.size(), Pose{});
  candidate_reach_.assign(walls_.size(), 0.0);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& wall = walls_[w];
    if (!wall.active) continue;
    candidate_pose_[w] = wall.pose;
    // How far from the wall's reference point the particles reach: a rotation
    // by an angle moves the wall's points there by at most angle * reach.
    double reach = 0;
    const Vec3 ref = wall.reference_point();
    for (std::size_t i = 0; i < p.size(); ++i) reach = std::max(reach, norm(p.x[i] - ref) + p.radius[i] + skin);
    candidate_reach_[w] = reach;
    const std::size_t base = wall_prim_offset_[w];
    if (wall.mesh) {
      collect_mesh_triangles(w, skin, true);
      continue;
    }
    for (std::size_t k = 0; k < wall.primitives.size(); ++k) {
      const std::size_t slot = base + k;
      auto& list = wall_candidates_[slot];
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (touch(wall.primitives[k], wall.to_local(p.x[i]), p.radius[i] + skin)) {
          list.push_back(static_cast<std::int32_t>(i));
        } else if (wall_touching_[slot][i]) {
          wall_hist_[slot][i] = ContactHistory{};
          wall_touching_[slot][i] = 0;
        }
      }
    }
  }
  candidates_valid_.assign(walls_.size(), 0);
  for (std::size_t w = 0; w < walls_.size(); ++w) candidates_valid_[w] = walls_[w].active;
}

// Per candidate of a mesh wall, the triangles within its radius plus `margin`.
// A build (above) makes the candidate list itself from all particles, with
// margin = skin: by the candidate list's own rule (particle and wall each
// move less than half a skin) no other triangle can reach the particle before
// the next rebuild, so the step loop tests only these (ascending, so contacts
// come out in the same order as from a full query). After a checkpoint load
// the saved list is kept and its triangles are collected again from the
// current positions with margin = 2 skin, a superset of the build's.
void Simulation::collect_mesh_triangles(std::size_t w, double margin, bool make_list) {
  const Particles& p = particles_;
  const Wall& wall = walls_[w];
  if (mesh_tri_start_.size() < walls_.size()) mesh_tri_start_.resize(walls_.size());
  if (mesh_tris_.size() < walls_.size()) mesh_tris_.resize(walls_.size());
  auto& list = wall_candidates_[wall_prim_offset_[w]];
  auto& start = mesh_tri_start_[w];
  auto& tris = mesh_tris_[w];
  start.assign(1, 0);
  tris.clear();
  auto add = [&](std::size_t i) {
    const std::size_t found = wall.mesh->near_triangles(wall.to_local(p.x[i]), p.radius[i] + margin, tris);
    if (found > 0 || !make_list) start.push_back(static_cast<std::int32_t>(tris.size()));
    return found > 0;
  };
  if (!make_list) {
    for (std::int32_t i : list) add(static_cast<std::size_t>(i));
    return;
  }
  list.clear();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (add(i)) list.push_back(static_cast<std::int32_t>(i));
}

bool Simulation::walls_moved_too_far() const {
  const double limit = 0.5 * nlist_.skin();
  for (std::size_t w = 0; w < walls_.size() && w < candidate_pose_.size(); ++w) {
    const Wall& wall = walls_[w];
    if (!wall.active) continue;
    const double moved = norm(wall.pose.displacement - candidate_pose_[w].displacement) +
                         std::fabs(wall.pose.angle - candidate_pose_[w].angle) * candidate_reach_[w];
    if (moved > limit) return true;
  }
  return false;
}

void Simulation::wall_forces(double history_dt) {
  Particles& p = particles_;
  std::size_t contacts = 0;
  double max_ratio = 0;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    wall.force = {};
    wall.torque = {};
    if (!wall.active) continue;
    if (wall.mesh) {
      mesh_wall_forces(w, history_dt, contacts, max_ratio);
      continue;
    }
    // A wall switched on since the last rebuild has no list yet.
    const bool use_list = w < candidates_valid_.size() && candidates_valid_[w];
    const WallPoseView view(wall);
    for (std::size_t k = 0; k < wall.primitives.size(); ++k) {
      const Primitive& prim = wall.primitives[k];
      const std::size_t slot = wall_prim_offset_[w] + k;
      auto& hist = wall_hist_[slot];
      auto& touching = wall_touching_[slot];
      const std::int32_t* list = use_list ? wall_candidates_[slot].data() : nullptr;
      const std::size_t count = use_list ? wall_candidates_[slot].size() : p.size();
      const std::size_t chunks = (count + kChunk - 1) / kChunk;
      chunk_wall_force_.assign(chunks, Vec3{});
      chunk_wall_torque_.assign(chunks, Vec3{});
      chunk_contacts_.assign(chunks, 0);
      chunk_max_ratio_.assign(chunks, 0.0);
      parallel_for(threads_, chunks, [&](std::size_t c) {
        const std::size_t end = std::min(count, (c + 1) * kChunk);
        // Summed in locals and stored once: neighbouring chunks' entries share
        // cache lines, and threads writing them per contact would fight over them.
        Vec3 force, torque;
        // Touching candidates are staged in the chunk's order and their law
        // evaluated on SIMD lanes (wall_batch.hpp), then added in that order.
        WallBatch batch(p, materials_, wall.species, wall.pose.angular_velocity, hist.data(), history_dt);
        for (std::size_t q = c * kChunk; q < end; ++q) {
          const std::size_t i = list ? static_cast<std::size_t>(list[q]) : q;
          const auto hit = touch(prim, view.local(p.x[i]), p.radius[i]);
          if (!hit) {
            if (touching[i]) {
              hist[i] = ContactHistory{};
              touching[i] = 0;
            }
            continue;
          }
          touching[i] = 1;
          Vec3 normal, cp, wall_velocity;
          wall_side(view, hit->normal, hit->point, normal, cp, wall_velocity);
          batch.stage(static_cast<std::int32_t>(i), normal, cp, wall_velocity, hit->overlap);
        }
        batch.evaluate();
        for (std::size_t b = 0; b < batch.size(); ++b) {
          const auto i = static_cast<std::size_t>(batch.i(b));
          const Vec3 f = batch.force(b);
          p.force[i] += f;
          p.torque[i] += batch.torque_i(b);
          force -= f;
          torque += cross(batch.contact_point(b) - view.ref, -f) + batch.torque_j(b);
        }
        const std::size_t touching_count = batch.size();
        chunk_wall_force_[c] = force;
        chunk_wall_torque_[c] = torque;
        chunk_contacts_[c] = touching_count;
        chunk_max_ratio_[c] = batch.max_overlap_ratio();
      });
      for (std::size_t c = 0; c < chunks; ++c) {
        wall.force += chunk_wall_force_[c];
        wall.torque += chunk_wall_torque_[c];
        contacts += chunk_contacts_[c];
        max_ratio = std::max(max_ratio, chunk_max_ratio_[c]);
      }
    }
  }
  stats_.wall_contacts = contacts;
  stats_.max_overlap_ratio = std::max(stats_.max_overlap_ratio, max_ratio);
}

// A mesh wall: each particle's resolved contacts (mesh_surface.hpp) are
// matched to its contact slots by normal, so that a contact sliding from one
// triangle to the next keeps its tangential history. Serial, because contacts
// also add to per-triangle forces.
void Simulation::mesh_wall_forces(std::size_t w, double history_dt, std::size_t& contacts, double& max_ratio) {
  Particles& p = particles_;
  Wall& wall = walls_[w];
  const MeshSurface& mesh = *wall.mesh;
  std::fill(wall.triangle_force.begin(), wall.triangle_force.end(), 0.0);
  const bool use_list = w < candidates_valid_.size() && candidates_valid_[w];
  const std::size_t base = wall_prim_offset_[w];
  const std::vector<std::int32_t>& list = wall_candidates_[base];
  const std::size_t count = use_list ? list.size() : p.size();
  const WallPoseView view(wall);
  constexpr int K = Wall::kMeshSlots;
  MeshContact found[K];
  for (std::size_t q = 0; q < count; ++q) {
    const std::size_t i = use_list ? static_cast<std::size_t>(list[q]) : q;
    const double ri = p.radius[i];
    const int n = use_list ? mesh.contacts_among(view.local(p.x[i]), ri, mesh_tris_[w].data() + mesh_tri_start_[w][q],
                                                 static_cast<std::size_t>(mesh_tri_start_[w][q + 1] -
                                                                          mesh_tri_start_[w][q]),
                                                 found, K)
                           : mesh.contacts(view.local(p.x[i]), ri, found, K);
    // Match new contacts to slots: a slot in use whose normal is within
    // about 37 degrees of the new one carries on; otherwise a free slot.
    int slot_of[K];
    bool claimed[K] = {false, false, false, false};
    for (int c = 0; c < n; ++c) {
      int best = -1;
      double best_dot = 0.8;
      for (int s = 0; s < K; ++s) {
        if (claimed[s] || !wall_touching_[base + s][i]) continue;
        const double d = dot(wall_slot_normal_[base + s][i], found[c].normal);
        if (d > best_dot) {
          best_dot = d;
          best = s;
        }
      }
      if (best < 0)
        for (int s = 0; s < K && best < 0; ++s)
          if (!claimed[s] && !wall_touching_[base + s][i]) best = s;
      if (best < 0)  // every slot taken: reuse the first unclaimed one
        for (int s = 0; s < K && best < 0; ++s)
          if (!claimed[s]) best = s;
      claimed[best] = true;
      slot_of[c] = best;
    }
    for (int s = 0; s < K; ++s)
      if (!claimed[s] && wall_touching_[base + s][i]) {
        wall_hist_[base + s][i] = ContactHistory{};
        wall_touching_[base + s][i] = 0;
      }
    for (int c = 0; c < n; ++c) {
      const int s = slot_of[c];
      if (!wall_touching_[base + s][i]) wall_hist_[base + s][i] = ContactHistory{};
      wall_touching_[base + s][i] = 1;
      wall_slot_normal_[base + s][i] = found[c].normal;
      Vec3 cp;
      const ContactGeometry g = wall_geometry(view, p, i, found[c].normal, found[c].point, found[c].overlap, cp);
      const ContactResult r =
          evaluate_contact(materials_.pair(p.species[i], wall.species), g, wall_hist_[base + s][i], history_dt);
      p.force[i] += r.force;
      p.torque[i] += r.torque_i;
      wall.force -= r.force;
      wall.torque += cross(cp - view.ref, -r.force) + r.torque_j;
      wall.triangle_force[found[c].triangle] += std::fabs(r.normal_force);
      ++contacts;
      max_ratio = std::max(max_ratio, g.overlap / ri);
    }
  }
}

}  // namespace demix
