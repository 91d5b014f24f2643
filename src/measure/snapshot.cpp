#include "measure/snapshot_of.hpp"

namespace demix {

Snapshot snapshot_of(const Simulation& sim, bool with_contacts) {
  Snapshot s;
  const Particles& p = sim.particles();
  s.time = sim.time();
  s.id = p.id;
  s.species.assign(p.species.begin(), p.species.end());
  s.radius = p.radius;
  s.mass = p.mass;
  s.x = p.x;
  s.v = p.v;
  for (int k = 0; k < sim.materials().count(); ++k) s.species_names.push_back(sim.materials().species(k).name);
  for (const Wall& w : sim.walls()) s.wall_names.push_back(w.name);
  if (with_contacts) {
    sim.contact_census(s.contacts);
    s.has_contacts = true;
  }
  return s;
}

}  // namespace demix
