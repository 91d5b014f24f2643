// Particle-wall forces.
//
// Each wall checks only the particles on its candidate lists (below). Each
// thread takes a range of particles and, for them, each (wall, primitive) in
// order, so every particle adds its wall forces in the same order whatever the
// thread count; a wall's total force and torque are summed per fixed block of
// particles and then over blocks in order, so the totals do not depend on the
// thread count either. A run's mesh-wall contacts come after its other
// walls' (mesh_wall_forces.hpp).
#include "sim/wall_forces.hpp"

#include <algorithm>
#include <chrono>

#include "contact/contact_law.hpp"
#include "core/parallel.hpp"
#include "sim/wall_batch.hpp"
#include "sim/wall_contact.hpp"

namespace demix {

int WallForces::add(Wall w, std::size_t particles, double time) {
  offset_.push_back(slots_.size());
  for (std::size_t k = 0; k < w.slots(); ++k) slots_.emplace_back(particles);
  if (w.mesh) w.triangle_force.assign(w.mesh->mesh().size(), 0.0);
  w.set_pose(pose_at(w.motion, time, tables_));
  walls_.push_back(std::move(w));
  return static_cast<int>(walls_.size()) - 1;
}

void WallForces::add_particle() {
  for (WallSlot& s : slots_) s.add_particle();
}

void WallForces::compact_candidates(const std::vector<std::int64_t>& old_to_new) {
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    if (!has_list(w)) continue;
    const std::size_t base = offset_[w];
    if (walls_[w].mesh) {
      mesh_.compact(w, old_to_new, candidates_[base]);
      continue;
    }
    for (std::size_t k = 0; k < walls_[w].primitives.size(); ++k) {
      auto& list = candidates_[base + k];
      std::size_t kept = 0;
      for (const std::int32_t i : list)
        if (old_to_new[static_cast<std::size_t>(i)] >= 0)
          list[kept++] = static_cast<std::int32_t>(old_to_new[static_cast<std::size_t>(i)]);
      list.resize(kept);
    }
  }
}

// Each slot on its own thread: alone, the pour benchmark's two meshes' slots
// kept the other thread idle for 0.06 s of its 4.6 s.
void WallForces::reorder(const std::vector<std::int64_t>& order, int threads) {
  parallel_for(
      threads, slots_.size(), [&](std::size_t k) { slots_[k].reorder(order); }, Schedule::Dynamic);
}

void WallForces::refresh_poses(double time) {
  for (Wall& w : walls_) w.set_pose(pose_at(w.motion, time, tables_));
}

// Candidate lists. Every active wall keeps, per primitive, the particles
// within their radius plus the skin of it at the last neighbour-list build,
// with the wall at its pose then. The list stays valid while no particle has
// moved more than half the skin (the neighbour list's own rule) and no point of
// the wall near the particles has moved more than half the skin
// (walls_moved_too_far): a particle not on the list cannot reach the wall.
void WallForces::build_candidates(const Particles& p, double skin, int threads) {
  candidates_.assign(slots_.size(), {});
  candidate_pose_.assign(walls_.size(), Pose{});
  candidate_reach_.assign(walls_.size(), 0.0);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& wall = walls_[w];
    if (!wall.active) continue;
    candidate_pose_[w] = wall.pose;
    // How far from the wall's reference point the particles reach: a rotation
    // by an angle moves the wall's points there by at most angle * reach.
    // Walls about one point (a drum's shell, caps and lifters) share it.
    const Vec3 ref = wall.reference_point();
    std::size_t same = 0;
    while (same < w && !(walls_[same].active && walls_[same].reference_point() == ref)) ++same;
    if (same < w) {
      candidate_reach_[w] = candidate_reach_[same];
    } else {
      // A maximum, whatever the split: on the threads (alone it was 1 % of
      // the pour benchmark on two).
      const std::size_t n = p.size();
      const std::size_t chunks = chunk_count(threads, n, kThreadedScanFrom);
      chunk_reach_.assign(chunks, 0.0);
      for_chunks(threads, n, chunks, [&](std::size_t c, std::size_t from, std::size_t to) {
        double reach = 0;
        for (std::size_t i = from; i < to; ++i) reach = std::max(reach, norm(p.x[i] - ref) + p.radius[i] + skin);
        chunk_reach_[c] = reach;
      });
      candidate_reach_[w] = *std::max_element(chunk_reach_.begin(), chunk_reach_.end());
    }
    const std::size_t base = offset_[w];
    if (wall.mesh) {
      mesh_.collect(w, wall, p, skin, true, candidates_[base], threads);
      continue;
    }
    // Chunks of particles on the threads, their lists joined in chunk order:
    // the lists of one thread's loop.
    const std::size_t n = p.size(), primitives = wall.primitives.size();
    const std::size_t chunks = chunk_count(threads, n, kThreadedScanFrom, 4);
    chunk_lists_.resize(std::max(chunk_lists_.size(), chunks * primitives));
    for_chunks(
        threads, n, chunks,
        [&](std::size_t c, std::size_t from, std::size_t to) {
          for (std::size_t k = 0; k < primitives; ++k) {
            auto& list = chunk_lists_[c * primitives + k];
            list.clear();
            const std::size_t slot = base + k;
            for (std::size_t i = from; i < to; ++i) {
              if (p.shaped[i]) continue;  // a superquadric: the shape path's (shape_wall_forces.hpp)
              if (touch(wall.primitives[k], wall.to_local(p.x[i]), p.radius[i] + skin)) {
                list.push_back(static_cast<std::int32_t>(i));
              } else if (slots_[slot].touching[i]) {
                slots_[slot].forget(i);
              }
            }
          }
        },
        Schedule::Dynamic);
    for (std::size_t k = 0; k < primitives; ++k)
      for (std::size_t c = 0; c < chunks; ++c) {
        const auto& part = chunk_lists_[c * primitives + k];
        candidates_[base + k].insert(candidates_[base + k].end(), part.begin(), part.end());
      }
  }
  candidates_valid_.assign(walls_.size(), 0);
  for (std::size_t w = 0; w < walls_.size(); ++w) candidates_valid_[w] = walls_[w].active;
  shapes_.build(walls_, p, skin);
}

bool WallForces::can_append() const {
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& wall = walls_[w];
    if (!wall.active) continue;
    if (!has_list(w) || w >= candidate_pose_.size()) return false;
    // A wall that moved since its lists were built: a particle tested now
    // would be tested against another pose than the rule's.
    if (!(wall.pose.displacement == candidate_pose_[w].displacement) || wall.pose.angle != candidate_pose_[w].angle)
      return false;
  }
  return true;
}

void WallForces::append_candidates(const Particles& p, std::size_t first_new, double skin) {
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& wall = walls_[w];
    if (!wall.active) continue;
    const std::size_t base = offset_[w];
    if (wall.mesh) {
      mesh_.append(w, wall, p, skin, first_new, candidates_[base]);
      continue;
    }
    for (std::size_t k = 0; k < wall.primitives.size(); ++k)
      for (std::size_t i = first_new; i < p.size(); ++i)
        if (touch(wall.primitives[k], wall.to_local(p.x[i]), p.radius[i] + skin))
          candidates_[base + k].push_back(static_cast<std::int32_t>(i));
  }
}

void WallForces::restore_after_load(const Particles& p, double skin) {
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].mesh && has_list(w)) mesh_.collect(w, walls_[w], p, 2 * skin, false, candidates_[offset_[w]]);
  shapes_.build(walls_, p, 2 * skin);
}

bool WallForces::moved_too_far(double skin) const {
  const double limit = 0.5 * skin;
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
// the particles, the wall's share summed per block of kBlock particles
// into sums[block].
void WallForces::primitive_run(Particles& p, const MaterialTable& materials, const Part& part, std::size_t from,
                               std::size_t to, double history_dt, BlockSum* sums, std::size_t& contacts,
                               double& max_ratio) {
  const Wall& wall = walls_[part.wall];
  const Primitive& prim = wall.primitives[part.primitive];
  const WallPoseView view(wall);
  auto& hist = slots_[part.slot].hist;
  auto& touching = slots_[part.slot].touching;
  // Touching candidates are staged in order and their law evaluated on SIMD
  // lanes (wall_batch.hpp), then added in that order.
  WallBatch batch(p, materials, wall.species, wall.pose.angular_velocity, hist.data(), history_dt);
  auto apply = [&] {
    contacts += batch.add_to(p, view.ref, [&](std::size_t, std::size_t i, const Vec3& f, const Vec3& torque) {
      BlockSum& sum = sums[i / kBlock];
      sum.force -= f;
      sum.torque += torque;
    });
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

bool WallForces::compute(Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                         const MaterialTable& materials, double history_dt, int threads, std::int64_t step,
                         const std::function<void(std::size_t, std::size_t)>* after_run, StepStats& stats) {
  const std::size_t n = p.size();
  // The primitives of the active walls that are not meshes, in wall order.
  parts_.clear();
  meshes_.clear();
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    wall.force = {};
    wall.torque = {};
    if (!wall.active) continue;
    if (wall.mesh) {
      std::fill(wall.triangle_force.begin(), wall.triangle_force.end(), 0.0);
      const std::vector<std::int32_t>* list = has_list(w) ? &candidates_[offset_[w]] : nullptr;
      meshes_.push_back(
          {w, 0, offset_[w], list ? (list->empty() ? &kNoCandidate : list->data()) : nullptr, list ? list->size() : n});
      continue;
    }
    // A wall switched on since the last rebuild has no list yet.
    const bool use_list = has_list(w);
    for (std::size_t k = 0; k < wall.primitives.size(); ++k) {
      const std::size_t slot = offset_[w] + k;
      const std::int32_t* list = candidates_[slot].empty() ? &kNoCandidate : candidates_[slot].data();
      parts_.push_back({w, k, slot, use_list ? list : nullptr, use_list ? candidates_[slot].size() : n});
    }
  }
  // Each thread takes a range of particles: their candidates of every
  // primitive in turn, in runs of kRun particles, and then the run's second
  // half-kick while it is in cache. A candidate list is ascending, so a run's
  // candidates are one stretch of it. Every particle thus adds its wall forces
  // in wall order whatever the thread count. A wall's total is summed per
  // block of kBlock particles and then over blocks in order, and the
  // ranges are cut between blocks, so it does not depend on the thread count
  // either. The ranges follow the threads' measured speeds here (their own
  // RangeBalance: the floor's candidates are the lowest particles, so equal
  // ranges are not equal work).
  //
  // Mesh walls come after the other walls for each particle. On several
  // threads, each run's mesh contacts follow its primitives' in the loop,
  // their sums on the wall recorded per run and added in run order
  // afterwards, which is the order of one thread's sweep
  // (mesh_wall_forces.hpp). On one thread the meshes take one sweep over
  // their candidates after the loop and the kick is left to the caller: on the
  // vibrated-cylinder benchmark (bench/vibrated_cylinder) that ran 3 % faster
  // than the meshes inside the runs, whereas on two threads the meshes inside
  // the runs took the step from 1.43 s to 1.06 s (all three give the same
  // bits). Superquadrics' wall forces come after the loop, but their kick is
  // their body's (the runs' kick of their particle is a no-op).
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  const std::size_t parts = parts_.size();
  block_sums_.assign(parts * blocks, BlockSum{});
  const int ranges = threads > 1 && n >= kThreadedSweepFrom ? threads : 1;
  const bool meshes_in_runs = !meshes_.empty() && ranges > 1;
  const bool kick_in_runs = after_run && (meshes_.empty() || meshes_in_runs);
  if (meshes_in_runs) {
    if (mesh_records_.size() < blocks) mesh_records_.resize(blocks);
    for (std::size_t b = 0; b < blocks; ++b) mesh_records_[b].clear();
  }
  if (step % 50 == 0) balance_.update();
  balance_.cut(ranges, n, kBlock, cut_);
  // Runs of the ranges, taken by whichever thread is free (chunk_queue.hpp);
  // a range starts at a block, so every run is whole blocks.
  chunks_.reset(cut_, kRun);
  range_contacts_.assign(ranges, 0);
  range_max_ratio_.assign(ranges, 0.0);
  range_mesh_seconds_.assign(ranges, 0.0);
  parallel_for(ranges, static_cast<std::size_t>(ranges), [&](std::size_t t) {
    const auto start = RangeBalance::Clock::now();
    std::size_t lo, hi, done = 0;
    while (chunks_.next(t, lo, hi)) {
      done += hi - lo;
      for (std::size_t q = 0; q < parts; ++q) {
        const auto [from, to] = run_of(parts_[q], lo, hi);
        if (from < to)
          primitive_run(p, materials, parts_[q], from, to, history_dt, &block_sums_[q * blocks], range_contacts_[t],
                        range_max_ratio_[t]);
      }
      if (meshes_in_runs) {
        const auto mesh_start = RangeBalance::Clock::now();
        for (const Part& m : meshes_) {
          const auto [from, to] = run_of(m, lo, hi);
          if (from < to)  // a run starts at a block: its records' place
            mesh_.run(m.wall, walls_[m.wall], p, materials, m.list ? &candidates_[m.slot] : nullptr, &slots_[m.slot],
                      history_dt, from, to, &mesh_records_[lo / kBlock], range_contacts_[t], range_max_ratio_[t]);
        }
        range_mesh_seconds_[t] += std::chrono::duration<double>(RangeBalance::Clock::now() - mesh_start).count();
      }
      if (kick_in_runs) (*after_run)(lo, hi);
    }
    if (ranges > 1)
      balance_.record(static_cast<int>(t), std::chrono::duration<double>(RangeBalance::Clock::now() - start).count(),
                      static_cast<double>(done) / static_cast<double>(n));
  });
  std::size_t contacts = 0;
  double max_ratio = 0;
  for (int t = 0; t < ranges; ++t) {
    contacts += range_contacts_[t];
    max_ratio = std::max(max_ratio, range_max_ratio_[t]);
  }
  for (std::size_t q = 0; q < parts; ++q) {
    Wall& wall = walls_[parts_[q].wall];
    for (std::size_t b = 0; b < blocks; ++b) {
      wall.force += block_sums_[q * blocks + b].force;
      wall.torque += block_sums_[q * blocks + b].torque;
    }
  }
  using Clock = std::chrono::steady_clock;
  const auto mesh_start = Clock::now();
  if (meshes_in_runs)
    for (std::size_t b = 0; b < blocks; ++b) MeshWallForces::add_records(walls_, mesh_records_[b]);
  else
    for (const Part& m : meshes_)
      mesh_.run(m.wall, walls_[m.wall], p, materials, m.list ? &candidates_[m.slot] : nullptr, &slots_[m.slot],
                history_dt, 0, m.count, nullptr, contacts, max_ratio);
  // The mesh walls' share of the loop's wall time: the threads' mean time
  // in their mesh runs (they ran side by side), and the records' sums.
  double mesh_seconds = 0;
  for (int t = 0; t < ranges; ++t) mesh_seconds += range_mesh_seconds_[t] / ranges;
  const auto shape_start = Clock::now();
  shapes_.compute(walls_, offset_, slots_, p, b, shapes, materials, history_dt, threads, contacts, max_ratio);
  stats.mesh_wall_seconds = mesh_seconds + std::chrono::duration<double>(shape_start - mesh_start).count();
  stats.shape_wall_seconds = std::chrono::duration<double>(Clock::now() - shape_start).count();
  stats.wall_contacts = contacts;
  stats.max_overlap_ratio = std::max(stats.max_overlap_ratio, max_ratio);
  return kick_in_runs;
}

// The stretch of a part's candidates (or of all particles, without a list)
// that lies in particles lo .. hi-1: its lists are ascending.
std::pair<std::size_t, std::size_t> WallForces::run_of(const Part& part, std::size_t lo, std::size_t hi) {
  if (!part.list) return {lo, hi};
  const std::int32_t* end = part.list + part.count;
  const auto from =
      static_cast<std::size_t>(std::lower_bound(part.list, end, static_cast<std::int32_t>(lo)) - part.list);
  const auto to =
      static_cast<std::size_t>(std::lower_bound(part.list + from, end, static_cast<std::int32_t>(hi)) - part.list);
  return {from, to};
}

}  // namespace demix
