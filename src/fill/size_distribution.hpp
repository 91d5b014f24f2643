#pragma once
// Particle size distributions, sampled by number. Users usually give sizes by
// mass (sieve analyses are mass fractions); each distribution converts mass
// weights into the number weights it samples with.
#include <string>
#include <vector>

#include "core/rng.hpp"

namespace demix {

enum class FractionBasis { Number, Mass };

struct SizeDistribution {
  enum class Kind { Discrete, Sieve, LogNormal } kind = Kind::Discrete;
  // Discrete: diameters and their fractions.
  std::vector<double> diameters;
  std::vector<double> fractions;
  // Sieve classes: [lower, upper) diameter bounds and the class fractions.
  std::vector<double> lower, upper;
  // Log-normal in diameter: median d50 and geometric standard deviation, with
  // optional truncation.
  double d50 = 0, sigma_g = 1, d_min = 0, d_max = 0;
  FractionBasis basis = FractionBasis::Mass;

  // Diameter drawn by number.
  double sample(Rng& rng) const;
  // Mean particle volume (m^3) under the number distribution; used to turn a
  // mass or volume target into a count.
  double mean_volume() const;
  double largest() const;
  double smallest() const;

  static SizeDistribution single(double diameter);
};

}  // namespace demix
