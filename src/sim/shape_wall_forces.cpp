#include "sim/shape_wall_forces.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <vector>

#include "contact/contact_law.hpp"
#include "core/parallel.hpp"
#include "shape/superquadric_primitive.hpp"
#include "shape/superquadric_wall.hpp"
#include "sim/wall_contact.hpp"

namespace demix {
namespace {

// The particle's contact with a wall, in the world frame, through the law.
struct WallHit {
  ContactGeometry g;
  Vec3 cp, lever;  // the contact point on the wall; centre of mass to the particle's deepest point
};

WallHit wall_hit(const WallPoseView& view, const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                 std::size_t i, const Vec3& normal, const Vec3& point, const Vec3& particle_point, double overlap,
                 bool rolling_inertia) {
  WallHit h;
  Vec3 n, wall_velocity;
  wall_side(view, normal, point, n, h.cp, wall_velocity);
  const Vec3 pp = view.identity ? particle_point : view.wall.to_world(particle_point);
  const auto k = static_cast<std::size_t>(p.body[i]);
  const double r_eq = b.radius_eq[k];
  h.lever = pp - p.x[i];
  ContactGeometry& g = h.g;
  g.normal = n;
  g.overlap = overlap;
  g.r_eff = shape_contact_radius(shapes[p.species[i]], &b.superquadric[k], rotate_inverse(b.q[k], h.lever), r_eq,
                                 nullptr, {}, 0.0);
  g.m_eff = p.mass[i];
  g.arm_i = 0;
  g.arm_j = 0;
  if (rolling_inertia) g.inertia_roll = p.inertia[i] + p.mass[i] * norm2(h.lever);
  g.v_rel = p.v[i] + cross(p.omega[i], h.lever) - wall_velocity;
  g.omega_rel = p.omega[i] - view.wall.pose.angular_velocity;
  return h;
}

Mat3 wall_rotation(const Wall& w) {
  return Mat3::from_columns(w.dir_to_world({1, 0, 0}), w.dir_to_world({0, 1, 0}), w.dir_to_world({0, 0, 1}));
}

}  // namespace

PlacedSuperquadric ShapeWallForces::local_pose(const Wall& wall, const Mat3& to_local, const Particles& p,
                                               const Bodies& b, std::size_t i) {
  const auto k = static_cast<std::size_t>(p.body[i]);
  return {&b.superquadric[k], wall.to_local(p.x[i]), to_local * to_matrix(b.q[k])};
}

void ShapeWallForces::build(const std::vector<Wall>& walls, const Particles& p, double margin) {
  any_ = std::any_of(p.shaped.begin(), p.shaped.end(), [](std::uint8_t s) { return s != 0; });
  candidates_.assign(walls.size(), {});
  tri_start_.assign(walls.size(), {});
  tris_.assign(walls.size(), {});
  adjacent_.assign(walls.size(), {});
  near_.assign(walls.size(), {});
  if (!any_) return;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    if (!wall.active) continue;
    auto& list = candidates_[w];
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!p.shaped[i]) continue;
      const Vec3 xl = wall.to_local(p.x[i]);
      const double reach = p.radius[i] + margin;  // the bounding radius
      if (wall.mesh) {
        if (tri_start_[w].empty()) tri_start_[w].push_back(0);
        if (wall.mesh->near_triangles(xl, reach, tris_[w]) == 0) continue;
        const auto first = static_cast<std::size_t>(tri_start_[w].back());
        tri_start_[w].push_back(static_cast<std::int32_t>(tris_[w].size()));
        // Each candidate triangle's neighbours among the particle's candidates
        // (ascending, so by bisection), for superquadric_mesh_contacts.
        const std::int32_t *ids = tris_[w].data() + first, *end = tris_[w].data() + tris_[w].size();
        for (const std::int32_t* t = ids; t < end; ++t) {
          std::array<int, 3> adj;
          for (int e = 0; e < 3; ++e) {
            const std::int32_t o = wall.mesh->neighbour(static_cast<std::size_t>(*t), e);
            const std::int32_t* at = o < 0 ? end : std::lower_bound(ids, end, o);
            adj[static_cast<std::size_t>(e)] = at < end && *at == o ? static_cast<int>(at - ids) : -1;
          }
          adjacent_[w].push_back(adj);
        }
        list.push_back(static_cast<std::int32_t>(i));
        continue;
      }
      // Which of the wall's primitives the particle is near (a box's floor, not
      // its four sides): contacts_of tests those only.
      std::uint32_t near = 0;
      for (std::size_t k = 0; k < wall.primitives.size(); ++k)
        if (touch(wall.primitives[k], xl, reach)) near |= k < kMaskBits ? 1u << k : ~0u << (kMaskBits - 1);
      if (near != 0) {
        list.push_back(static_cast<std::int32_t>(i));
        near_[w].push_back(near);
      }
    }
  }
}

int ShapeWallForces::contacts_of(const Wall& wall, std::size_t w, std::size_t q, const PlacedSuperquadric& local,
                                 Found* out, NarrowPhaseTally& tally) const {
  int n = 0;
  if (!wall.mesh) {
    const std::uint32_t near = near_[w][q];
    for (std::size_t k = 0; k < wall.primitives.size(); ++k) {
      // A primitive the particle was not near at the lists' build is out of
      // its reach until the next (as the particles not in the list at all).
      if (!(near >> std::min(k, kMaskBits - 1) & 1u)) continue;
      const SurfaceContact c = superquadric_touch(wall.primitives[k], local);
      tally.add(c.counts);
      if (c.touching && n < kMaxFound) out[n++] = {c.normal, c.point, c.particle_point, c.overlap, -1, static_cast<int>(k)};
    }
    return n;
  }
  // A mesh: its candidate triangles, resolved (superquadric_mesh_contacts).
  const MeshSurface& mesh = *wall.mesh;
  thread_local std::vector<std::array<Vec3, 3>> tri;
  thread_local std::vector<Vec3> normals;
  thread_local std::vector<NarrowPhaseCounts> counts;
  const int count = tri_start_[w][q + 1] - tri_start_[w][q];
  if (tri.size() < static_cast<std::size_t>(count)) {
    tri.resize(static_cast<std::size_t>(count));
    normals.resize(static_cast<std::size_t>(count));
    counts.resize(static_cast<std::size_t>(count));
  }
  // The mesh's own corners and unit normals (the numbers the kernel would
  // compute: a cross product, a square root and a division per candidate
  // triangle saved).
  const std::int32_t* ids = tris_[w].data() + tri_start_[w][q];
  for (int k = 0; k < count; ++k) {
    tri[k] = mesh.corners(static_cast<std::size_t>(ids[k]));
    normals[k] = mesh.normal(static_cast<std::size_t>(ids[k]));
  }
  MeshHit hit[Wall::kMeshSlots];
  const int found = superquadric_mesh_contacts(local, tri.data(), adjacent_[w].data() + tri_start_[w][q], count, hit,
                                               Wall::kMeshSlots, counts.data(), normals.data());
  for (int k = 0; k < count; ++k) tally.add(counts[k]);
  for (int k = 0; k < found; ++k) {
    const SurfaceContact& c = hit[k].contact;
    out[n++] = {c.normal, c.point, c.particle_point, c.overlap, tris_[w][tri_start_[w][q] + hit[k].index], 0};
  }
  return n;
}

// What one contact adds: to its particle (force, torque) and to its wall
// (minus the force, the torque about the wall's reference point, and a mesh
// triangle's normal load). Adder is Direct (added at once: one thread) or
// Recorded (kept in order, added after the threads: the same operations in
// the same order, so the same bits).
struct ShapeWallForces::Direct {
  Particles& p;
  void add(Wall& wall, std::size_t, std::size_t i, const Vec3& force, const Vec3& torque, const Vec3& wall_torque,
           std::int32_t triangle, double normal_force) {
    p.force[i] += force;
    p.torque[i] += torque;
    wall.force -= force;
    wall.torque += wall_torque;
    if (triangle >= 0) wall.triangle_force[triangle] += normal_force;
  }
};

struct ShapeWallForces::Recorded {
  std::vector<Record>& out;
  void add(Wall&, std::size_t w, std::size_t i, const Vec3& force, const Vec3& torque, const Vec3& wall_torque,
           std::int32_t triangle, double normal_force) {
    out.push_back({force, torque, wall_torque, normal_force, static_cast<std::int32_t>(i),
                   static_cast<std::int32_t>(w), triangle});
  }
};

template <class Adder>
void ShapeWallForces::candidate(std::vector<Wall>& walls, std::size_t w, std::size_t q, const WallPoseView& view,
                                const Mat3& to_local, WallSlot* slot, Particles& p, const Bodies& b,
                                const std::vector<SpeciesShape>& shapes, const MaterialTable& m, double history_dt,
                                Adder& adder, Sums& sums) const {
  constexpr int K = Wall::kMeshSlots;
  Wall& wall = walls[w];
  const auto& list = candidates_[w];
  // The candidates are a sparse subset of the particles (those near the
  // wall), which the hardware's prefetcher does not follow: their pose and
  // their history slots are asked for a few candidates ahead.
  const std::size_t slots_here = wall.mesh ? static_cast<std::size_t>(K) : wall.primitives.size();
  constexpr std::size_t kAhead = 8;
  if (q + kAhead < list.size()) {
    const auto a = static_cast<std::size_t>(list[q + kAhead]);
    const auto ka = static_cast<std::size_t>(p.body[a]);
    __builtin_prefetch(&p.x[a]);
    __builtin_prefetch(&b.q[ka]);
    __builtin_prefetch(&b.superquadric[ka]);
    __builtin_prefetch(&p.v[a]);
    __builtin_prefetch(&p.omega[a]);
    for (std::size_t k = 0; k < slots_here; ++k) {
      __builtin_prefetch(&slot[k].touching[a]);
      __builtin_prefetch(&slot[k].hist[a]);
    }
  }
  const auto i = static_cast<std::size_t>(list[q]);
  const PairParams& law = m.pair(p.species[i], wall.species);
  Found found[kMaxFound];
  const int n = contacts_of(wall, w, q, local_pose(wall, to_local, p, b, i), found, sums.tally);
  // History slots: a primitive's own; a mesh's matched by normal.
  int slot_of[kMaxFound];
  if (!wall.mesh) {
    for (int c = 0; c < n; ++c) slot_of[c] = found[c].primitive;
    for (std::size_t k = 0; k < wall.primitives.size(); ++k) {
      bool hit = false;
      for (int c = 0; c < n && !hit; ++c) hit = found[c].primitive == static_cast<int>(k);
      if (!hit && slot[k].touching[i]) slot[k].forget(i);
    }
  } else {
    match_slots<K>(slot, i, found, n, slot_of);
  }
  const auto k = static_cast<std::size_t>(p.body[i]);
  const double r_eq = b.radius_eq[k];
  for (int c = 0; c < n; ++c) {
    WallSlot& s = slot[slot_of[c]];
    if (!s.touching[i]) s.hist[i] = ContactHistory{};
    s.touching[i] = 1;
    s.normal[i] = found[c].normal;
    const WallHit h = wall_hit(view, p, b, shapes, i, found[c].normal, found[c].point, found[c].particle_point,
                               found[c].overlap, law.rolling == RollingLaw::Epsd);
    const ContactResult r = evaluate_contact(law, h.g, s.hist[i], history_dt);
    adder.add(wall, w, i, r.force, r.torque_i + cross(h.lever, r.force), cross(h.cp - view.ref, -r.force) + r.torque_j,
              wall.mesh ? found[c].triangle : -1, std::fabs(r.normal_force));
    ++sums.contacts;
    ++sums.tally.contacts;
    sums.max_ratio = std::max(sums.max_ratio, found[c].overlap / r_eq);
  }
}

void ShapeWallForces::compute(std::vector<Wall>& walls, const std::vector<std::size_t>& offset,
                              std::vector<WallSlot>& slots, Particles& p, const Bodies& b,
                              const std::vector<SpeciesShape>& shapes, const MaterialTable& m, double history_dt,
                              int threads, std::size_t& contacts, double& max_ratio) {
  if (!any_) return;
  const auto start = std::chrono::steady_clock::now();
  // Every active wall's candidates as one sequence, wall after wall.
  const std::size_t walls_here = std::min(walls.size(), candidates_.size());
  item_start_.assign(walls_here + 1, 0);
  views_.clear();
  to_local_.clear();
  for (std::size_t w = 0; w < walls_here; ++w) {
    item_start_[w + 1] = item_start_[w] + (walls[w].active ? candidates_[w].size() : 0);
    views_.emplace_back(walls[w]);
    to_local_.push_back(transpose(wall_rotation(walls[w])));  // once per wall, not per particle
  }
  const std::size_t items = item_start_[walls_here];
  auto each = [&](std::size_t from, std::size_t to, auto& adder, Sums& sums) {
    std::size_t w = static_cast<std::size_t>(std::upper_bound(item_start_.begin(), item_start_.end(), from) -
                                             item_start_.begin()) - 1;
    for (std::size_t e = from; e < to; ++e) {
      while (e >= item_start_[w + 1]) ++w;
      candidate(walls, w, e - item_start_[w], views_[w], to_local_[w], &slots[offset[w]], p, b, shapes, m,
                history_dt, adder, sums);
    }
  };
  const std::size_t chunks = chunk_count(threads, items, kThreadedShapeWallsFrom, 8);
  if (chunks == 1) {
    Sums sums;
    Direct direct{p};
    each(0, items, direct, sums);
    contacts += sums.contacts;
    max_ratio = std::max(max_ratio, sums.max_ratio);
    tally_.merge(sums.tally);
  } else {
    // On the threads each candidate's contacts are recorded, then added in
    // the order one thread adds them: a particle near several walls, and
    // every wall's sums, see the same operations in the same order.
    chunk_records_.resize(chunks);
    chunk_sums_.assign(chunks, Sums{});
    for_chunks(
        threads, items, chunks,
        [&](std::size_t c, std::size_t from, std::size_t to) {
          chunk_records_[c].clear();
          Recorded recorded{chunk_records_[c]};
          Sums sums;  // stored once at the end (the chunks' sums share cache lines)
          each(from, to, recorded, sums);
          chunk_sums_[c] = sums;
        },
        Schedule::Dynamic);
    Direct direct{p};
    for (std::size_t c = 0; c < chunks; ++c) {
      for (const Record& r : chunk_records_[c])
        direct.add(walls[static_cast<std::size_t>(r.wall)], 0, static_cast<std::size_t>(r.particle), r.force,
                   r.torque, r.wall_torque, r.triangle, r.normal_force);
      contacts += chunk_sums_[c].contacts;
      max_ratio = std::max(max_ratio, chunk_sums_[c].max_ratio);
      tally_.merge(chunk_sums_[c].tally);
    }
  }
  tally_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void ShapeWallForces::census(const std::vector<Wall>& walls, const std::vector<std::size_t>& offset,
                             const std::vector<WallSlot>& slots, const Particles& p, const Bodies& b,
                             const std::vector<SpeciesShape>& shapes, const MaterialTable& m,
                             std::vector<ContactRecord>& out) const {
  if (!any_) return;
  NarrowPhaseTally ignored;
  for (std::size_t w = 0; w < walls.size() && w < candidates_.size(); ++w) {
    const Wall& wall = walls[w];
    if (!wall.active) continue;
    const WallPoseView view(wall);
    const Mat3 to_local = transpose(wall_rotation(wall));  // once per wall, not per particle
    const WallSlot* slot = &slots[offset[w]];
    const auto& list = candidates_[w];
    for (std::size_t q = 0; q < list.size(); ++q) {
      const auto i = static_cast<std::size_t>(list[q]);
      const PairParams& law = m.pair(p.species[i], wall.species);
      Found found[kMaxFound];
      const int n = contacts_of(wall, w, q, local_pose(wall, to_local, p, b, i), found, ignored);
      for (int c = 0; c < n; ++c) {
        ContactHistory h{};
        if (!wall.mesh) {
          if (slot[found[c].primitive].touching[i]) h = slot[found[c].primitive].hist[i];
        } else {
          for (int s = 0; s < Wall::kMeshSlots; ++s)
            if (slot[s].touching[i] && dot(slot[s].normal[i], found[c].normal) > 0.8) {
              h = slot[s].hist[i];
              break;
            }
        }
        const WallHit hit = wall_hit(view, p, b, shapes, i, found[c].normal, found[c].point, found[c].particle_point,
                                     found[c].overlap, law.rolling == RollingLaw::Epsd);
        const ContactResult r = evaluate_contact(law, hit.g, h, 0.0);
        out.push_back({static_cast<std::int32_t>(i), -1 - static_cast<std::int32_t>(w), hit.cp, hit.g.normal,
                       r.normal_force});
      }
    }
  }
}

}  // namespace demix
