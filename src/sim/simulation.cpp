#include "sim/simulation.hpp"

#include <algorithm>
#include <cmath>

#include "contact/contact_law.hpp"

namespace demix {

int Simulation::add_wall(Wall w) {
  wall_prim_offset_.push_back(wall_hist_.size());
  for (std::size_t k = 0; k < w.primitives.size(); ++k)
    wall_hist_.emplace_back(particles_.size(), ContactHistory{});
  w.pose = pose_at(w.motion, time_);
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
  nlist_.invalidate();
  return slot;
}

void Simulation::particles_changed() { nlist_.invalidate(); }

void Simulation::refresh_wall_poses() {
  for (Wall& w : walls_) w.pose = pose_at(w.motion, time_);
}

void Simulation::remove_escaped() {
  if (!domain_) return;
  std::vector<char> keep(particles_.size(), 1);
  bool any = false;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (!domain_->contains(particles_.x[i])) {
      keep[i] = 0;
      any = true;
    }
  if (!any) return;
  const auto map = particles_.compact(keep);
  lost_ += keep.size() - particles_.size();
  for (auto& hist : wall_hist_) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < map.size(); ++i)
      if (map[i] >= 0) hist[n++] = hist[i];
    hist.resize(n);
  }
  nlist_.remap(map);
}

void Simulation::step() {
  Particles& p = particles_;
  const std::size_t n = p.size();
  const double half = 0.5 * dt_;
  // Velocity Verlet, first half: v(t+dt/2) = v(t) + dt/2 F(t)/m; x(t+dt) = x(t) + dt v(t+dt/2).
  for (std::size_t i = 0; i < n; ++i) {
    p.v[i] += p.force[i] * (half / p.mass[i]);
    p.omega[i] += p.torque[i] * (half / p.inertia[i]);
    p.x[i] += p.v[i] * dt_;
  }
  time_ += dt_;
  ++step_;
  remove_escaped();
  compute_forces(dt_);
  // Second half: v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m.
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.v[i] += p.force[i] * (half / p.mass[i]);
    p.omega[i] += p.torque[i] * (half / p.inertia[i]);
  }
}

void Simulation::compute_forces(double history_dt) {
  refresh_wall_poses();
  Particles& p = particles_;
  if (nlist_.needs_rebuild(p)) nlist_.build(p);
  stats_ = {};
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.force[i] = gravity_ * p.mass[i];
    p.torque[i] = {};
  }
  particle_forces(history_dt);
  wall_forces(history_dt);
}

void Simulation::particle_forces(double history_dt) {
  Particles& p = particles_;
  const auto& rs = nlist_.row_start();
  const auto& col = nlist_.col();
  auto& hist = nlist_.history();
  for (std::size_t i = 0; i + 1 < rs.size(); ++i) {
    const Vec3 xi = p.x[i];
    const double ri = p.radius[i];
    for (std::int32_t k = rs[i]; k < rs[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(col[k]);
      const Vec3 d = xi - p.x[j];
      const double rsum = ri + p.radius[j];
      const double dist2 = norm2(d);
      if (dist2 >= rsum * rsum) {
        hist[k] = ContactHistory{};  // contact ended: forget its history
        continue;
      }
      const double dist = std::sqrt(dist2);
      const double rj = p.radius[j];
      ContactGeometry g;
      g.normal = d / dist;
      g.overlap = rsum - dist;
      g.r_eff = ri * rj / rsum;
      g.m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
      // The contact point is the middle of the overlap, at r - delta/2 from
      // each centre (as LAMMPS pair granular): one point for both bodies, so
      // the tangential force's torques conserve angular momentum.
      g.arm_i = ri - 0.5 * g.overlap;
      g.arm_j = rj - 0.5 * g.overlap;
      const double ii = p.inertia[i] + p.mass[i] * ri * ri, ij = p.inertia[j] + p.mass[j] * rj * rj;
      g.inertia_roll = ii * ij / (ii + ij);
      // Contact-point velocities: v_i + w_i x (-r_i n) minus v_j + w_j x (r_j n).
      g.v_rel = p.v[i] - p.v[j] - cross(p.omega[i] * g.arm_i + p.omega[j] * g.arm_j, g.normal);
      g.omega_rel = p.omega[i] - p.omega[j];
      const PairParams& pp = materials_.pair(p.species[i], p.species[j]);
      const ContactResult c = evaluate_contact(pp, g, hist[k], history_dt);
      p.force[i] += c.force;
      p.force[j] -= c.force;
      p.torque[i] += c.torque_i;
      p.torque[j] += c.torque_j;
      ++stats_.particle_contacts;
      stats_.max_overlap_ratio = std::max(stats_.max_overlap_ratio, g.overlap / std::min(ri, rj));
    }
  }
}

void Simulation::wall_forces(double history_dt) {
  Particles& p = particles_;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    wall.force = {};
    wall.torque = {};
    if (!wall.active) continue;
    const Vec3 ref = wall.reference_point();
    for (std::size_t k = 0; k < wall.primitives.size(); ++k) {
      const Primitive& prim = wall.primitives[k];
      auto& hist = wall_hist_[wall_prim_offset_[w] + k];
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double ri = p.radius[i];
        const auto hit = touch(prim, wall.to_local(p.x[i]), ri);
        if (!hit) {
          hist[i] = ContactHistory{};
          continue;
        }
        ContactGeometry g;
        g.normal = wall.dir_to_world(hit->normal);
        g.overlap = hit->overlap;
        g.r_eff = ri;
        g.m_eff = p.mass[i];
        // Lever arm R, the rigid-body convention of LAMMPS and LIGGGHTS wall
        // contacts, which the analytic rolling and oblique-impact results
        // assume; a wall absorbs angular momentum anyway.
        g.arm_i = ri;
        g.arm_j = 0;
        g.inertia_roll = p.inertia[i] + p.mass[i] * ri * ri;
        const Vec3 cp = wall.to_world(hit->point);
        // Wall material velocity at the contact point; a conveyor's surface
        // speed counts only in the tangent plane.
        const Vec3 sv = wall.pose.surface_velocity;
        const Vec3 vw = wall.pose.velocity + cross(wall.pose.angular_velocity, cp - ref) +
                        (sv - g.normal * dot(sv, g.normal));
        g.v_rel = p.v[i] - cross(p.omega[i] * g.arm_i, g.normal) - vw;
        g.omega_rel = p.omega[i] - wall.pose.angular_velocity;
        const PairParams& pp = materials_.pair(p.species[i], wall.species);
        const ContactResult c = evaluate_contact(pp, g, hist[i], history_dt);
        p.force[i] += c.force;
        p.torque[i] += c.torque_i;
        wall.force -= c.force;
        wall.torque += cross(cp - ref, -c.force) + c.torque_j;
        ++stats_.wall_contacts;
        stats_.max_overlap_ratio = std::max(stats_.max_overlap_ratio, g.overlap / ri);
      }
    }
  }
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
