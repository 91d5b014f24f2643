// Size distributions: sampled by number, they must reproduce the fractions the
// user gave, by number or by mass.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "fill/size_distribution.hpp"

namespace demix {
namespace {

constexpr int kSamples = 400000;

// Mass share of each [edges[k], edges[k+1]) bin among samples.
std::vector<double> mass_shares(const SizeDistribution& s, const std::vector<double>& edges, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> m(edges.size() - 1, 0.0);
  double total = 0;
  for (int k = 0; k < kSamples; ++k) {
    const double d = s.sample(rng);
    const double v = d * d * d;
    for (std::size_t b = 0; b + 1 < edges.size(); ++b)
      if (d >= edges[b] && d < edges[b + 1]) m[b] += v;
    total += v;
  }
  for (double& x : m) x /= total;
  return m;
}

TEST(SizeDistribution, DiscreteByMassGivesTheMassFractions) {
  SizeDistribution s;
  s.diameters = {0.003, 0.006};
  s.fractions = {0.5, 0.5};
  s.basis = FractionBasis::Mass;
  // Equal masses of 3 and 6 mm spheres means 8 small per large by number.
  const auto m = mass_shares(s, {0.002, 0.004, 0.007}, 1);
  EXPECT_NEAR(m[0], 0.5, 0.01);
  EXPECT_NEAR(m[1], 0.5, 0.01);
  const double expected_volume = std::numbers::pi / 6 * (8.0 / 9 * 27e-9 + 1.0 / 9 * 216e-9);
  EXPECT_NEAR(s.mean_volume() / expected_volume, 1.0, 1e-12);
}

TEST(SizeDistribution, DiscreteByNumberGivesTheNumberFractions) {
  SizeDistribution s;
  s.diameters = {0.001, 0.002, 0.004};
  s.fractions = {0.2, 0.3, 0.5};
  s.basis = FractionBasis::Number;
  Rng rng(2);
  int counts[3] = {0, 0, 0};
  for (int k = 0; k < kSamples; ++k) {
    const double d = s.sample(rng);
    counts[d < 0.0015 ? 0 : (d < 0.003 ? 1 : 2)]++;
  }
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(double(counts[c]) / kSamples, s.fractions[c], 0.005);
}

TEST(SizeDistribution, SieveClassesByMassGiveTheClassMassFractions) {
  // A pellet-like sieve analysis: 8-10, 10-12.5, 12.5-16 mm with mass fractions.
  SizeDistribution s;
  s.kind = SizeDistribution::Kind::Sieve;
  s.lower = {0.008, 0.010, 0.0125};
  s.upper = {0.010, 0.0125, 0.016};
  s.fractions = {0.2, 0.5, 0.3};
  s.basis = FractionBasis::Mass;
  const auto m = mass_shares(s, {0.008, 0.010, 0.0125, 0.016}, 3);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c], s.fractions[c], 0.01);
  // Within a class the mass is spread evenly in diameter: the two halves of
  // the middle class hold equal mass.
  const auto h = mass_shares(s, {0.010, 0.01125, 0.0125}, 4);
  EXPECT_NEAR(h[0] / (h[0] + h[1]), 0.5, 0.01);
}

TEST(SizeDistribution, LogNormalByMassHasItsMassMedianAtD50) {
  SizeDistribution s;
  s.kind = SizeDistribution::Kind::LogNormal;
  s.d50 = 0.002;
  s.sigma_g = 1.5;
  s.basis = FractionBasis::Mass;
  const auto m = mass_shares(s, {0.0, s.d50, 1.0}, 5);
  EXPECT_NEAR(m[0], 0.5, 0.01);
}

TEST(SizeDistribution, LogNormalByNumberHasItsNumberMedianAtD50AndRespectsBounds) {
  SizeDistribution s;
  s.kind = SizeDistribution::Kind::LogNormal;
  s.d50 = 0.002;
  s.sigma_g = 2.0;
  s.d_min = 0.001;
  s.d_max = 0.004;
  s.basis = FractionBasis::Number;
  Rng rng(6);
  int below = 0;
  for (int k = 0; k < kSamples; ++k) {
    const double d = s.sample(rng);
    ASSERT_GE(d, s.d_min);
    ASSERT_LE(d, s.d_max);
    below += d < s.d50;
  }
  // Truncation symmetric in log space keeps the median.
  EXPECT_NEAR(double(below) / kSamples, 0.5, 0.005);
}

TEST(SizeDistribution, SameSeedSameSequence) {
  SizeDistribution s;
  s.kind = SizeDistribution::Kind::LogNormal;
  s.d50 = 0.002;
  s.sigma_g = 1.3;
  Rng a(42), b(42);
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(s.sample(a), s.sample(b));
}

}  // namespace
}  // namespace demix
