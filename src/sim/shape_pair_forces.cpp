#include "sim/shape_pair_forces.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <type_traits>

#include "contact/contact_law.hpp"
#include "core/lane_math.hpp"
#include "core/parallel.hpp"

namespace demix {
namespace {

constexpr std::uint64_t kLow = 0xffffffffu;

// Every particle's ShapeMember (header), once per step: its volume-equivalent
// radius (a sphere's radius) once rather than twice per contact (a cube root
// each), and every superquadric's placement (its rotation matrix from its
// quaternion) once rather than once per pair it is in (four on the settled bed).
// Only the particles in some shape pair (in_pairs, by particle) get theirs: a
// bed of many spheres and a few superquadrics writes a record for the spheres
// beside the superquadrics only.
void per_particle(const Particles& p, const Bodies& b, int threads, const std::vector<std::uint8_t>& in_pairs,
                  std::vector<ShapeMember>& members) {
  const std::size_t n = p.size();
  members.resize(n);
  for_chunks(threads, n, chunk_count(threads, n, kThreadedScanFrom),
             [&](std::size_t, std::size_t from, std::size_t to) {
               // Bodies of one shape share one copy of it: each body keeps its
               // own, and the pairs' loops, which read a shape for every pair,
               // then waited on as many cache lines as there are bodies.
               const Superquadric* shared = nullptr;
               for (std::size_t i = from; i < to; ++i) {
                 if (i >= in_pairs.size() || !in_pairs[i]) continue;
                 ShapeMember& s = members[i];
                 s.v = p.v[i];
                 s.omega = p.omega[i];
                 s.radius = p.radius[i];
                 s.mass = p.mass[i];
                 s.species = p.species[i];
                 s.shaped = p.shaped[i];
                 if (!p.shaped[i]) {
                   s.placed = PlacedSuperquadric{nullptr, p.x[i], Mat3::identity()};
                   s.r_eq = p.radius[i];
                   continue;
                 }
                 const auto k = static_cast<std::size_t>(p.body[i]);
                 s.r_eq = b.radius_eq[k];
                 const Superquadric& own = b.superquadric[k];
                 if (!shared || *shared != own) shared = &own;
                 // p.x[i] is the body's centre, b.x[k] + 0 (RigidBodyVerlet::place: the
                 // same number, a zero coordinate's sign aside), which stage() takes
                 // as the pair's lever arms' origin too.
                 s.placed = place(*shared, p.x[i], b.q[k]);
               }
             });
}

// Pairs that touched at the last step, waiting for touching_on_lanes
// (B: the second body's type; swap: the pair's i is the sphere).
template <class B>
struct TouchingBatch {
  const PlacedSuperquadric* first[kLanes];
  const B* second[kLanes];
  PairWarmStart* warm[kLanes];
  std::size_t which[kLanes];
  std::uint8_t swap[kLanes];
  int filled = 0;
};

}  // namespace

double shape_contact_radius(const SpeciesShape& shape_i, const Superquadric* sq_i, const Vec3& point_in_i, double r_eq_i,
                            const Superquadric* sq_j, const Vec3& point_in_j, double r_eq_j) {
  // R* of the volume-equivalent spheres; a wall (r_eq_j = 0) is flat.
  const double r_vol = r_eq_j > 0 ? r_eq_i * r_eq_j / (r_eq_i + r_eq_j) : r_eq_i;
  if (shape_i.contact_radius == ContactRadius::VolumeEquivalent) return r_vol;
  const CurvatureKind kind =
      shape_i.contact_radius == ContactRadius::MeanCurvature ? CurvatureKind::Mean : CurvatureKind::Gaussian;
  const double ki = sq_i ? contact_curvature(*sq_i, point_in_i, kind) : 1 / r_eq_i;
  const double kj = r_eq_j > 0 ? (sq_j ? contact_curvature(*sq_j, point_in_j, kind) : 1 / r_eq_j) : 0.0;
  return curvature_limited_radius(ki, kj, r_vol, shape_i.curvature_cap);
}

void ShapePairForces::follow(const NeighborList& nlist) {
  if (nlist.builds() == builds_seen_ && !remapped_) return;
  builds_seen_ = nlist.builds();
  remapped_ = false;
  const std::vector<std::uint64_t>& keys = nlist.shape_pairs();
  std::vector<Pair> next(keys.size());
  std::size_t c = 0;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    while (c < pairs_.size() && pairs_[c].key < keys[k]) ++c;
    if (c < pairs_.size() && pairs_[c].key == keys[k]) next[k] = pairs_[c];
    next[k].key = keys[k];
  }
  pairs_ = std::move(next);
  mark_members();
}

void ShapePairForces::mark_members() {
  std::size_t n = 0;
  for (const Pair& q : pairs_) n = std::max<std::size_t>(n, (q.key & kLow) + 1);  // j > i
  in_pairs_.assign(n, 0);
  for (const Pair& q : pairs_) {
    in_pairs_[q.key >> 32] = 1;
    in_pairs_[q.key & kLow] = 1;
  }
  touches_indexed_ = false;
}

void ShapePairForces::index_touches() {
  const std::size_t particles = in_pairs_.size();
  touch_start_.assign(particles + 1, 0);
  for (const Pair& q : pairs_) {
    ++touch_start_[(q.key >> 32) + 1];
    ++touch_start_[(q.key & kLow) + 1];
  }
  for (std::size_t i = 0; i < particles; ++i) touch_start_[i + 1] += touch_start_[i];
  touch_list_.resize(2 * pairs_.size());
  touch_cursor_.assign(touch_start_.begin(), touch_start_.end() - 1);
  // Pairs in ascending order, so each particle's entries are in pair order.
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const auto entry = static_cast<std::uint32_t>(k << 1);
    touch_list_[touch_cursor_[pairs_[k].key >> 32]++] = entry;
    touch_list_[touch_cursor_[pairs_[k].key & kLow]++] = entry | 1u;
  }
  touches_indexed_ = true;
}

void ShapePairForces::remap(const std::vector<std::int64_t>& map) {
  std::vector<Pair> kept;
  for (Pair q : pairs_) {
    std::int64_t a = map[q.key >> 32], b = map[q.key & kLow];
    if (a < 0 || b < 0) continue;
    if (a > b) {
      // The members exchanged: the history (i relative to j) changes sign,
      // and the warm start, kept in i's frame, no longer applies.
      std::swap(a, b);
      q.history = {-q.history.tangential, -q.history.rolling};
      q.warm = PairWarmStart{};
    }
    q.key = (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
    kept.push_back(q);
  }
  std::sort(kept.begin(), kept.end(), [](const Pair& l, const Pair& r) { return l.key < r.key; });
  pairs_ = std::move(kept);
  mark_members();
  // The list is rebuilt next (its remap invalidated it); until then no keys
  // are matched against it.
  remapped_ = true;
}

template <class Out>
void ShapePairForces::evaluate_range(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                                     const MaterialTable& m, const ShapeMember* members, Pair* pairs,
                                     std::size_t count, double history_dt, Out* results, NarrowPhaseTally& tally) {
  // The pairs of two superquadrics with a warm start that were apart at the
  // last step and whose proof no longer holds, and every superquadric-sphere
  // pair that did not touch, wait in a block for superquadric_contacts
  // (eight lanes' worth: the separating axis on the lanes, the scalar solver
  // for the rest); those that touched wait for touching_on_lanes (below);
  // the other pairs of two superquadrics are taken at once.
  constexpr std::size_t kBlock = 8 * kLanes;
  constexpr std::size_t kAhead = 16;
  // The touching contacts that did not go through law_on_lanes (the scalar
  // solver's) wait for their law, kStaged at a time, which then takes them
  // kLanes at a time (as the sphere pairs' batch does).
  constexpr std::size_t kStaged = 8 * kLanes;
  // The batches' storage is kept per thread: built on every call (a window
  // of pairs), its default members were tens of kilobytes of stores.
  thread_local Staged<Out> staged[kStaged];
  std::size_t waiting = 0;
  GroupLaws laws;
  auto finish = [&](Pair& pair, const PairContact& c, Out& out) {
    if (!stage(p, b, shapes, m, members, pair, c, out, staged[waiting])) return;
    staged[waiting++].out = &out;
    if (waiting == kStaged) {
      apply_laws<Out>(m, staged, waiting, history_dt, laws);
      waiting = 0;
    }
  };
  thread_local PlacedSuperquadric lane_i[kBlock], lane_j[kBlock];
  PairWarmStart* lane_warm[kBlock];
  thread_local PairContact lane_contact[kBlock];
  std::size_t lane_pair[kBlock];
  std::size_t filled = 0;
  auto flush = [&] {
    superquadric_contacts(lane_i, lane_j, lane_warm, filled, lane_contact);
    for (std::size_t l = 0; l < filled; ++l) {
      tally.add(lane_contact[l].counts);
      finish(pairs[lane_pair[l]], lane_contact[l], results[lane_pair[l]]);
    }
    filled = 0;
  };
  // A pair still apart by the last step's proof (lanes_proof_holds): no
  // batch; the lanes would find the same at once, counted as one call there.
  const PairContact apart{};
  auto finish_apart = [&](Pair& pair, Out& out) {
    NarrowPhaseCounts counts;
    counts.on_lanes = true;
    tally.add(counts);
    finish(pair, apart, out);
  };
  // Superquadrics with spheres, the same way (the superquadric first; swapped
  // back where the sphere is the pair's i).
  thread_local PlacedSuperquadric sphere_first[kBlock];
  thread_local PlacedSphere sphere[kBlock];
  PairWarmStart* sphere_warm[kBlock];
  thread_local PairContact sphere_contact[kBlock];
  std::size_t sphere_pair[kBlock];
  bool sphere_is_i[kBlock];
  std::size_t spheres = 0;
  auto flush_spheres = [&] {
    superquadric_sphere_contacts(sphere_first, sphere, sphere_warm, spheres, sphere_contact);
    for (std::size_t l = 0; l < spheres; ++l) {
      tally.add(sphere_contact[l].counts);
      const PairContact c = sphere_is_i[l] ? swapped(sphere_contact[l]) : sphere_contact[l];
      finish(pairs[sphere_pair[l]], c, results[sphere_pair[l]]);
    }
    spheres = 0;
  };
  // The pairs that touched at the last step, kLanes at a time through the
  // narrow phase and the law on the lanes; the lanes the law does not take
  // (apart now, or solved by the scalar solver) through finish().
  // touching_on_lanes asks for overlapping bounding spheres, which the loop
  // below tests with the particles' radii: a superquadric's radius is its
  // shape's bounding radius (Simulation::add_superquadric).
  TouchingBatch<PlacedSuperquadric> touching;
  TouchingBatch<PlacedSphere> touching_spheres;
  PlacedSphere touching_balls[kLanes];
  auto flush_touching = [&](auto& batch) {
    thread_local TouchingLanes solved;
    touching_on_lanes(batch.first, batch.second, batch.warm, batch.filled, solved);
    const unsigned taken = law_on_lanes(p, b, shapes, m, members, pairs, batch.which, batch.swap, solved, history_dt,
                                        results, laws);
    for (int l = 0; l < batch.filled; ++l) {
      tally.add(solved.counts[l]);
      if (taken >> l & 1u) continue;
      const PairContact c = batch.swap[l] ? swapped(solved.contact(l)) : solved.contact(l);
      finish(pairs[batch.which[l]], c, results[batch.which[l]]);
    }
    batch.filled = 0;
  };
  auto add_touching = [&](auto& batch, const PlacedSuperquadric& first, const auto& second, Pair& pair,
                          std::size_t k, bool swap) {
    const int l = batch.filled++;
    batch.first[l] = &first;
    batch.second[l] = &second;
    batch.warm[l] = &pair.warm;
    batch.which[l] = k;
    batch.swap[l] = swap;
    if (batch.filled == static_cast<int>(kLanes)) flush_touching(batch);
  };
  for (std::size_t k = 0; k < count; ++k) {
    Pair& pair = pairs[k];
    // The pairs' records (about 180 bytes each, tens of thousands per step)
    // and the second members' records are not in cache when their turn
    // comes, and the batches' work between two pairs hides the stream from
    // the hardware's prefetcher: asked for a few pairs ahead, the settled
    // superquadric bed's pairs took 5 % less time (6 to 14 % in a slow hour);
    // 16 pairs ahead rather than 8, a few % more (32: no more).
    if (k + kAhead < count) {
      const char* ahead = reinterpret_cast<const char*>(&pairs[k + kAhead]);
      for (std::size_t off = 0; off < sizeof(Pair); off += 64) __builtin_prefetch(ahead + off);
      const auto jn = static_cast<std::size_t>(pairs[k + kAhead / 2].key & kLow);
      const char* member_j = reinterpret_cast<const char*>(&members[jn]);
      for (std::size_t off = 0; off < sizeof(ShapeMember); off += 64) __builtin_prefetch(member_j + off);
    }
    const auto i = static_cast<std::size_t>(pair.key >> 32), j = static_cast<std::size_t>(pair.key & kLow);
    const ShapeMember &mi = members[i], &mj = members[j];
    const double reach = mi.radius + mj.radius;  // bounding spheres
    PairContact c;
    if (norm2(mi.placed.centre - mj.placed.centre) < reach * reach) {
      const bool si = mi.shaped, sj = mj.shaped;
      if (si && sj) {
        const PlacedSuperquadric &a = mi.placed, &c_j = mj.placed;
        // A pair with a normal from the last step goes to the lanes, which
        // test that axis before anything else (the oriented boxes only if it
        // no longer separates the pair).
        if (lanes_take(a, c_j, pair.warm)) {
          if (touched_last_step(pair.warm)) {
            add_touching(touching, a, c_j, pair, k, false);
            continue;
          }
          if (lanes_proof_holds(a, c_j, pair.warm)) {
            finish_apart(pair, results[k]);
            continue;
          }
          lane_i[filled] = a;
          lane_j[filled] = c_j;
          lane_warm[filled] = &pair.warm;
          lane_pair[filled++] = k;
          if (filled == kBlock) flush();
          continue;
        }
        // Otherwise the oriented boxes first: most bounding-sphere pairs of
        // blocky particles stop here.
        if (boxes_overlap(bounding_box(a), bounding_box(c_j))) {
          c = superquadric_contact(a, c_j, &pair.warm);
          tally.add(c.counts);
        }
      } else {
        const ShapeMember &q = si ? mi : mj, &o = si ? mj : mi;  // the superquadric, the sphere
        const PlacedSphere ball{o.placed.centre, o.radius};
        if (lanes_take(q.placed, ball, pair.warm)) {
          if (touched_last_step(pair.warm)) {
            PlacedSphere& kept = touching_balls[touching_spheres.filled];
            kept = ball;
            add_touching(touching_spheres, q.placed, kept, pair, k, !si);
            continue;
          }
          if (lanes_proof_holds(q.placed, ball, pair.warm)) {
            finish_apart(pair, results[k]);
            continue;
          }
        }
        sphere_first[spheres] = q.placed;
        sphere[spheres] = ball;
        sphere_warm[spheres] = &pair.warm;
        sphere_is_i[spheres] = !si;
        sphere_pair[spheres++] = k;
        if (spheres == kBlock) flush_spheres();
        continue;
      }
    }
    finish(pair, c, results[k]);
  }
  if (filled > 0) flush();
  if (spheres > 0) flush_spheres();
  if (touching.filled > 0) flush_touching(touching);
  if (touching_spheres.filled > 0) flush_touching(touching_spheres);
  apply_laws<Out>(m, staged, waiting, history_dt, laws);
}

double ShapePairForces::contact_radius(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                                       const ShapeMember* members, std::size_t i, std::size_t j, const Vec3& point_i,
                                       const Vec3& point_j) {
  // The contact radius follows the superquadric's species (i's when both are).
  const ShapeMember &mi = members[i], &mj = members[j];
  const bool si = mi.shaped;
  const ShapeMember &owner = si ? mi : mj, &other = si ? mj : mi;
  const SpeciesShape& owner_shape = shapes[owner.species];
  if (owner_shape.contact_radius == ContactRadius::VolumeEquivalent)
    return shape_contact_radius(owner_shape, nullptr, {}, owner.r_eq, nullptr, {}, other.r_eq);
  // The points in the bodies' frames only for a radius from the curvatures.
  const std::size_t owner_k = si ? i : j, other_k = si ? j : i;
  const Superquadric* sq_owner = &b.superquadric[static_cast<std::size_t>(p.body[owner_k])];
  const Superquadric* sq_other = other.shaped ? &b.superquadric[static_cast<std::size_t>(p.body[other_k])] : nullptr;
  auto in_body = [&](std::size_t k, const Vec3& x) {
    return p.shaped[k] ? rotate_inverse(b.q[static_cast<std::size_t>(p.body[k])], x - p.x[k]) : x - p.x[k];
  };
  const Vec3 wi = si ? point_i : point_j, wj = si ? point_j : point_i;
  return shape_contact_radius(owner_shape, sq_owner, in_body(owner_k, wi), owner.r_eq, sq_other, in_body(other_k, wj),
                              other.r_eq);
}

double ShapePairForces::rolling_inertia(const Particles& p, const PairParams& law, const ShapeMember* members,
                                        std::size_t i, std::size_t j, const Vec3& point_i, const Vec3& point_j) {
  if (law.rolling != RollingLaw::Epsd) return 0;
  // Ai et al. (2011)'s rolling inertia with each body's arm to its own
  // witness point (a sphere's radius, as the sphere path takes it).
  const ShapeMember &mi = members[i], &mj = members[j];
  const double ii = p.inertia[i] + mi.mass * norm2(point_i - mi.placed.centre);
  const double ij = p.inertia[j] + mj.mass * norm2(point_j - mj.placed.centre);
  return ii * ij / (ii + ij);
}

template <class Out>
bool ShapePairForces::stage(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                            const MaterialTable& m, const ShapeMember* members, Pair& pair, const PairContact& c,
                            Out& out, Staged<Out>& s) {
  out.touching = 0;
  const auto i = static_cast<std::size_t>(pair.key >> 32), j = static_cast<std::size_t>(pair.key & kLow);
  const ShapeMember &mi = members[i], &mj = members[j];
  const Vec3 &xi = mi.placed.centre, &xj = mj.placed.centre;
  const double reach = mi.radius + mj.radius;
  if (!c.touching) {
    if (pair.touching) pair.history = ContactHistory{};  // ended: forget its history
    pair.touching = 0;
    // No change to predict from: where the bounding spheres came apart the
    // narrow phase did not run and left the last contact's drift, which a
    // pair touching again would take for this step's.
    pair.warm.forget_drift();
    return false;
  }
  // The contact begins: its length scale, the centres' distance along the
  // normal at which the bodies would just touch (for spheres r_i + r_j).
  if (!pair.touching) pair.length = std::max(dot(c.normal, xi - xj) / c.growth, 1e-6 * reach);
  pair.touching = 1;
  // The potential's overlap and the factor that makes its force a gradient
  // (header); 1 for two spheres.
  const double delta = (1 - c.growth) * pair.length;
  const double kappa = pair.length * pair.warm.mu * c.gauge_slope;
  s.law = m.law_id(mi.species, mj.species);
  const PairParams& law = m.law(s.law);
  const Vec3 cp = c.point;
  const Vec3 ri = cp - xi, rj = cp - xj;
  ContactGeometry& g = s.g;
  g.normal = c.normal;
  // The law's elastic force at the overlap is kappa times the one at delta
  // (Hertz: F ~ overlap^1.5, so kappa^(2/3) delta; linear: kappa delta);
  // apply_laws takes the power on the lanes, where std::cbrt, one pair at a
  // time, had been 4 % of the settled superquadric bed's time.
  g.overlap = delta;
  s.kappa = kappa;
  g.r_eff = contact_radius(p, b, shapes, members, i, j, c.point_i, c.point_j);
  g.m_eff = mi.mass * mj.mass / (mi.mass + mj.mass);
  // Torques of the tangential force come from the lever arms below, so the
  // law's own (along the normal) are off.
  g.arm_i = 0;
  g.arm_j = 0;
  g.inertia_roll = rolling_inertia(p, law, members, i, j, c.point_i, c.point_j);
  g.v_rel = (mi.v + cross(mi.omega, ri)) - (mj.v + cross(mj.omega, rj));
  g.omega_rel = mi.omega - mj.omega;
  s.pair = &pair;
  s.midway_i = c.midway - xi;
  s.midway_j = c.midway - xj;
  s.ri = ri;
  s.rj = rj;
  s.point = cp;
  s.overlap_ratio = c.overlap / std::min(mi.r_eq, mj.r_eq);
  return true;
}

template <class Out>
void ShapePairForces::apply_laws(const MaterialTable& m, Staged<Out>* staged, std::size_t count, double history_dt,
                                 GroupLaws& laws) {
  // kLanes contacts at a time through the lanes' law (the same bits as one at
  // a time: contact_law.hpp); a partial group repeats its last contact, whose
  // copies' results are dropped.
  for (std::size_t first = 0; first < count; first += kLanes) {
    auto at = [&](std::size_t l) -> Staged<Out>& { return staged[std::min(first + l, count - 1)]; };
    const LawParams<Lanes>& law = laws.of(m, [&](std::size_t l) { return at(l).law; });
    ContactGeometryT<Lanes> g;
    g.normal = gather_lanes([&](std::size_t l) { return &at(l).g.normal; });
    {
      const Lanes delta([&](auto l) { return at(l).g.overlap; });
      const Lanes kappa([&](auto l) { return at(l).kappa; });
      g.overlap = delta * select(law.hertz, lane_exp(lane_log(kappa) * (2.0 / 3)), kappa);
    }
    g.r_eff = Lanes([&](auto l) { return at(l).g.r_eff; });
    g.m_eff = Lanes([&](auto l) { return at(l).g.m_eff; });
    g.arm_i = Lanes(0.0);
    g.arm_j = Lanes(0.0);
    g.inertia_roll = Lanes([&](auto l) { return at(l).g.inertia_roll; });
    g.v_rel = gather_lanes([&](std::size_t l) { return &at(l).g.v_rel; });
    g.omega_rel = gather_lanes([&](std::size_t l) { return &at(l).g.omega_rel; });
    ContactHistoryT<Lanes> h;
    h.tangential = gather_lanes([&](std::size_t l) { return &at(l).pair->history.tangential; });
    h.rolling = gather_lanes([&](std::size_t l) { return &at(l).pair->history.rolling; });
    const ContactResultT<Lanes> r = evaluate_contact(law, g, h, history_dt);
    const std::size_t n = std::min<std::size_t>(kLanes, count - first);
    for (std::size_t l = 0; l < n; ++l) {
      Staged<Out>& s = staged[first + l];
      s.pair->history = {{h.tangential.x[l], h.tangential.y[l], h.tangential.z[l]},
                         {h.rolling.x[l], h.rolling.y[l], h.rolling.z[l]}};
      const Vec3 force{r.force.x[l], r.force.y[l], r.force.z[l]};
      const Vec3 torque_i{r.torque_i.x[l], r.torque_i.y[l], r.torque_i.z[l]};
      const Vec3 torque_j{r.torque_j.x[l], r.torque_j.y[l], r.torque_j.z[l]};
      // The normal force at the midway point, the tangential at the contact point.
      const Vec3& normal = s.g.normal;
      const Vec3 fn = normal * dot(force, normal), ft = force - fn;
      Out& out = *s.out;
      out.force = force;
      out.torque_i = torque_i + cross(s.midway_i, fn) + cross(s.ri, ft);
      out.torque_j = torque_j - cross(s.midway_j, fn) - cross(s.rj, ft);
      out.overlap_ratio = s.overlap_ratio;
      out.touching = 1;
      if constexpr (std::is_same_v<Out, Detail>) {
        out.normal_force = r.normal_force[l];
        out.point = s.point;
        out.normal = normal;
      }
    }
  }
}

void ShapePairForces::compute(Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                              const MaterialTable& m, const NeighborList& nlist, double history_dt, int threads,
                              StepStats& stats) {
  follow(nlist);
  const std::size_t n = pairs_.size();
  if (n == 0) return;
  const auto start = std::chrono::steady_clock::now();
  per_particle(p, b, threads, in_pairs_, members_);
  const bool threaded = threads > 1 && n > 256;
  if (!threaded) {
    thread_tally_.assign(1, NarrowPhaseTally{});
    // One window of pairs at a time, added while its results are in cache:
    // the same order as below, so the same bits as with more threads. Each
    // window ends its batches part-filled: windows of 1024 pairs rather than
    // 256 took the settled bed's pairs 2 to 8 % less time (512: less gain;
    // 2048 and 4096: no more).
    constexpr std::size_t kWindow = 1024;
    results_.resize(std::min(n, kWindow));
    for (std::size_t first = 0; first < n; first += kWindow) {
      const std::size_t count = std::min(kWindow, n - first);
      evaluate_range(p, b, shapes, m, members_.data(), pairs_.data() + first, count, history_dt, results_.data(),
                     thread_tally_[0]);
      apply(p, first, count, results_.data(), stats);
    }
  } else {
    // Each pair alone into its own result: any split gives the same numbers.
    // The pairs go in chunks to whichever thread is free: a pair's cost
    // depends on its state (touching, apart by its kept proof, new), and
    // equal shares of study 002's quick shape drum had one thread 45 % longer
    // at it than the other. Four chunks per thread, of 64 to 1024 pairs (the
    // lanes' batches end part-filled at each chunk's end, as at each window's
    // on one thread).
    const std::size_t chunk = std::clamp<std::size_t>(n / (4 * static_cast<std::size_t>(threads)), 64, 1024);
    const std::size_t chunks = (n + chunk - 1) / chunk;
    thread_tally_.assign(chunks, NarrowPhaseTally{});
    results_.resize(n);
    parallel_for(
        threads, chunks,
        [&](std::size_t c) {
          const std::size_t lo = c * chunk, hi = std::min(n, lo + chunk);
          // Counted here and stored once: the chunks' tallies side by side
          // share cache lines between the threads.
          NarrowPhaseTally tally;
          evaluate_range(p, b, shapes, m, members_.data(), pairs_.data() + lo, hi - lo, history_dt,
                         results_.data() + lo, tally);
          thread_tally_[c] = tally;
        },
        Schedule::Dynamic);
    apply_by_particle(p, threads, stats);
  }
  for (const NarrowPhaseTally& t : thread_tally_) tally_.merge(t);
  tally_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void ShapePairForces::apply(Particles& p, std::size_t first, std::size_t count, const Result* results,
                            StepStats& stats) {
  for (std::size_t k = 0; k < count; ++k) {
    const Result& r = results[k];
    if (!r.touching) continue;
    const std::uint64_t key = pairs_[first + k].key;
    const auto i = static_cast<std::size_t>(key >> 32), j = static_cast<std::size_t>(key & kLow);
    p.force[i] += r.force;
    p.torque[i] += r.torque_i;
    p.force[j] -= r.force;
    p.torque[j] += r.torque_j;
    ++stats.particle_contacts;
    ++tally_.contacts;
    stats.max_overlap_ratio = std::max(stats.max_overlap_ratio, r.overlap_ratio);
  }
}

// Each particle's results in pair order, as apply() adds them, so the same
// bits; but each thread adds those of its own particles. Added on one thread
// after the threads' evaluation, the results took a fifth of the settled
// superquadric bed's pair time on two threads (they were written on the
// other core, and every pair was read, touching or not).
void ShapePairForces::apply_by_particle(Particles& p, int threads, StepStats& stats) {
  if (!touches_indexed_) index_touches();
  const std::size_t particles = in_pairs_.size();
  const std::size_t chunks = chunk_count(threads, particles, kThreadedSweepFrom, 4);
  apply_sums_.assign(chunks, ApplySums{});
  for_chunks(
      threads, particles, chunks,
      [&](std::size_t c, std::size_t from, std::size_t to) {
        ApplySums sums;  // stored once at the end (the chunks' sums share cache lines)
        for (std::size_t i = from; i < to; ++i) {
          const std::uint32_t *e = touch_list_.data() + touch_start_[i], *end = touch_list_.data() + touch_start_[i + 1];
          for (; e < end; ++e) {
            const Result& r = results_[*e >> 1];
            if (!r.touching) continue;
            if (*e & 1u) {  // i is the pair's second member
              p.force[i] -= r.force;
              p.torque[i] += r.torque_j;
            } else {
              p.force[i] += r.force;
              p.torque[i] += r.torque_i;
              ++sums.contacts;
              sums.max_ratio = std::max(sums.max_ratio, r.overlap_ratio);
            }
          }
        }
        apply_sums_[c] = sums;
      },
      Schedule::Dynamic);
  for (const ApplySums& sums : apply_sums_) {
    stats.particle_contacts += sums.contacts;
    tally_.contacts += sums.contacts;
    stats.max_overlap_ratio = std::max(stats.max_overlap_ratio, sums.max_ratio);
  }
}

void ShapePairForces::census(const Particles& p, const Bodies& b, const std::vector<SpeciesShape>& shapes,
                             const MaterialTable& m, std::vector<ContactRecord>& out) const {
  NarrowPhaseTally ignored;
  std::vector<Pair> copies = pairs_;
  std::vector<Detail> results(copies.size());
  std::vector<ShapeMember> members;
  per_particle(p, b, 1, in_pairs_, members);
  evaluate_range(p, b, shapes, m, members.data(), copies.data(), copies.size(), 0.0, results.data(),
                 ignored);
  for (std::size_t k = 0; k < copies.size(); ++k) {
    const Detail& r = results[k];
    if (!r.touching) continue;
    out.push_back({static_cast<std::int32_t>(copies[k].key >> 32), static_cast<std::int32_t>(copies[k].key & kLow),
                   r.point, r.normal, r.normal_force});
  }
}

void ShapePairForces::save(BinaryWriter& w) const {
  w.put_vector(pairs_);
  w.put(builds_seen_);
  w.put(remapped_);
  w.put(tally_);
}

void ShapePairForces::load(BinaryReader& r) {
  r.get_vector(pairs_);
  r.get(builds_seen_);
  r.get(remapped_);
  r.get(tally_);
  mark_members();
}

}  // namespace demix
