// Triangle-mesh walls (mesh_wall_forces.hpp).
#include "sim/mesh_wall_forces.hpp"

#include <algorithm>
#include <cmath>

#include "contact/contact_law.hpp"
#include "core/parallel.hpp"
#include "sim/wall_batch.hpp"
#include "sim/wall_contact.hpp"

namespace demix {

// Per candidate of a mesh wall, the triangles within its radius plus `margin`.
// A candidate-list build makes the candidate list itself from all particles, with
// margin = skin: by the candidate list's own rule (particle and wall each
// move less than half a skin) no other triangle can reach the particle before
// the next rebuild, so the step loop tests only these (ascending, so contacts
// come out in the same order as from a full query). After a checkpoint load
// the saved list is kept and its triangles are collected again from the
// current positions with margin = 2 skin, a superset of the build's.
void MeshWallForces::collect(std::size_t w, const Wall& wall, const Particles& p, double margin, bool make_list,
                             std::vector<std::int32_t>& list, int threads) {
  if (tri_start_.size() <= w) tri_start_.resize(w + 1);
  if (tris_.size() <= w) tris_.resize(w + 1);
  auto& start = tri_start_[w];
  auto& tris = tris_[w];
  start.assign(1, 0);
  tris.clear();
  if (!make_list) {
    for (std::int32_t i : list) {
      wall.mesh->near_triangles(wall.to_local(p.x[i]), p.radius[i] + margin, tris);
      start.push_back(static_cast<std::int32_t>(tris.size()));
    }
    return;
  }
  // From the triangles (mesh_candidates.hpp): the lists near_triangles would
  // give each particle.
  candidates_.find(wall, p, margin, threads, list, counts_, tris);
  for (std::int32_t k : counts_) start.push_back(start.back() + k);
}

void MeshWallForces::append(std::size_t w, const Wall& wall, const Particles& p, double margin, std::size_t first_new,
                            std::vector<std::int32_t>& list) {
  auto& start = tri_start_[w];
  auto& tris = tris_[w];
  for (std::size_t i = first_new; i < p.size(); ++i)
    if (wall.mesh->near_triangles(wall.to_local(p.x[i]), p.radius[i] + margin, tris) > 0) {
      list.push_back(static_cast<std::int32_t>(i));
      start.push_back(static_cast<std::int32_t>(tris.size()));
    }
}

void MeshWallForces::compact(std::size_t w, const std::vector<std::int64_t>& old_to_new,
                             std::vector<std::int32_t>& list) {
  auto& start = tri_start_[w];
  auto& tris = tris_[w];
  std::size_t kept = 0, out = 0;
  for (std::size_t q = 0; q < list.size(); ++q) {
    const std::int64_t i = old_to_new[static_cast<std::size_t>(list[q])];
    if (i < 0) continue;
    const auto from = static_cast<std::size_t>(start[q]), to = static_cast<std::size_t>(start[q + 1]);
    std::copy(tris.begin() + static_cast<std::ptrdiff_t>(from), tris.begin() + static_cast<std::ptrdiff_t>(to),
              tris.begin() + static_cast<std::ptrdiff_t>(out));
    start[kept] = static_cast<std::int32_t>(out);
    out += to - from;
    list[kept++] = static_cast<std::int32_t>(i);
  }
  start[kept] = static_cast<std::int32_t>(out);
  start.resize(kept + 1);
  tris.resize(out);
  list.resize(kept);
}

// Each particle's resolved contacts (mesh_surface.hpp) are matched to its
// contact slots by normal, so that a contact sliding from one triangle to the
// next keeps its tangential history. What a contact adds to the wall's sums
// goes to `records` (add_records), so that runs of candidates can go on any
// thread: a candidate's own state (force, torque, contact slots) is its own.
void MeshWallForces::run(std::size_t w, Wall& wall, Particles& p, const MaterialTable& materials,
                         const std::vector<std::int32_t>* candidates, WallSlot* slots, double history_dt,
                         std::size_t from, std::size_t to, std::vector<MeshWallRecord>* records,
                         std::size_t& contacts_out, double& max_ratio_out) const {
  const MeshSurface& mesh = *wall.mesh;
  const bool use_list = candidates != nullptr;
  const WallPoseView view(wall);
  constexpr int K = Wall::kMeshSlots;
  // The contacts, each with its slot's history, are staged in order and their
  // law evaluated on SIMD lanes (wall_batch.hpp, the same bits as one by
  // one), then added in that order.
  WallBatch batch(p, materials, wall.species, wall.pose.angular_velocity, nullptr, history_dt);
  std::int32_t triangle[WallBatch::kCapacity];
  std::size_t contacts = 0;
  auto apply = [&] {
    contacts += batch.add_to(p, view.ref, [&](std::size_t c, std::size_t, const Vec3& f, const Vec3& torque) {
      if (records) {
        records->push_back({f, torque, batch.normal_force(c), triangle[c], static_cast<std::int32_t>(w)});
      } else {
        wall.force -= f;
        wall.torque += torque;
        wall.triangle_force[static_cast<std::size_t>(triangle[c])] += batch.normal_force(c);
      }
    });
  };
  // One particle's resolved contacts, matched to its slots and staged.
  auto take = [&](std::size_t i, const MeshContact* found, int n) {
    int slot_of[K];
    match_slots<K>(slots, i, found, n, slot_of);
    for (int c = 0; c < n; ++c) {
      const int s = slot_of[c];
      if (!slots[s].touching[i]) slots[s].hist[i] = ContactHistory{};
      slots[s].touching[i] = 1;
      slots[s].normal[i] = found[c].normal;
      Vec3 world_normal, cp, wall_velocity;
      wall_side(view, found[c].normal, found[c].point, world_normal, cp, wall_velocity);
      triangle[batch.size()] = found[c].triangle;
      batch.stage_own(static_cast<std::int32_t>(i), &slots[s].hist[i], world_normal, cp, wall_velocity,
                      found[c].overlap);
      if (batch.full()) apply();
    }
  };
  if (use_list) {
    // In blocks of candidates, whose closest points go through the lanes
    // together (contacts_among_block).
    constexpr std::size_t kBlock = 32;
    Vec3 x[kBlock];
    double r[kBlock];
    MeshContact block[kBlock * K];
    int count[kBlock];
    for (std::size_t q0 = from; q0 < to; q0 += kBlock) {
      const std::size_t q1 = std::min(to, q0 + kBlock);
      for (std::size_t q = q0; q < q1; ++q) {
        const auto i = static_cast<std::size_t>((*candidates)[q]);
        x[q - q0] = view.local(p.x[i]);
        r[q - q0] = p.radius[i];
        // The slots' state, read by `take` once the block's closest points
        // are found: fetched now, its four arrays' misses overlap that work.
        for (int s = 0; s < K; ++s) {
          __builtin_prefetch(&slots[s].touching[i]);
          __builtin_prefetch(&slots[s].normal[i]);
        }
      }
      mesh.contacts_among_block(x, r, q1 - q0, tris_[w].data(), tri_start_[w].data() + q0, block, K, count);
      for (std::size_t q = q0; q < q1; ++q)
        take(static_cast<std::size_t>((*candidates)[q]), block + (q - q0) * K, count[q - q0]);
    }
  } else {
    MeshContact found[K];
    for (std::size_t i = from; i < to; ++i) take(i, found, mesh.contacts(view.local(p.x[i]), p.radius[i], found, K));
  }
  apply();
  contacts_out += contacts;
  max_ratio_out = std::max(max_ratio_out, batch.max_overlap_ratio());
}

void MeshWallForces::add_records(std::vector<Wall>& walls, const std::vector<MeshWallRecord>& records) {
  for (const MeshWallRecord& r : records) {
    Wall& wall = walls[static_cast<std::size_t>(r.wall)];
    wall.force -= r.force;
    wall.torque += r.torque;
    wall.triangle_force[static_cast<std::size_t>(r.triangle)] += r.normal_force;
  }
}

}  // namespace demix
