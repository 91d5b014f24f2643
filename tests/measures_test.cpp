// Measures against configurations whose answer is known by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "measure/binning.hpp"
#include "measure/contacts.hpp"
#include "measure/mixing.hpp"
#include "measure/statistics.hpp"

namespace demix {
namespace {

void add(Snapshot& s, int species, Vec3 x, double mass = 1.0, double radius = 0.001) {
  s.id.push_back(static_cast<std::int64_t>(s.id.size()));
  s.species.push_back(species);
  s.radius.push_back(radius);
  s.mass.push_back(mass);
  s.x.push_back(x);
  s.v.push_back({});
}

TEST(Lacey, EveryBinAtTheMeanGivesNOverNMinusOne) {
  // 40 bins of n = 10 particles, 3 of the tracked species in each: S^2 = 0.
  std::vector<Bin> bins(40, Bin{3.0, 10.0, 10});
  const MixingIndices m = mixing_indices(bins, 1);
  EXPECT_EQ(m.bins_used, 40);
  EXPECT_DOUBLE_EQ(m.overall_fraction, 0.3);
  EXPECT_DOUBLE_EQ(m.variance, 0.0);
  EXPECT_NEAR(m.lacey, 10.0 / 9.0, 1e-12);
  EXPECT_NEAR(m.danckwerts, 0.0, 1e-15);
  EXPECT_NEAR(m.rsd, 0.0, 1e-15);
}

TEST(Lacey, FullySegregatedBinsGiveZeroAndDanckwertsOne) {
  // 30 pure bins of species A, 70 pure bins of the other: p = 0.3.
  std::vector<Bin> bins;
  for (int k = 0; k < 30; ++k) bins.push_back({8.0, 8.0, 8});
  for (int k = 0; k < 70; ++k) bins.push_back({0.0, 8.0, 8});
  const MixingIndices m = mixing_indices(bins, 1);
  EXPECT_NEAR(m.lacey, 0.0, 1e-12);
  EXPECT_NEAR(m.danckwerts, 1.0, 1e-12);
  // RSD = s / mean with s the sample standard deviation of 30 ones and 70 zeros.
  EXPECT_NEAR(m.rsd, std::sqrt(0.3 * 0.7 * 100.0 / 99.0) / 0.3, 1e-12);
}

TEST(Lacey, RandomMixtureIsNearOne) {
  // Bins filled by independent draws: the variance of the bin fractions is the
  // binomial p(1-p)/n, so M is 1 within its sampling error (about 3 % here).
  std::mt19937_64 rng(7);
  std::bernoulli_distribution coin(0.4);
  std::vector<Bin> bins;
  for (int k = 0; k < 2000; ++k) {
    Bin b;
    for (int i = 0; i < 20; ++i) {
      b.mass += 1;
      b.count += 1;
      if (coin(rng)) b.mass_species += 1;
    }
    bins.push_back(b);
  }
  const MixingIndices m = mixing_indices(bins, 1);
  EXPECT_NEAR(m.lacey, 1.0, 0.1);
  EXPECT_NEAR(m.danckwerts, 1.0 / 20, 0.01);
}

TEST(Lacey, NearlyEmptyBinsAreLeftOut) {
  std::vector<Bin> bins(10, Bin{5.0, 10.0, 10});
  bins.push_back({1.0, 1.0, 1});  // one particle: fraction 1, meaningless
  EXPECT_EQ(mixing_indices(bins, 5).bins_used, 10);
  EXPECT_NEAR(mixing_indices(bins, 5).lacey, 10.0 / 9.0, 1e-12);
}

// A bed of height 1 with the large species (volume share c) fully on top:
// D_sv = 2/(3 - 2c) (study 004's D_max).
TEST(VerticalIndex, LargeOnTopGivesTheMaximum) {
  const double c = 0.3;
  Snapshot s;
  const int n = 1000;
  for (int k = 0; k < n; ++k) add(s, 1, {0, 0, (1 - c) * (k + 0.5) / n});     // small, bottom layer
  for (int k = 0; k < n; ++k) add(s, 0, {0, 0, 1 - c + c * (k + 0.5) / n});   // large, top layer
  const VerticalRadial r = vertical_radial(s, 0, 1, {0, 0, 0}, {0, 0, 1});
  EXPECT_NEAR(r.d_sv, 2 / (3 - 2 * c), 1e-12);
  // Swapped roles: the small species on top gives the negative index.
  const VerticalRadial w = vertical_radial(s, 1, 0, {0, 0, 0}, {0, 0, 1});
  EXPECT_NEAR(w.d_sv, -2 * (0.85 - 0.35) / 1.2, 1e-12);
}

TEST(VerticalIndex, MixedBedGivesZeroAndRadialIndexSeesTheCore) {
  Snapshot s;
  for (int k = 0; k < 500; ++k) {
    const double z = (k + 0.5) / 500;
    add(s, 0, {0.02, 0, z});   // large at radius 0.02
    add(s, 1, {0, 0.01, z});   // small at radius 0.01
  }
  const VerticalRadial r = vertical_radial(s, 0, 1, {0, 0, 0}, {0, 0, 1});
  EXPECT_NEAR(r.d_sv, 0.0, 1e-12);
  EXPECT_NEAR(r.d_sr, 2 * (0.02 - 0.01) / 0.03, 1e-12);
}

TEST(KineticsFit, RecoversParametersFromExactData) {
  std::vector<double> t, d;
  for (int k = 0; k < 120; ++k) {
    t.push_back(2.0 + 0.1 * k);  // t0 = 2 s: the fit measures time from the first sample
    d.push_back(0.62 + (0.05 - 0.62) * std::exp(-0.7 * 0.1 * k));
  }
  const KineticsFit f = fit_kinetics(t, d);
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_NEAR(f.d_final, 0.62, 1e-7);
  EXPECT_NEAR(f.d_initial, 0.05, 1e-7);
  EXPECT_NEAR(f.rate, 0.7, 1e-7);
}

TEST(KineticsFit, RecoversParametersFromNoisyDataWithinTheirErrors) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<double> t, d;
  for (int k = 0; k < 200; ++k) {
    t.push_back(0.05 * k);
    d.push_back(0.5 + (-0.1 - 0.5) * std::exp(-1.2 * t.back()) + noise(rng));
  }
  const KineticsFit f = fit_kinetics(t, d);
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_GT(f.se_final, 0);
  EXPECT_GT(f.se_rate, 0);
  EXPECT_LT(std::fabs(f.d_final - 0.5), 4 * f.se_final);
  EXPECT_LT(std::fabs(f.d_initial + 0.1), 4 * f.se_initial);
  EXPECT_LT(std::fabs(f.rate - 1.2), 4 * f.se_rate);
  EXPECT_LT(f.se_rate, 0.2);  // the data determine k well
  EXPECT_NEAR(f.rms_residual, 0.02, 0.004);
}

TEST(KineticsFit, SaysWhyWhenThereIsTooLittleData) {
  const KineticsFit f = fit_kinetics({0, 1, 2}, {0.1, 0.2, 0.3});
  EXPECT_FALSE(f.ok);
  EXPECT_FALSE(f.message.empty());
}

TEST(Comparisons, PearsonCohenAlphaOnHandComputedSets) {
  const std::vector<double> a{1, 2, 3, 4, 5}, b{2, 4, 6, 8, 10}, c{5, 4, 3, 2, 1};
  EXPECT_NEAR(pearson(a, b), 1.0, 1e-12);
  EXPECT_NEAR(pearson(a, c), -1.0, 1e-12);
  EXPECT_NEAR(pearson({1, 2, 3}, {1, 3, 2}), 0.5, 1e-12);
  // Means 3 and 5, both sample standard deviations sqrt(2.5): d = -2/sqrt(2.5).
  EXPECT_NEAR(cohens_d(a, {3, 4, 5, 6, 7}), -2 / std::sqrt(2.5), 1e-12);
  // Run means 1, 2, 3 (s = 1); each run's repetitions have s = 0.5: alpha = 2.
  EXPECT_NEAR(repetition_alpha({{0.5, 1.0, 1.5}, {1.5, 2.0, 2.5}, {2.5, 3.0, 3.5}}), 2.0, 1e-12);
  EXPECT_THROW(pearson({1, 1, 1}, {1, 2, 3}), std::invalid_argument);
}

TEST(Comparisons, NormalisedTimeResamplingInterpolates) {
  const auto y = resample_normalised({10, 11, 13}, {0, 1, 3}, 5);  // y = t - 10
  ASSERT_EQ(y.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(y[k], 3.0 * k / 4, 1e-12);
}

// Study 000's grid on a slab 60 mm x 20 mm of 10 mm cells.
TEST(LocalGrid, LevelsBandsAndEmptyCells) {
  LocalGridSpec g;
  g.origin = {0, 0, 0};
  g.width = 0.06;
  g.height = 0.02;
  g.cell = 0.01;
  g.species = 0;
  g.min_particles = 3;
  Snapshot s;
  // Bottom row: each cell 2 of species 0 and 2 of species 1 (ratio 1 at x0 = 0.5),
  // except cell 0 (pure species 0: ratio 2, "++") and cell 5 (pure 1: ratio 0, "--").
  for (int iu = 0; iu < 6; ++iu)
    for (int k = 0; k < 4; ++k) {
      const int sp = iu == 0 ? 0 : iu == 5 ? 1 : k % 2;
      add(s, sp, {0.01 * iu + 0.002 + 0.002 * k, 0, 0.005});
    }
  add(s, 0, {0.035, 0, 0.015});  // top row: one particle, nearly empty
  const LocalGridResult r = local_grid(s, g, 0.5);
  ASSERT_EQ(r.cells.size(), 12u);
  EXPECT_EQ(r.cells[0].level, 4);
  EXPECT_NEAR(r.cells[0].ratio, 2.0, 1e-12);
  EXPECT_EQ(r.cells[5].level, 0);
  for (int iu = 1; iu < 5; ++iu) EXPECT_EQ(r.cells[iu].level, 2) << iu;
  // Bands by default width/6 and width/3 from the centre line u = 30 mm:
  // cells 2, 3 (offset 5 mm) centre; 1, 4 (15 mm) middle; 0, 5 (25 mm) edge.
  EXPECT_EQ(r.cells[2].band, 0);
  EXPECT_EQ(r.cells[1].band, 1);
  EXPECT_EQ(r.cells[0].band, 2);
  EXPECT_EQ(r.occupied[0], 2);
  EXPECT_EQ(r.level_count[0][2], 2);
  EXPECT_EQ(r.level_count[2][4], 1);
  EXPECT_EQ(r.level_count[2][0], 1);
  EXPECT_EQ(r.empty[0], 1);  // the lone particle's cell
  EXPECT_EQ(r.cells[9].level, -1);
  EXPECT_NEAR(slab_fraction(s, g), 13.0 / 25.0, 1e-12);
}

// Cells a wall cuts hold few particles for their volume: with a solid-fraction
// rule they are left out as nearly empty.
TEST(LocalGrid, SolidFractionRuleLeavesOutSparseCells) {
  LocalGridSpec g;
  g.width = 0.02;
  g.height = 0.01;
  g.cell = 0.01;
  g.thickness = 0.01;
  g.min_particles = 1;
  Snapshot s;
  // Cell 0: 40 spheres of 1 mm radius, solid fraction 40 x 4.19e-9 / 1e-6 = 0.168.
  for (int k = 0; k < 40; ++k) add(s, k % 2, {0.001 + 0.0002 * k, 0, 0.005}, 1.0, 0.001);
  // Cell 1: 10 of them, solid fraction 0.042.
  for (int k = 0; k < 10; ++k) add(s, k % 2, {0.011 + 0.0008 * k, 0, 0.005}, 1.0, 0.001);
  const LocalGridResult all = local_grid(s, g, 0.5);
  EXPECT_EQ(all.occupied[0] + all.occupied[1] + all.occupied[2], 2);
  g.min_solid_fraction = 0.1;
  const LocalGridResult r = local_grid(s, g, 0.5);
  EXPECT_EQ(r.cells[0].level, 2);
  EXPECT_EQ(r.cells[1].level, -1);
  EXPECT_NEAR(r.cells[0].volume, 40 * 4.0 / 3.0 * std::numbers::pi * 1e-9, 1e-18);
}

TEST(LocalGrid, ThresholdsAreInclusiveAsDocumented) {
  const std::array<double, 4> t{0.5, 0.9, 1.1, 1.5};
  EXPECT_EQ(classify_level(0.49, t), 0);
  EXPECT_EQ(classify_level(0.5, t), 1);
  EXPECT_EQ(classify_level(0.9, t), 2);
  EXPECT_EQ(classify_level(1.1, t), 2);
  EXPECT_EQ(classify_level(1.5, t), 3);
  EXPECT_EQ(classify_level(1.51, t), 4);
}

// A uniform random packing of a cylinder: the composition of every annulus
// is the overall one, and each species' profile follows the annulus area.
TEST(Annuli, UniformPackingGivesAFlatProfile) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  Snapshot s;
  const double R = 0.05;
  for (int k = 0; k < 40000; ++k) {
    const double r = R * std::sqrt(u(rng)), phi = 2 * std::numbers::pi * u(rng);
    add(s, k % 2, {r * std::cos(phi), r * std::sin(phi), 0.1 * u(rng)}, 1.0, 0.001);
  }
  const auto vol = annulus_volumes(s, {0, 0, 0}, {0, 0, 1}, 0.005, R, 2);
  ASSERT_EQ(vol.size(), 10u);
  double total = 0;
  for (const auto& row : vol) total += row[0] + row[1];
  for (std::size_t b = 0; b < vol.size(); ++b) {
    const double share = vol[b][0] / (vol[b][0] + vol[b][1]);
    EXPECT_NEAR(share, 0.5, b == 0 ? 0.05 : 0.025) << "annulus " << b;
    // Area share of annulus b: ((b+1)^2 - b^2) / 100.
    const double area = (2.0 * b + 1) / 100;
    EXPECT_NEAR((vol[b][0] + vol[b][1]) / total, area, 0.15 * area + 0.002) << "annulus " << b;
  }
}

TEST(Histogram, DensityIntegratesToTheShareInRange) {
  const auto h = histogram_density({0.15, 0.25, 0.31, 0.35, 5.0}, 0, 0.4, 4);
  double integral = 0;
  for (double d : h) integral += d * 0.1;
  EXPECT_NEAR(integral, 4.0 / 5.0, 1e-12);
  EXPECT_NEAR(h[3], 2 / (5 * 0.1), 1e-12);
}

// A hand-built network: a square of four particles touching along its
// sides, plus one wall contact.
TEST(ContactStats, HandBuiltNetworkGivesItsCoordinationAndRose) {
  Snapshot s;
  s.species_names = {"coarse", "fine"};
  s.wall_names = {"floor"};
  add(s, 0, {0, 0, 0});
  add(s, 0, {1, 0, 0});
  add(s, 1, {1, 0, 1});
  add(s, 1, {0, 0, 1});
  auto contact = [&](int i, int j, Vec3 n, double f) { s.contacts.push_back({i, j, {}, n, f}); };
  // Normals 10 degrees off the axes, so that none lies on a bin edge.
  const double a = 10 * std::numbers::pi / 180;
  const Vec3 across{std::cos(a), 0, std::sin(a)}, up{-std::sin(a), 0, std::cos(a)};
  contact(1, 0, across, 2.0);  // coarse-coarse, horizontal
  contact(2, 1, up, 4.0);      // fine-coarse, vertical
  contact(2, 3, across, 6.0);  // fine-fine, horizontal
  contact(3, 0, up, 8.0);      // fine-coarse, vertical
  contact(0, -1, up, 10.0);    // coarse-floor
  const ContactStats c = contact_stats(s);
  EXPECT_EQ(c.pair_contacts, 4u);
  EXPECT_EQ(c.wall_contacts, 1u);
  EXPECT_DOUBLE_EQ(c.coordination, 2.0);  // 2 x 4 / 4
  EXPECT_DOUBLE_EQ(c.coordination_with_walls, 9.0 / 4.0);
  EXPECT_EQ(c.pair_count[0 * 2 + 0], 1u);
  EXPECT_EQ(c.pair_count[0 * 2 + 1], 2u);
  EXPECT_EQ(c.pair_count[1 * 2 + 1], 1u);
  EXPECT_DOUBLE_EQ(c.mean_pair_force(1, 0), 6.0);
  EXPECT_DOUBLE_EQ(c.mean_wall_force(0, 0), 10.0);
  // Rose in the x-z plane, 4 bins of 90 degrees starting at +x: the normals
  // at 10 degrees fall in bins 0 and 2, those at 100 degrees in bins 1 and 3.
  const RoseDiagram r = rose_diagram(s, {1, 0, 0}, {0, 0, 1}, 4, false);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(r.share[k], 0.25, 1e-12) << k;
  EXPECT_NEAR(r.mean_force[0], 4.0, 1e-12);  // (2 + 6) / 2
  EXPECT_NEAR(r.mean_force[1], 6.0, 1e-12);  // (4 + 8) / 2
  EXPECT_NEAR(r.mean_force[2], 4.0, 1e-12);
  const RoseDiagram rw = rose_diagram(s, {1, 0, 0}, {0, 0, 1}, 4, true);
  EXPECT_NEAR(rw.share[1], 0.3, 1e-12);  // 1.5 of 5 contacts point up
}

TEST(Binning, GridsPutEachParticleWhereItsCentreIs) {
  Snapshot s;
  add(s, 0, {0.005, 0, 0.005});
  add(s, 1, {0.015, 0, 0.005});
  add(s, 0, {0.0, 0.012, 0.025});
  const auto cubic = bin_composition(s, {BinShape::Cubic, {0, 0, 0}, {0, 0, 1}, 0.01}, 0, nullptr);
  EXPECT_EQ(cubic.size(), 3u);
  const auto vertical = bin_composition(s, {BinShape::Vertical, {0, 0, 0}, {0, 0, 1}, 0.01}, 0, nullptr);
  ASSERT_EQ(vertical.size(), 2u);
  EXPECT_EQ(vertical[0].count, 2);
  EXPECT_DOUBLE_EQ(vertical[0].mass_species, 1.0);
  const auto radial = bin_composition(s, {BinShape::Radial, {0, 0, 0}, {0, 0, 1}, 0.01}, 0, nullptr);
  ASSERT_EQ(radial.size(), 2u);  // radii 5, 15 and 12 mm
  EXPECT_EQ(radial[1].count, 2);
  const auto sectors =
      bin_composition(s, {BinShape::Circumferential, {0, 0, 0}, {0, 0, 1}, std::numbers::pi / 3}, 0, nullptr);
  EXPECT_EQ(sectors.size(), 2u);  // angles 0, 0 and 90 degrees (about z, from any_perpendicular)
}

}  // namespace
}  // namespace demix
