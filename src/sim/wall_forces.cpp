// Particle-wall forces.
//
// Each wall checks only the particles on its candidate lists (below). Each
// thread takes a range of particles and, for them, each (wall, primitive) in
// order, so every particle adds its wall forces in the same order whatever the
// thread count; a wall's total force and torque are summed per fixed block of
// particles and then over blocks in order, so the totals do not depend on the
// thread count either. Mesh walls come after the others (serial, see
// mesh_wall_forces).
#include <algorithm>

#include "contact/contact_law.hpp"
#include "core/parallel.hpp"
#include "sim/simulation.hpp"
#include "sim/wall_batch.hpp"
#include "sim/wall_contact.hpp"

namespace demix {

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

// One primitive of a wall against candidates from .. to-1 of its list (or,
// without a list, against particles from .. to-1), in order: forces added to
// the particles, the wall's share summed per block of kWallBlock particles
// into sums[block].
void Simulation::primitive_run(const WallPart& part, std::size_t from, std::size_t to, double history_dt,
                               WallBlockSum* sums, std::size_t& contacts, double& max_ratio) {
  Particles& p = particles_;
  const Wall& wall = walls_[part.wall];
  const Primitive& prim = wall.primitives[part.primitive];
  const WallPoseView view(wall);
  auto& hist = wall_hist_[part.slot];
  auto& touching = wall_touching_[part.slot];
  // Touching candidates are staged in order and their law evaluated on SIMD
  // lanes (wall_batch.hpp), then added in that order.
  WallBatch batch(p, materials_, wall.species, wall.pose.angular_velocity, hist.data(), history_dt);
  auto apply = [&] {
    batch.evaluate();
    for (std::size_t b = 0; b < batch.size(); ++b) {
      const auto i = static_cast<std::size_t>(batch.i(b));
      const Vec3 f = batch.force(b);
      p.force[i] += f;
      p.torque[i] += batch.torque_i(b);
      WallBlockSum& sum = sums[i / kWallBlock];
      sum.force -= f;
      sum.torque += cross(batch.contact_point(b) - view.ref, -f) + batch.torque_j(b);
    }
    contacts += batch.size();
    batch.clear();
  };
  if (prim.kind == PrimitiveKind::Plane && view.identity) {
    // A plane in place, the common case (boxes, floors): touch()'s plane
    // branch inline, and the candidates staged without a branch on touching,
    // which is as likely as not near a wall (as in the pair loop). The same
    // numbers as the general loop below.
    for (std::size_t q = from; q < to; ++q) {
      const std::size_t i = part.list ? static_cast<std::size_t>(part.list[q]) : q;
      const Vec3 x = p.x[i];
      const double r = p.radius[i];
      const double d = dot(x - prim.point, prim.normal);
      const bool hit = !(d >= r);
      Vec3 normal, cp, wall_velocity;
      wall_side(view, prim.normal, x - prim.normal * d, normal, cp, wall_velocity);
      batch.stage_if(hit, static_cast<std::int32_t>(i), normal, cp, wall_velocity, r - d);
      const std::uint8_t was = touching[i];
      touching[i] = hit;
      if (was > static_cast<std::uint8_t>(hit)) hist[i] = ContactHistory{};  // ended: forget its history
      if (batch.full()) apply();
    }
    apply();
    max_ratio = std::max(max_ratio, batch.max_overlap_ratio());
    return;
  }
  for (std::size_t q = from; q < to; ++q) {
    const std::size_t i = part.list ? static_cast<std::size_t>(part.list[q]) : q;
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
    if (batch.full()) apply();
  }
  apply();
  max_ratio = std::max(max_ratio, batch.max_overlap_ratio());
}

bool Simulation::wall_forces(double history_dt, bool kick) {
  Particles& p = particles_;
  const std::size_t n = p.size();
  // The primitives of the active walls that are not meshes, in wall order.
  wall_parts_.clear();
  bool any_mesh = false;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    wall.force = {};
    wall.torque = {};
    if (!wall.active) continue;
    if (wall.mesh) {
      any_mesh = true;
      continue;
    }
    // A wall switched on since the last rebuild has no list yet.
    const bool use_list = w < candidates_valid_.size() && candidates_valid_[w];
    for (std::size_t k = 0; k < wall.primitives.size(); ++k) {
      const std::size_t slot = wall_prim_offset_[w] + k;
      wall_parts_.push_back({w, k, slot, use_list ? wall_candidates_[slot].data() : nullptr,
                             use_list ? wall_candidates_[slot].size() : n});
    }
  }
  // Each thread takes a range of particles: their candidates of every
  // primitive in turn, in runs of kWallRun particles, and then, when the forces
  // are complete (no mesh wall is left to add to them), the run's second
  // half-kick while it is in cache. A candidate list is ascending, so a run's
  // candidates are one stretch of it. Every particle thus adds its wall forces
  // in wall order whatever the thread count. A wall's total is summed per
  // block of kWallBlock particles and then over blocks in order, and the
  // ranges are cut between blocks, so it does not depend on the thread count
  // either. The ranges follow the threads' measured speeds here (their own
  // RangeBalance: the floor's candidates are the lowest particles, so equal
  // ranges are not equal work).
  const bool fuse = kick && !any_mesh;
  if (fuse) refresh_kick_factors();
  const std::size_t blocks = (n + kWallBlock - 1) / kWallBlock;
  const std::size_t parts = wall_parts_.size();
  wall_block_sums_.assign(parts * blocks, WallBlockSum{});
  const int ranges = threads_ > 1 && n > 1000 ? threads_ : 1;
  if (step_ % 50 == 0) wall_balance_.update();
  wall_balance_.cut(ranges, n, kWallBlock, wall_cut_);
  // Runs of the ranges, taken by whichever thread is free (chunk_queue.hpp);
  // a range starts at a block, so every run is whole blocks.
  wall_chunks_.reset(wall_cut_, kWallRun);
  range_contacts_.assign(ranges, 0);
  range_max_ratio_.assign(ranges, 0.0);
  parallel_for(ranges, static_cast<std::size_t>(ranges), [&](std::size_t t) {
    const auto start = RangeBalance::Clock::now();
    std::size_t lo, hi, done = 0;
    while (wall_chunks_.next(t, lo, hi)) {
      done += hi - lo;
      for (std::size_t q = 0; q < parts; ++q) {
        const WallPart& part = wall_parts_[q];
        std::size_t from = lo, to = hi;
        if (part.list) {
          const std::int32_t* end = part.list + part.count;
          from = static_cast<std::size_t>(std::lower_bound(part.list, end, static_cast<std::int32_t>(lo)) - part.list);
          to = static_cast<std::size_t>(std::lower_bound(part.list + from, end, static_cast<std::int32_t>(hi)) -
                                        part.list);
        }
        if (from < to)
          primitive_run(part, from, to, history_dt, &wall_block_sums_[q * blocks], range_contacts_[t],
                        range_max_ratio_[t]);
      }
      if (fuse) second_half_kick(lo, hi);
    }
    if (ranges > 1)
      wall_balance_.record(static_cast<int>(t), std::chrono::duration<double>(RangeBalance::Clock::now() - start).count(),
                           static_cast<double>(done) / static_cast<double>(n));
  });
  std::size_t contacts = 0;
  double max_ratio = 0;
  for (int t = 0; t < ranges; ++t) {
    contacts += range_contacts_[t];
    max_ratio = std::max(max_ratio, range_max_ratio_[t]);
  }
  for (std::size_t q = 0; q < parts; ++q) {
    Wall& wall = walls_[wall_parts_[q].wall];
    for (std::size_t b = 0; b < blocks; ++b) {
      wall.force += wall_block_sums_[q * blocks + b].force;
      wall.torque += wall_block_sums_[q * blocks + b].torque;
    }
  }
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].active && walls_[w].mesh) mesh_wall_forces(w, history_dt, contacts, max_ratio);
  stats_.wall_contacts = contacts;
  stats_.max_overlap_ratio = std::max(stats_.max_overlap_ratio, max_ratio);
  return fuse;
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
