#include "measure/snapshot_of.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace demix {

Snapshot snapshot_of(const Simulation& sim, bool with_contacts) {
  Snapshot s;
  const Particles& p = sim.particles();
  const Bodies& b = sim.bodies();
  s.time = sim.time();
  if (b.size() == 0) {
    s.id = p.id;
    s.species.assign(p.species.begin(), p.species.end());
    s.radius = p.radius;
    s.mass = p.mass;
    s.x = p.x;
    s.v = p.v;
    s.omega = p.omega;
    s.force = p.force;
  } else {
    // Free spheres in slot order, then the bodies in order.
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.body[i] >= 0) continue;
      s.id.push_back(p.id[i]);
      s.species.push_back(p.species[i]);
      s.radius.push_back(p.radius[i]);
      s.mass.push_back(p.mass[i]);
      s.x.push_back(p.x[i]);
      s.v.push_back(p.v[i]);
      s.omega.push_back(p.omega[i]);
      s.force.push_back(p.force[i]);
    }
    s.orientation.assign(s.id.size(), Quaternion{});
    const bool sq = std::any_of(b.is_superquadric.begin(), b.is_superquadric.end(), [](std::uint8_t f) { return f; });
    if (sq) {
      s.half_axes.assign(s.id.size(), Vec3{});
      s.exponents.assign(s.id.size(), {0.0, 0.0});
    }
    for (std::size_t k = 0; k < b.size(); ++k) {
      if (sq) {
        s.half_axes.push_back(b.is_superquadric[k] ? b.superquadric[k].half_axes : Vec3{});
        s.exponents.push_back(b.is_superquadric[k] ? std::array<double, 2>{b.superquadric[k].n1, b.superquadric[k].n2}
                                                   : std::array<double, 2>{0.0, 0.0});
      }
      s.id.push_back(b.id[k]);
      s.species.push_back(b.species[k]);
      s.radius.push_back(b.radius_eq[k]);
      s.mass.push_back(b.mass[k]);
      s.x.push_back(b.x[k]);
      s.v.push_back(b.v[k]);
      s.omega.push_back(b.omega[k]);
      s.force.push_back(b.force[k]);
      s.orientation.push_back(b.q[k]);
    }
  }
  for (int k = 0; k < sim.materials().count(); ++k) s.species_names.push_back(sim.materials().species(k).name);
  for (const Wall& w : sim.walls()) s.wall_names.push_back(w.name);
  if (with_contacts) {
    sim.contact_census(s.contacts);
    if (b.size() > 0) {
      // Particle slots to snapshot entries: a body's spheres are the body.
      std::vector<std::int32_t> entry(p.size());
      std::int32_t free = 0;
      for (std::size_t i = 0; i < p.size(); ++i)
        if (p.body[i] < 0) entry[i] = free++;
      for (std::size_t i = 0; i < p.size(); ++i)
        if (p.body[i] >= 0) entry[i] = free + p.body[i];
      for (ContactRecord& c : s.contacts) {
        c.i = entry[c.i];
        if (c.j >= 0) c.j = entry[c.j];
      }
    }
    s.has_contacts = true;
  }
  return s;
}

}  // namespace demix
