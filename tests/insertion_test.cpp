// Filling: insertion without overlap up to a count, mass or volume fraction,
// with the mixture's fractions honoured, never overlapping walls.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <cstring>
#include <numbers>

#include "core/error.hpp"
#include "fill/insertion.hpp"
#include "neighbor/neighbor_list.hpp"
#include "test_support.hpp"

namespace demix {
namespace {

Simulation two_species_sim() {
  Simulation sim;
  sim.materials().add_species({"large", 2500, 1e7, 0.25});
  sim.materials().add_species({"small", 2500, 1e7, 0.25});
  sim.materials().add_species({"heavy", 7800, 1e7, 0.25});
  sim.materials().finalize();
  return sim;
}

InsertSpec binary_spec(InsertSpec::Target target, double amount) {
  InsertSpec spec;
  spec.name = "test";
  spec.region.kind = Region::Kind::Box;
  spec.region.lo = {0, 0, 0};
  spec.region.hi = {0.06, 0.06, 0.06};
  spec.components = {{0, SizeDistribution::single(0.006), 0.5}, {1, SizeDistribution::single(0.003), 0.5}};
  spec.basis = FractionBasis::Mass;
  spec.target = target;
  spec.amount = amount;
  return spec;
}

void expect_no_overlaps(const Simulation& sim) {
  EXPECT_TRUE(brute_force_pairs(sim.particles(), -1e-15).empty()) << "inserted particles overlap";
}

double species_mass(const Simulation& sim, int s) {
  double m = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    if (sim.particles().species[i] == s) m += sim.particles().mass[i];
  return m;
}

TEST(Insertion, CountWithEqualMassFractions) {
  Simulation sim = two_species_sim();
  Rng rng(1);
  const InsertResult r = insert(sim, binary_spec(InsertSpec::Target::Count, 900), rng);
  EXPECT_EQ(r.placed, 900u);
  EXPECT_EQ(sim.particles().size(), 900u);
  // Equal masses of 6 and 3 mm spheres: 8 small per large, 100 + 800.
  int large = 0;
  for (int s : sim.particles().species) large += s == 0;
  EXPECT_EQ(large, 100);
  expect_no_overlaps(sim);
  for (const Vec3& x : sim.particles().x)
    for (int d = 0; d < 3; ++d) {
      EXPECT_GE(x[d], 0.0);
      EXPECT_LE(x[d], 0.06);
    }
}

TEST(Insertion, MassTargetIsMetWithinHalfAParticlePerComponent) {
  Simulation sim = two_species_sim();
  Rng rng(2);
  const double target = 0.15;  // kg
  insert(sim, binary_spec(InsertSpec::Target::Mass, target), rng);
  const double m_large = 2500 * std::numbers::pi / 6 * std::pow(0.006, 3);
  const double m_small = 2500 * std::numbers::pi / 6 * std::pow(0.003, 3);
  EXPECT_NEAR(species_mass(sim, 0), 0.5 * target, 0.5 * m_large + 1e-12);
  EXPECT_NEAR(species_mass(sim, 1), 0.5 * target, 0.5 * m_small + 1e-12);
  expect_no_overlaps(sim);
}

TEST(Insertion, VolumeFractionTarget) {
  Simulation sim = two_species_sim();
  Rng rng(3);
  const double phi = 0.2;
  insert(sim, binary_spec(InsertSpec::Target::VolumeFraction, phi), rng);
  double v = 0;
  for (double r : sim.particles().radius) v += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double large_volume = std::numbers::pi / 6 * std::pow(0.006, 3);
  EXPECT_NEAR(v, phi * std::pow(0.06, 3), large_volume);
  expect_no_overlaps(sim);
}

TEST(Insertion, MassFractionsAcrossDensities) {
  // 30 % by mass of a dense species: its mass share must be 0.3 although its
  // particles are fewer.
  Simulation sim = two_species_sim();
  InsertSpec spec = binary_spec(InsertSpec::Target::Mass, 0.08);  // volume fraction about 0.12
  spec.components = {{2, SizeDistribution::single(0.004), 0.3}, {1, SizeDistribution::single(0.004), 0.7}};
  Rng rng(4);
  insert(sim, spec, rng);
  const double total = species_mass(sim, 1) + species_mass(sim, 2);
  EXPECT_NEAR(species_mass(sim, 2) / total, 0.3, 0.005);
}

TEST(Insertion, AvoidsWallsAndLayersStack) {
  Simulation sim = two_species_sim();
  Wall baffle;
  baffle.species = 0;
  baffle.primitives.push_back(make_rectangle({0.03, 0.03, 0.03}, {0, 0, 1}, {1, 0, 0}, 0.02, 0.02));
  sim.add_wall(baffle);
  Rng rng(5);
  InsertSpec a = binary_spec(InsertSpec::Target::Count, 300);
  insert(sim, a, rng);
  // A second layer into the same region must avoid the first.
  InsertSpec b = binary_spec(InsertSpec::Target::Count, 300);
  b.components = {{1, SizeDistribution::single(0.003), 1.0}};
  insert(sim, b, rng);
  EXPECT_EQ(sim.particles().size(), 600u);
  expect_no_overlaps(sim);
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    EXPECT_FALSE(touch(baffle.primitives[0], sim.particles().x[i], sim.particles().radius[i]))
        << "particle " << i << " overlaps the baffle";
}

TEST(Insertion, ImpossibleFillFailsWithAClearMessage) {
  Simulation sim = two_species_sim();
  InsertSpec spec = binary_spec(InsertSpec::Target::Count, 100000);
  spec.attempts_per_particle = 200;
  Rng rng(6);
  try {
    insert(sim, spec, rng);
    FAIL() << "expected a RunError";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("placed"), std::string::npos) << m;
    EXPECT_NE(m.find("of 100000"), std::string::npos) << m;
  }
}

TEST(Insertion, CylinderRegionKeepsParticlesInside) {
  Simulation sim = two_species_sim();
  InsertSpec spec = binary_spec(InsertSpec::Target::Count, 400);
  spec.region.kind = Region::Kind::Cylinder;
  spec.region.base = {0.1, 0.1, 0};
  spec.region.axis = {0, 0, 1};
  spec.region.radius = 0.04;
  spec.region.height = 0.05;
  Rng rng(7);
  insert(sim, spec, rng);
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    const Vec3 x = sim.particles().x[i];
    const double r = sim.particles().radius[i];
    EXPECT_LE(std::hypot(x.x - 0.1, x.y - 0.1), 0.04 - r + 1e-12);
    EXPECT_GE(x.z, r - 1e-12);
    EXPECT_LE(x.z, 0.05 - r + 1e-12);
  }
  expect_no_overlaps(sim);
}

TEST(Insertion, PouringByMassKeepsTheRemainder) {
  Simulation sim = two_species_sim();
  InsertSpec spec = binary_spec(InsertSpec::Target::Mass, 0);
  std::vector<double> due = {0.01, 0.01};
  Rng rng(8);
  double placed = 0;
  for (int batch = 0; batch < 5; ++batch) {
    auto plan = plan_by_mass(spec, sim.materials(), due, rng);
    placed += place_particles(sim, spec, plan, rng, true).mass;
    due[0] += 0.01;
    due[1] += 0.01;
  }
  // Five batches of 0.02 kg: what was placed plus what is still due is 0.1 kg.
  EXPECT_NEAR(placed + due[0] + due[1] - 0.02, 0.1, 1e-9);
}

// A pour: a small batch every step into a box, as the pour benchmark. The
// batches join the lists without rebuilds (Simulation::particles_appended),
// and the lists must still see every contact (each touching pair listed,
// each wall contact a candidate's: the contact counts equal those of the same
// state with its lists rebuilt), for one and two threads alike, bit for bit.
TEST(Insertion, PouredBatchesJoinTheListsAndEveryContactIsSeen) {
  auto pour = [](int threads) {
    Simulation sim = two_species_sim();
    sim.set_time_step(1e-5);
    sim.set_gravity({0, 0, -9.81});
    sim.set_threads(threads);
    Wall box;
    box.name = "box";
    box.species = 0;
    box.primitives = make_box({0, 0, 0}, {0.06, 0.06, 0.2}, {"+z"});
    sim.add_wall(box);
    InsertSpec spec = binary_spec(InsertSpec::Target::Mass, 0);
    spec.region.lo = {0.005, 0.005, 0.03};
    spec.region.hi = {0.055, 0.055, 0.05};
    spec.velocity = {0, 0, -1.0};
    std::vector<double> due = {0.0, 0.0};
    Rng rng(4);
    sim.compute_forces();
    for (int k = 0; k < 6000; ++k) {
      due[0] += 2e-5;
      due[1] += 2e-5;
      place_particles(sim, spec, plan_by_mass(spec, sim.materials(), due, rng), rng, false);
      sim.step();
    }
    return sim;
  };
  Simulation one = pour(1), two = pour(2);
  const Particles& p = one.particles();
  ASSERT_GT(p.size(), 300u);
  EXPECT_GT(one.neighbors().appends(), 100u) << "batches joined the lists";
  EXPECT_LT(one.neighbors().builds(), 3000u) << "fewer rebuilds than batches";
  ASSERT_GT(one.stats().particle_contacts, 50u) << "the poured spheres should touch";
  ASSERT_GT(one.stats().wall_contacts, 20u) << "and lie on the floor";
  ASSERT_EQ(p.size(), two.particles().size());
  EXPECT_EQ(std::memcmp(p.x.data(), two.particles().x.data(), p.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(p.v.data(), two.particles().v.data(), p.size() * sizeof(Vec3)), 0);
  // Every touching pair is in the list.
  std::set<std::pair<int, int>> listed;
  const NeighborList& nl = one.neighbors();
  for (std::size_t i = 0; i + 1 < nl.row_start().size(); ++i)
    for (std::int32_t k = nl.row_start()[i]; k < nl.row_start()[i + 1]; ++k) listed.emplace(int(i), nl.col()[k]);
  std::size_t touching = 0;
  for (const auto& [i, j] : brute_force_pairs(p, 0.0)) {
    EXPECT_TRUE(listed.count({i, j})) << "pair " << i << "," << j << " touches but is not listed";
    ++touching;
  }
  EXPECT_EQ(one.stats().particle_contacts, touching);
  // The same contacts with the lists rebuilt from the current state.
  const std::size_t walls_seen = one.stats().wall_contacts;
  one.particles_changed();
  one.compute_forces();
  EXPECT_EQ(one.stats().particle_contacts, touching);
  EXPECT_EQ(one.stats().wall_contacts, walls_seen);
}

// A pour batch's spheres are placed clear of everything, so the force a
// force computation gives them is their weight, which weigh_new_spheres
// sets without one (the pour then skips a second force computation per
// batch); the old spheres' forces are left as they were.
TEST(Insertion, NewSpheresWeighWhatAForceComputationGivesThem) {
  Simulation sim = two_species_sim();
  sim.set_time_step(1e-5);
  sim.set_gravity({0.3, 0, -9.81});
  Wall box;
  box.name = "box";
  box.primitives = make_box({0, 0, 0}, {0.06, 0.06, 0.2}, {"+z"});
  sim.add_wall(box);
  InsertSpec spec = binary_spec(InsertSpec::Target::Count, 150);
  spec.region.hi = {0.06, 0.06, 0.03};
  Rng rng(12);
  insert(sim, spec, rng);
  sim.compute_forces();
  for (int k = 0; k < 15000; ++k) sim.step();  // a layer on the floor, in contact
  ASSERT_GT(sim.stats().wall_contacts, 100u);
  ASSERT_GT(sim.stats().particle_contacts, 0u);
  const std::size_t before = sim.particles().size();
  const std::vector<Vec3> old_force(sim.particles().force.begin(), sim.particles().force.end());
  spec.region.lo = {0, 0, 0.1};
  spec.region.hi = {0.06, 0.06, 0.14};
  spec.amount = 40;
  place_particles(sim, spec, plan_particles(spec, sim.materials(), rng), rng, true);
  ASSERT_EQ(sim.particles().size(), before + 40);
  ASSERT_TRUE(sim.weigh_new_spheres(before));
  const std::vector<Vec3> weighed(sim.particles().force.begin(), sim.particles().force.end());
  for (std::size_t i = 0; i < before; ++i) EXPECT_EQ(weighed[i], old_force[i]) << i;
  sim.compute_forces();
  for (std::size_t i = before; i < sim.particles().size(); ++i) {
    EXPECT_EQ(weighed[i], sim.particles().force[i]) << i;
    EXPECT_EQ(sim.particles().torque[i], Vec3{}) << i;
  }
}

}  // namespace
}  // namespace demix
