#include "sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/parallel.hpp"

namespace demix {

int Simulation::find_wall(const std::string& name) const {
  const auto& walls = walls_.walls();
  for (std::size_t i = 0; i < walls.size(); ++i)
    if (walls[i].name == name) return static_cast<int>(i);
  return -1;
}

std::size_t Simulation::add_particle(int species, double radius, Vec3 x, Vec3 v, double density, std::int64_t id) {
  const double rho = density > 0 ? density : materials_.species(species).density;
  if (id < 0) id = next_id_;
  next_id_ = std::max(next_id_, id + 1);
  const std::size_t slot = particles_.add(id, species, radius, rho, x, v);
  walls_.add_particle();
  // The list no longer covers the store (NeighborList::covers), so the next
  // step rebuilds it, unless particles_appended adds the new ones to it.
  // A free sphere at the end: the integrator adds its quotients to the kept ones.
  integrator_.particles_appended();
  body_integrator_.particles_changed();
  return slot;
}

std::size_t Simulation::add_clump(int species, const ClumpShape& shape, int shape_id, double scale, Vec3 x,
                                  Quaternion q, Vec3 v, Vec3 omega, double density, std::int64_t id) {
  const double rho = density > 0 ? density : materials_.species(species).density;
  if (id < 0) id = next_id_;
  next_id_ = std::max(next_id_, id + 1);
  const double mass = rho * shape.volume;
  const std::size_t k =
      bodies_.add(id, species, shape_id, scale, mass, shape.volume, shape.principal_moments * rho, x, q, v, omega);
  for (const SphereElement& e : shape.spheres) {
    const Vec3 xi = x + rotate(q, e.centre);
    const std::size_t i = particles_.add(id, species, e.radius, rho, xi, v + cross(omega, xi - x));
    // The contact law sees the body's mass (its effective mass, as LIGGGHTS's
    // multisphere takes it) and a sphere's inertia for that mass.
    particles_.mass[i] = mass;
    particles_.inertia[i] = 0.4 * mass * e.radius * e.radius;
    particles_.omega[i] = omega;
    particles_.body[i] = static_cast<std::int32_t>(k);
    particles_.body_offset[i] = e.centre;
    walls_.add_particle();
  }
  nlist_.invalidate();
  integrator_.particles_changed();
  body_integrator_.particles_changed();
  return k;
}

std::size_t Simulation::add_superquadric(int species, const Superquadric& shape, const MassProperties& unit,
                                         int shape_id, double scale, Vec3 x, Quaternion q, Vec3 v, Vec3 omega,
                                         double density, std::int64_t id) {
  const double rho = density > 0 ? density : materials_.species(species).density;
  if (id < 0) id = next_id_;
  next_id_ = std::max(next_id_, id + 1);
  const double mass = rho * unit.volume;
  const std::size_t k =
      bodies_.add(id, species, shape_id, scale, mass, unit.volume, unit.principal_moments * rho, x, q, v, omega);
  bodies_.is_superquadric[k] = 1;
  bodies_.superquadric[k] = shape;
  const std::size_t i = particles_.add(id, species, shape.bounding_radius, rho, x, v);
  // As a clump's spheres: the body's mass for the contact law's effective
  // mass, and a sphere's inertia for it at the volume-equivalent radius.
  const double r_eq = std::cbrt(3 * unit.volume / (4 * std::numbers::pi));
  particles_.mass[i] = mass;
  particles_.inertia[i] = 0.4 * mass * r_eq * r_eq;
  particles_.omega[i] = omega;
  particles_.body[i] = static_cast<std::int32_t>(k);
  particles_.shaped[i] = 1;
  walls_.add_particle();
  nlist_.invalidate();
  integrator_.particles_changed();
  body_integrator_.particles_changed();
  return k;
}

void Simulation::add_grain(int species, double d, Vec3 x, Quaternion q, Vec3 v, Vec3 omega, double density,
                           std::int64_t id) {
  const SpeciesShape& shape = species_shape(species);
  if (shape.kind == SpeciesShape::Kind::Clump) {
    const double s = shape.scale_for(d);
    add_clump(species, scaled(shape.clump, s), species, s, x, q, v, omega, density, id);
    return;
  }
  if (shape.kind == SpeciesShape::Kind::Superquadric) {
    const double s = shape.scale_for(d);
    MassProperties unit = shape.sq_mass;
    unit.volume *= s * s * s;
    unit.principal_moments = unit.principal_moments * (s * s * s * s * s);
    add_superquadric(species, with_volume_equivalent_diameter(shape.superquadric, d), unit, species, s, x, q, v, omega,
                     density, id);
    return;
  }
  const std::size_t i = add_particle(species, 0.5 * d, x, v, density, id);
  particles_.omega[i] = omega;
}

// A pour's batch joins the lists as they are when it can (NeighborList::
// append): at every step with a batch the pour benchmark (bench/pour) rebuilt
// the lists, and the rebuilds were three quarters of its run.
void Simulation::particles_appended(std::size_t first_new) {
  body_integrator_.particles_changed();
  if (walls_.can_append() && nlist_.append(particles_, first_new, threads_)) {
    walls_.append_candidates(particles_, first_new, nlist_.skin());
    return;
  }
  nlist_.invalidate();
}

// A sphere just placed touches nothing (insertion places it clear of the
// particles and the walls), so its force now is its weight, and the others'
// forces are as the step left them: no second force computation per pour
// batch (it was a third of the pour benchmark's pair time).
bool Simulation::weigh_new_spheres(std::size_t first_new) {
  Particles& p = particles_;
  for (std::size_t i = first_new; i < p.size(); ++i)
    if (p.body[i] >= 0 || p.shaped[i]) return false;
  for (std::size_t i = first_new; i < p.size(); ++i) {
    p.force[i] = gravity_ * p.mass[i];
    p.torque[i] = Vec3{};
  }
  return true;
}

void Simulation::particles_changed() {
  nlist_.invalidate();
  integrator_.particles_changed();
  body_integrator_.particles_changed();
}

// Particles that left the domain leave the lists as they are when they can
// (NeighborList::compact): in a discharging silo one leaves every few steps,
// and a rebuild each time was the silo benchmark's (bench/silo) cost. The
// walls' history slots and the neighbour list are compacted side by side
// (they share nothing), each slot a task of its own: one after the other, on
// one thread, they were 2 % of the silo's run on two, the other thread idle,
// and with the slots as one task that task (16 slots, 14 MB) was the longer.
void Simulation::particles_compacted(const std::vector<std::int64_t>& map) {
  integrator_.particles_changed();
  body_integrator_.particles_changed();
  bool list_compacted = false;
  parallel_for(
      threads_, 1 + walls_.slot_count(),
      [&](std::size_t task) {
        if (task == 0)
          list_compacted = nlist_.compact(map, particles_);
        else
          walls_.compact_slot(task - 1, map);
      },
      Schedule::Dynamic);
  if (list_compacted)
    walls_.compact_candidates(map);
  else
    nlist_.remap(map);
  shape_pairs_.remap(map);
}

void Simulation::particles_reordered(const std::vector<std::int64_t>& order, const std::vector<std::int64_t>& map) {
  integrator_.particles_changed();
  body_integrator_.particles_changed();
  walls_.reorder(order, threads_);
  nlist_.remap(map);
  shape_pairs_.remap(map);
  bodies_follow_particles();
}

// Bodies take the order of their first particles: the rigid-body half-steps
// then walk the particle arrays forward, where bodies in the order they were
// made reached their spheres all over the store (the settled 10,000-clump
// bed of bench/clumps, 2,000 steps on one thread: 3.71 s where it took 3.98).
void Simulation::bodies_follow_particles() {
  if (bodies_.size() < 2) return;
  Particles& p = particles_;
  std::vector<std::int64_t> order;
  order.reserve(bodies_.size());
  std::vector<char> seen(bodies_.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] >= 0 && !seen[static_cast<std::size_t>(p.body[i])]) {
      seen[static_cast<std::size_t>(p.body[i])] = 1;
      order.push_back(p.body[i]);
    }
  for (std::size_t k = 0; k < bodies_.size(); ++k)  // a body has particles; this keeps it a permutation anyway
    if (!seen[k]) order.push_back(static_cast<std::int64_t>(k));
  bool same = true;
  for (std::size_t k = 0; k < order.size() && same; ++k) same = order[k] == static_cast<std::int64_t>(k);
  if (same) return;
  const auto map = bodies_.permute(order);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] >= 0) p.body[i] = static_cast<std::int32_t>(map[static_cast<std::size_t>(p.body[i])]);
}

void Simulation::step() {
  // Velocity Verlet, first half: v(t+dt/2) = v(t) + dt/2 F(t)/m; x(t+dt) = x(t) + dt v(t+dt/2).
  bool moved;
  {
    PartTimer timer(times_, StepPart::Integration);
    moved = integrator_.first_half(particles_, nlist_, dt_, threads_, step_, domain_.box());
  }
  // Bodies after the spheres: they place their particles over the drift.
  if (bodies_.size() > 0) {
    PartTimer timer(times_, StepPart::Bodies);
    moved = body_integrator_.first_half(bodies_, particles_, nlist_, dt_, threads_) || moved;
  }
  time_ += dt_;
  ++step_;
  // If any particle left, the list no longer covers the rest.
  {
    PartTimer timer(times_, StepPart::Removal);
    const auto map = domain_.remove_escaped(particles_, bodies_, integrator_.spheres_left());
    if (!map.empty()) particles_compacted(map);
  }
  // Forces at t+dt, then the second half: v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m.
  compute_forces(dt_, moved, true);
}

void Simulation::rebuild_lists() {
  Particles& p = particles_;
  nlist_.invalidate();
  if (nlist_.skin() == 0 && p.size() > 0)  // default skin: 0.4 x the smallest radius
    nlist_.set_skin(0.4 * *std::min_element(p.radius.begin(), p.radius.end()));
  if (order_.due(step_)) {
    const auto order = SpatialOrder::order(p);
    if (!order.empty()) particles_reordered(order, p.permute(order));
  }
  nlist_.build(p, threads_);
  walls_.build_candidates(p, nlist_.skin(), threads_);
}

void Simulation::compute_forces(double history_dt, std::optional<bool> moved, bool finish_step) {
  walls_.refresh_poses(time_);
  Particles& p = particles_;
  {
    PartTimer timer(times_, StepPart::Lists);
    const bool rebuild = moved ? *moved || !nlist_.covers(p) : nlist_.needs_rebuild(p, threads_);
    // Superquadrics are on no sphere path, so a wall must have its lists, in
    // which they are not, before it checks any particle.
    const bool lists_needed = bodies_.size() > 0 && !walls_.lists_complete();
    if (rebuild || walls_.moved_too_far(nlist_.skin()) || lists_needed) rebuild_lists();
  }
  stats_ = {};
  {
    PartTimer timer(times_, StepPart::Pairs);
    // Starts every force at the weight (a body adds its own once, in gather).
    pairs_.compute(p, materials_, nlist_, gravity_, body_integrator_.weight_masses(p, bodies_), history_dt, threads_,
                   step_, stats_);
  }
  if (!nlist_.shape_pairs().empty() || shape_pairs_.pairs() > 0) {
    PartTimer timer(times_, StepPart::ShapePairs);
    shape_pairs_.compute(p, bodies_, shapes_, materials_, nlist_, history_dt, threads_, stats_);
  }
  // The wall part's time, less its mesh and superquadric loops (their own parts).
  auto walls_done = [&](StepTimes::Clock::time_point since) {
    times_.add(StepPart::Walls, since);
    times_.seconds[static_cast<std::size_t>(StepPart::Walls)] -= stats_.mesh_wall_seconds + stats_.shape_wall_seconds;
    times_.seconds[static_cast<std::size_t>(StepPart::MeshWalls)] += stats_.mesh_wall_seconds;
    times_.seconds[static_cast<std::size_t>(StepPart::ShapeWalls)] += stats_.shape_wall_seconds;
  };
  if (!finish_step) {
    const auto walls_start = StepTimes::Clock::now();
    walls_.compute(p, bodies_, shapes_, materials_, history_dt, threads_, step_, nullptr, stats_);
    walls_done(walls_start);
    if (bodies_.size() > 0) {
      PartTimer timer(times_, StepPart::Bodies);
      body_integrator_.gather(bodies_, p, gravity_, threads_);
    }
    return;
  }
  // The second half-kick goes with the wall loop's runs, while each is in
  // cache; particles may have left or been renumbered since the first.
  integrator_.refresh(p, dt_);
  const std::function<void(std::size_t, std::size_t)> kick = [&](std::size_t begin, std::size_t end) {
    integrator_.second_half(p, begin, end);
  };
  const auto walls_start = StepTimes::Clock::now();
  const bool kicked = walls_.compute(p, bodies_, shapes_, materials_, history_dt, threads_, step_, &kick, stats_);
  walls_done(walls_start);
  if (!kicked) {
    // A mesh wall's forces come last, serially: the kick could not go with the
    // wall loop's runs. It takes the wall loop's thread ranges of this step.
    PartTimer timer(times_, StepPart::Integration);
    const auto& cut = walls_.ranges();
    const int ranges = static_cast<int>(cut.size()) - 1;
    parallel_for(ranges, static_cast<std::size_t>(ranges),
                 [&](std::size_t t) { integrator_.second_half(p, cut[t], cut[t + 1]); });
  }
  if (bodies_.size() > 0) {
    PartTimer timer(times_, StepPart::Bodies);
    body_integrator_.gather(bodies_, p, gravity_, threads_);
    body_integrator_.second_half(bodies_, p, dt_, threads_);
  }
}

double Simulation::kinetic_energy() const {
  double e = 0;
  const Particles& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] < 0) e += 0.5 * (p.mass[i] * norm2(p.v[i]) + p.inertia[i] * norm2(p.omega[i]));
  const Bodies& b = bodies_;
  for (std::size_t k = 0; k < b.size(); ++k)
    e += 0.5 * (b.mass[k] * norm2(b.v[k]) + dot(b.omega[k], b.angular_momentum(k)));
  return e;
}

Vec3 Simulation::momentum() const {
  Vec3 m;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (particles_.body[i] < 0) m += particles_.v[i] * particles_.mass[i];
  for (std::size_t k = 0; k < bodies_.size(); ++k) m += bodies_.v[k] * bodies_.mass[k];
  return m;
}

Vec3 Simulation::angular_momentum() const {
  Vec3 l;
  const Particles& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] < 0) l += cross(p.x[i], p.v[i] * p.mass[i]) + p.omega[i] * p.inertia[i];
  for (std::size_t k = 0; k < bodies_.size(); ++k)
    l += cross(bodies_.x[k], bodies_.v[k] * bodies_.mass[k]) + bodies_.angular_momentum(k);
  return l;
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
