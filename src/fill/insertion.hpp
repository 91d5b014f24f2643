#pragma once
// Filling: insert spheres into a region without overlapping existing
// particles or walls (random sequential addition), up to a count, a mass or a
// volume fraction; or pour them from a feed region at a mass rate.
#include <string>
#include <vector>

#include "fill/region.hpp"
#include "fill/size_distribution.hpp"
#include "sim/simulation.hpp"

namespace demix {

struct MixtureComponent {
  int species = 0;
  SizeDistribution size;
  double fraction = 1;  // share of the mixture, by `InsertSpec::basis`
};

struct InsertSpec {
  std::string name;
  Region region;
  std::vector<MixtureComponent> components;
  FractionBasis basis = FractionBasis::Mass;  // how component fractions are meant
  enum class Target { Count, Mass, VolumeFraction } target = Target::Count;
  double amount = 0;  // count, kg, or volume fraction
  Vec3 velocity;      // initial velocity of inserted particles
  int attempts_per_particle = 5000;
};

struct InsertResult {
  std::size_t placed = 0;
  std::size_t requested = 0;
  double mass = 0;
};

// Decide the list of (component, diameter) to insert for this target, with the
// component fractions honoured exactly (to one particle), largest first.
struct PlannedParticle {
  int component;
  double diameter;
};
std::vector<PlannedParticle> plan_particles(const InsertSpec& spec, const MaterialTable& mat, Rng& rng);
// Same for a given mass per component (pouring keeps a running remainder).
std::vector<PlannedParticle> plan_by_mass(const InsertSpec& spec, const MaterialTable& mat,
                                          std::vector<double>& mass_due, Rng& rng);

// Place the planned particles. When `all_or_error` is true a particle that
// cannot be placed raises RunError; otherwise placement stops at the first such
// particle and the rest are returned in `left_over`.
InsertResult place_particles(Simulation& sim, const InsertSpec& spec, std::vector<PlannedParticle> plan,
                             Rng& rng, bool all_or_error, std::vector<PlannedParticle>* left_over = nullptr);

InsertResult insert(Simulation& sim, const InsertSpec& spec, Rng& rng);

}  // namespace demix
