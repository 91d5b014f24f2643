#pragma once
// Helpers shared by the physics tests: small simulations built directly from
// the engine's types, without scenario files.
#include "sim/simulation.hpp"

namespace demix::testing {

inline Simulation make_sim(const Species& s, const PairInput& pair, double dt, Vec3 gravity = {}) {
  Simulation sim;
  sim.materials().add_species(s);
  sim.materials().set_default(pair);
  sim.materials().finalize();
  sim.set_time_step(dt);
  sim.set_gravity(gravity);
  return sim;
}

// Two materials: particle species 0 and wall species 1.
inline Simulation make_sim(const Species& particle, const Species& wall, const PairInput& pair, double dt,
                           Vec3 gravity = {}) {
  Simulation sim;
  sim.materials().add_species(particle);
  sim.materials().add_species(wall);
  sim.materials().set_default(pair);
  sim.materials().finalize();
  sim.set_time_step(dt);
  sim.set_gravity(gravity);
  return sim;
}

}  // namespace demix::testing
