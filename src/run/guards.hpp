#pragma once
// Guards against a run that silently produces nonsense. After each step they
// check (cheaply) for non-finite state, overlaps too deep for the contact model
// (a time step too large for the stiffness), particles leaving the domain when
// the scenario says that is an error, and mechanical energy growing although
// nothing feeds energy in. Each failure names the particle, the step and the
// likely cause.
#include <string>

#include "io/binary_io.hpp"
#include "scenario/scenario.hpp"
#include "sim/simulation.hpp"

namespace demix {

class Guards {
 public:
  explicit Guards(GuardConfig cfg) : cfg_(cfg) {}

  // Throws RunError when a guard fires.
  void after_step(const Simulation& sim, const std::string& stage, std::size_t lost_before, bool energy_input);
  // Start a new energy watch (at each stage start, after its actions).
  void reset_energy() { watching_ = false; }

  void save(BinaryWriter& w) const;
  void load(BinaryReader& r);

 private:
  void check_finite(const Simulation& sim, const std::string& stage) const;
  void check_overlap(const Simulation& sim, const std::string& stage) const;
  void check_energy(const Simulation& sim, const std::string& stage, bool energy_input);

  GuardConfig cfg_;
  bool watching_ = false;
  double e_min_ = 0;
  double tolerance_ = 0;
};

// Mechanical energy: kinetic plus gravitational potential, J.
double mechanical_energy(const Simulation& sim);

}  // namespace demix
