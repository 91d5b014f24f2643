#include "fill/size_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace demix {
namespace {

double sphere_volume(double d) { return std::numbers::pi / 6 * d * d * d; }

std::size_t pick(const std::vector<double>& w, Rng& rng) {
  const double total = std::accumulate(w.begin(), w.end(), 0.0);
  double u = rng.uniform() * total;
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (u < w[k]) return k;
    u -= w[k];
  }
  return w.size() - 1;
}

// Inverse CDF of the number density within a sieve class [a, b). By number the
// diameter is uniform; by mass the class's mass is spread uniformly in
// diameter, so the number density goes as d^-3:
//   F(d) = (a^-2 - d^-2) / (a^-2 - b^-2).
double sample_in_class(double a, double b, FractionBasis basis, Rng& rng) {
  const double u = rng.uniform();
  if (basis == FractionBasis::Number || a == b) return a + (b - a) * u;
  const double ia = 1 / (a * a), ib = 1 / (b * b);
  return 1 / std::sqrt(ia - u * (ia - ib));
}

// Mean of d^3 within a class under the same density.
double mean_cube_in_class(double a, double b, FractionBasis basis) {
  if (a == b) return a * a * a;
  if (basis == FractionBasis::Number) return (std::pow(b, 4) - std::pow(a, 4)) / (4 * (b - a));
  // density ~ d^-3 normalised: c = 2 / (a^-2 - b^-2); E[d^3] = c (b - a)
  return 2 * (b - a) / (1 / (a * a) - 1 / (b * b));
}

// Number weights of each discrete size or sieve class.
std::vector<double> number_weights(const SizeDistribution& s) {
  std::vector<double> w = s.fractions;
  if (s.basis == FractionBasis::Mass)
    for (std::size_t k = 0; k < w.size(); ++k) {
      const double c = s.kind == SizeDistribution::Kind::Discrete
                           ? std::pow(s.diameters[k], 3)
                           : mean_cube_in_class(s.lower[k], s.upper[k], s.basis);
      w[k] /= c;
    }
  return w;
}

// Median of the number distribution: for a log-normal by mass, the number
// distribution is log-normal with the same spread and median
// d50 exp(-3 ln^2 sigma_g) (Hatch & Choate 1929).
double number_median(const SizeDistribution& s) {
  const double ls = std::log(s.sigma_g);
  return s.basis == FractionBasis::Mass ? s.d50 * std::exp(-3 * ls * ls) : s.d50;
}

}  // namespace

SizeDistribution SizeDistribution::single(double diameter) {
  SizeDistribution s;
  s.kind = Kind::Discrete;
  s.diameters = {diameter};
  s.fractions = {1.0};
  s.basis = FractionBasis::Number;
  return s;
}

double SizeDistribution::sample(Rng& rng) const {
  switch (kind) {
    case Kind::Discrete: return diameters[pick(number_weights(*this), rng)];
    case Kind::Sieve: {
      const std::size_t k = pick(number_weights(*this), rng);
      return sample_in_class(lower[k], upper[k], basis, rng);
    }
    case Kind::LogNormal: {
      const double med = number_median(*this), ls = std::log(sigma_g);
      for (int tries = 0; tries < 100000; ++tries) {
        const double d = med * std::exp(ls * rng.normal());
        if ((d_min <= 0 || d >= d_min) && (d_max <= 0 || d <= d_max)) return d;
      }
      return std::clamp(med, d_min, d_max > 0 ? d_max : med);
    }
  }
  return 0;
}

double SizeDistribution::mean_volume() const {
  switch (kind) {
    case Kind::Discrete:
    case Kind::Sieve: {
      const std::vector<double> w = number_weights(*this);
      const double total = std::accumulate(w.begin(), w.end(), 0.0);
      double v = 0;
      for (std::size_t k = 0; k < w.size(); ++k) {
        const double c = kind == Kind::Discrete ? std::pow(diameters[k], 3)
                                                : mean_cube_in_class(lower[k], upper[k], basis);
        v += w[k] / total * std::numbers::pi / 6 * c;
      }
      return v;
    }
    case Kind::LogNormal: {
      // Numerical expectation over the truncated distribution (deterministic quadrature).
      const double med = number_median(*this), ls = std::log(sigma_g);
      double num = 0, den = 0;
      for (int k = -4000; k <= 4000; ++k) {
        const double z = k * 0.002;
        const double d = med * std::exp(ls * z);
        if ((d_min > 0 && d < d_min) || (d_max > 0 && d > d_max)) continue;
        const double w = std::exp(-0.5 * z * z);
        num += w * sphere_volume(d);
        den += w;
      }
      return den > 0 ? num / den : sphere_volume(med);
    }
  }
  return 0;
}

double SizeDistribution::largest() const {
  switch (kind) {
    case Kind::Discrete: return *std::max_element(diameters.begin(), diameters.end());
    case Kind::Sieve: return *std::max_element(upper.begin(), upper.end());
    case Kind::LogNormal: return d_max > 0 ? d_max : number_median(*this) * std::pow(sigma_g, 4);
  }
  return 0;
}

double SizeDistribution::smallest() const {
  switch (kind) {
    case Kind::Discrete: return *std::min_element(diameters.begin(), diameters.end());
    case Kind::Sieve: return *std::min_element(lower.begin(), lower.end());
    case Kind::LogNormal: return d_min > 0 ? d_min : number_median(*this) / std::pow(sigma_g, 4);
  }
  return 0;
}

}  // namespace demix
