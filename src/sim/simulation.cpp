#include "sim/simulation.hpp"

#include "core/parallel.hpp"

#include <algorithm>
#include <cmath>


namespace demix {

int Simulation::add_wall(Wall w) {
  wall_prim_offset_.push_back(wall_hist_.size());
  for (std::size_t k = 0; k < w.slots(); ++k) {
    wall_hist_.emplace_back(particles_.size(), ContactHistory{});
    wall_touching_.emplace_back(particles_.size(), 0);
    wall_slot_normal_.emplace_back(particles_.size(), Vec3{});
  }
  if (w.mesh) w.triangle_force.assign(w.mesh->mesh().size(), 0.0);
  w.pose = pose_at(w.motion, time_, motion_tables_);
  walls_.push_back(std::move(w));
  return static_cast<int>(walls_.size()) - 1;
}

int Simulation::find_wall(const std::string& name) const {
  for (std::size_t i = 0; i < walls_.size(); ++i)
    if (walls_[i].name == name) return static_cast<int>(i);
  return -1;
}

std::size_t Simulation::add_particle(int species, double radius, Vec3 x, Vec3 v, double density, std::int64_t id) {
  const double rho = density > 0 ? density : materials_.species(species).density;
  if (id < 0) id = next_id_;
  next_id_ = std::max(next_id_, id + 1);
  const std::size_t slot = particles_.add(id, species, radius, rho, x, v);
  for (auto& h : wall_hist_) h.push_back({});
  for (auto& t : wall_touching_) t.push_back(0);
  for (auto& s : wall_slot_normal_) s.push_back({});
  nlist_.invalidate();
  kick_factors_stale_ = true;
  return slot;
}

void Simulation::particles_changed() {
  nlist_.invalidate();
  kick_factors_stale_ = true;
}

void Simulation::refresh_wall_poses() {
  for (Wall& w : walls_) w.pose = pose_at(w.motion, time_, motion_tables_);
}

void Simulation::remove_escaped() {
  last_removed_.clear();
  if (!domain_) return;
  // Every step: look first, and allocate only when a particle has left.
  std::size_t first = 0;
  while (first < particles_.size() && domain_->contains(particles_.x[first])) ++first;
  if (first == particles_.size()) return;
  std::vector<char> keep(particles_.size(), 1);
  for (std::size_t i = first; i < particles_.size(); ++i)
    if (!domain_->contains(particles_.x[i])) {
      keep[i] = 0;
      last_removed_.push_back({particles_.id[i], particles_.x[i]});
    }
  const auto map = particles_.compact(keep);
  kick_factors_stale_ = true;
  lost_ += keep.size() - particles_.size();
  for (std::size_t w = 0; w < wall_hist_.size(); ++w) {
    auto& hist = wall_hist_[w];
    auto& touching = wall_touching_[w];
    auto& normal = wall_slot_normal_[w];
    std::size_t n = 0;
    for (std::size_t i = 0; i < map.size(); ++i)
      if (map[i] >= 0) {
        hist[n] = hist[i];
        normal[n] = normal[i];
        touching[n++] = touching[i];
      }
    hist.resize(n);
    touching.resize(n);
    normal.resize(n);
  }
  nlist_.remap(map);
}

void Simulation::sort_spatially() {
  Particles& p = particles_;
  const std::size_t n = p.size();
  if (n < 2) return;
  Vec3 lo = p.x[0], hi = p.x[0];
  double rmin = p.radius[0];
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], p.x[i][d]);
      hi[d] = std::max(hi[d], p.x[i][d]);
    }
    rmin = std::min(rmin, p.radius[i]);
  }
  // Cells of about two smallest diameters, at most ~n cells, ordered z, y, x.
  double cell = 4 * rmin;
  auto cells = [&](double c) {
    return (std::floor((hi.x - lo.x) / c) + 1) * (std::floor((hi.y - lo.y) / c) + 1) *
           (std::floor((hi.z - lo.z) / c) + 1);
  };
  while (cells(cell) > double(n)) cell *= 1.26;
  const auto nx = static_cast<std::int64_t>((hi.x - lo.x) / cell) + 1;
  const auto ny = static_cast<std::int64_t>((hi.y - lo.y) / cell) + 1;
  std::vector<std::pair<std::int64_t, std::int64_t>> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ix = static_cast<std::int64_t>((p.x[i].x - lo.x) / cell);
    const auto iy = static_cast<std::int64_t>((p.x[i].y - lo.y) / cell);
    const auto iz = static_cast<std::int64_t>((p.x[i].z - lo.z) / cell);
    key[i] = {(iz * ny + iy) * nx + ix, static_cast<std::int64_t>(i)};
  }
  std::sort(key.begin(), key.end());
  std::vector<std::int64_t> order(n);
  bool changed = false;
  for (std::size_t k = 0; k < n; ++k) {
    order[k] = key[k].second;
    changed = changed || order[k] != static_cast<std::int64_t>(k);
  }
  if (!changed) return;
  const auto map = p.permute(order);
  kick_factors_stale_ = true;
  for (std::size_t w = 0; w < wall_hist_.size(); ++w) {
    auto h = wall_hist_[w];
    auto t = wall_touching_[w];
    auto s = wall_slot_normal_[w];
    for (std::size_t k = 0; k < n; ++k) {
      wall_hist_[w][k] = h[order[k]];
      wall_touching_[w][k] = t[order[k]];
      wall_slot_normal_[w][k] = s[order[k]];
    }
  }
  nlist_.remap(map);
}

namespace {

// A half-kick over particles begin .. end-1 and, with Drift, the drift after
// it; on the doubles of the vectors and with every array and constant a
// parameter: then the compiler vectorises the loop (a Vec3 copy is an
// aggregate it does not put into vector registers, and a value reached through
// a reference or a member is reloaded every iteration). Distinct arrays:
// __restrict spares run-time overlap checks. lin and ang are dt/2 over mass
// and over moment of inertia, once per component (refresh_kick_factors): the
// kick then walks every array alike, where one factor per particle made the
// compiler shuffle the vectors' components apart and back (the drift's share
// of the dense-bed profile: 8.0 % against 5.5 %). The rule on moved particles
// goes over each run of particles again while it is in cache.
// With Check, also returns whether a particle moved more than sqrt(limit2)
// from its place at_build.
template <bool Drift, bool Check>
int kick(std::size_t begin, std::size_t end, double* __restrict x, double* __restrict v, double* __restrict omega,
         const double* __restrict force, const double* __restrict torque, const double* __restrict lin,
         const double* __restrict ang, const double dt, const double* __restrict at_build, const double limit2) {
  static_assert(Drift || !Check, "the rule is checked on drifted positions");
  int moved = 0;
  constexpr std::size_t kRun = 256;
  for (std::size_t r = begin; r < end; r += kRun) {
    const std::size_t r_end = std::min(end, r + kRun);
    for (std::size_t c = 3 * r; c < 3 * r_end; ++c) {
      v[c] += force[c] * lin[c];
      omega[c] += torque[c] * ang[c];
      if constexpr (Drift) x[c] += v[c] * dt;
    }
    if constexpr (Check) {
      for (std::size_t i = r; i < r_end; ++i) {
        const std::size_t c = 3 * i;
        const double dx = x[c] - at_build[c], dy = x[c + 1] - at_build[c + 1], dz = x[c + 2] - at_build[c + 2];
        moved |= dx * dx + dy * dy + dz * dz > limit2;
      }
    }
  }
  return moved;
}
static_assert(sizeof(Vec3) == 3 * sizeof(double), "kick walks the vectors' doubles");

}  // namespace

// dt/2 over each particle's mass and moment of inertia, for the half-kicks,
// three times over (once per component, see kick).
// The same quotients every step while the particles, their order and dt stay:
// kept, they spare the kicks two divisions per particle, which were their
// cost (dense-bed benchmark: the drift's share of the profile went from 9.9 to
// 6.5 %). The same division as before, so the same bits.
void Simulation::refresh_kick_factors() {
  const Particles& p = particles_;
  const std::size_t n = p.size();
  const double half = 0.5 * dt_;
  if (!kick_factors_stale_ && kick_half_ == half && kick_lin_.size() == 3 * n) return;
  kick_lin_.resize(3 * n);
  kick_ang_.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    kick_lin_[3 * i] = kick_lin_[3 * i + 1] = kick_lin_[3 * i + 2] = half / p.mass[i];
    kick_ang_[3 * i] = kick_ang_[3 * i + 1] = kick_ang_[3 * i + 2] = half / p.inertia[i];
  }
  kick_half_ = half;
  kick_factors_stale_ = false;
}

void Simulation::step() {
  Particles& p = particles_;
  const std::size_t n = p.size();
  refresh_kick_factors();
  // Velocity Verlet, first half: v(t+dt/2) = v(t) + dt/2 F(t)/m; x(t+dt) = x(t) + dt v(t+dt/2).
  // The drift also applies the neighbour list's rebuild rule to each particle
  // it moves: one pass over the positions instead of two. The answer is an OR
  // over the threads' shares, so it does not depend on the split.
  // The shares are of particles, set by each thread's measured speed here (as
  // for the pair sweep, range_balance.hpp): the same number of particles took
  // one thread of the benchmark machine 1.45 times as long as the other. A
  // thread done with its share takes chunks of the others' (chunk_queue.hpp).
  const bool check = nlist_.covers(p);
  const int shares = n > 4096 ? std::max(threads_, 1) : 1;
  if (step_ % 50 == 0) drift_balance_.update();
  drift_balance_.cut(shares, n, 64, drift_cut_);  // at multiples of 64: whole vectors
  drift_moved_.assign(shares, 0);
  constexpr std::size_t kDriftChunk = 512;  // a few microseconds of the dense bed's drift
  if (shares > 1) drift_chunks_.reset(drift_cut_, kDriftChunk);
  parallel_for(shares, static_cast<std::size_t>(shares), [&](std::size_t s) {
    const auto start = RangeBalance::Clock::now();
    const auto run = check ? kick<true, true> : kick<true, false>;
    auto drift = [&](std::size_t begin, std::size_t end) {
      return run(begin, end, &p.x.data()->x, &p.v.data()->x, &p.omega.data()->x, &p.force.data()->x,
                 &p.torque.data()->x, kick_lin_.data(), kick_ang_.data(), dt_,
                 check ? &nlist_.positions_at_build()->x : nullptr, nlist_.moved_limit2());
    };
    if (shares == 1) {
      drift_moved_[s] = static_cast<char>(drift(0, n));
      return;
    }
    int moved = 0;
    std::size_t begin, end, done = 0;
    while (drift_chunks_.next(s, begin, end)) {
      moved |= drift(begin, end);
      done += end - begin;
    }
    drift_moved_[s] = static_cast<char>(moved);
    drift_balance_.record(static_cast<int>(s),
                          std::chrono::duration<double>(RangeBalance::Clock::now() - start).count(),
                          static_cast<double>(done) / static_cast<double>(n));
  });
  time_ += dt_;
  ++step_;
  remove_escaped();  // if any particle left, the list no longer covers the rest
  // Forces at t+dt, then the second half: v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m.
  compute_forces(dt_, std::find(drift_moved_.begin(), drift_moved_.end(), 1) != drift_moved_.end(), true);
}

void Simulation::second_half_kick(std::size_t begin, std::size_t end) {
  Particles& p = particles_;
  kick<false, false>(begin, end, nullptr, &p.v.data()->x, &p.omega.data()->x, &p.force.data()->x, &p.torque.data()->x,
                     kick_lin_.data(), kick_ang_.data(), dt_, nullptr, 0);
}

void Simulation::compute_forces(double history_dt, std::optional<bool> moved, bool finish_step) {
  refresh_wall_poses();
  Particles& p = particles_;
  const bool rebuild = moved ? *moved || !nlist_.covers(p) : nlist_.needs_rebuild(p, threads_);
  if (rebuild || walls_moved_too_far()) {
    nlist_.invalidate();
    if (nlist_.skin() == 0 && p.size() > 0)  // default skin: 0.4 x the smallest radius
      nlist_.set_skin(0.4 * *std::min_element(p.radius.begin(), p.radius.end()));
    // Renumber every 20 rebuilds, or at a rebuild 1000 steps or more after the
    // last renumbering: particles drift apart in memory as they move, and the
    // pair loop then waits on cache misses. The second rule matters when
    // rebuilds are rare: a bed that settled since its last renumbering ran its
    // dense stage 1.4 times slower than a freshly numbered one (dense-bed
    // benchmark, one thread).
    if (builds_since_sort_++ % 20 == 0 || step_ - last_sort_step_ >= 1000) {
      sort_spatially();
      last_sort_step_ = step_;
      builds_since_sort_ = 1;
    }
    nlist_.build(p, threads_);
    build_wall_candidates();
  }
  stats_ = {};
  particle_forces(history_dt);  // starts every particle's force at its weight
  if (wall_forces(history_dt, finish_step) || !finish_step) return;
  // A mesh wall's forces come last, serially: the kick could not go with the
  // wall loop's runs. It takes the wall loop's thread ranges of this step.
  refresh_kick_factors();  // particles may have left or been renumbered
  const int ranges = static_cast<int>(wall_cut_.size()) - 1;
  parallel_for(ranges, static_cast<std::size_t>(ranges),
               [&](std::size_t t) { second_half_kick(wall_cut_[t], wall_cut_[t + 1]); });
}

double Simulation::kinetic_energy() const {
  double e = 0;
  const Particles& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * (p.mass[i] * norm2(p.v[i]) + p.inertia[i] * norm2(p.omega[i]));
  return e;
}

Vec3 Simulation::momentum() const {
  Vec3 m;
  for (std::size_t i = 0; i < particles_.size(); ++i) m += particles_.v[i] * particles_.mass[i];
  return m;
}

double Simulation::rayleigh_time_step() const {
  double t = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const double ti = rayleigh_time(particles_.radius[i], materials_.species(particles_.species[i]));
    if (t == 0 || ti < t) t = ti;
  }
  return t;
}

}  // namespace demix
