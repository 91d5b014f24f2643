// The batched (SIMD) pair loop gives the same forces, torques and contact
// histories, to the last bit, as the one-contact path summed in the canonical
// sweep order (pair_forces.cpp), with every law side by side in one batch.
#include <gtest/gtest.h>

#include <cstring>

#include "core/rng.hpp"
#include "fill/insertion.hpp"
#include "sim/pair_kernel.hpp"
#include "sim/simulation.hpp"

namespace demix {
namespace {

// Three species whose own pairs use different laws, so that batches mix the
// Hertz and linear laws and all three rolling models across their lanes.
// With `twins`, b is a second species of a's material with a's pair inputs,
// so that the pairs a-a, a-b and b-b share one law (MaterialTable::law_id)
// and most groups broadcast it though their species differ.
Simulation mixed_packing(int threads, bool twins = false) {
  Simulation sim;
  MaterialTable& m = sim.materials();
  m.add_species({"a", 2500, 1e7, 0.25});
  m.add_species(twins ? Species{"b", 2500, 1e7, 0.25} : Species{"b", 1500, 5e6, 0.3});
  m.add_species({"c", 4000, 2e7, 0.2});
  PairInput epsd;
  epsd.rolling = RollingLaw::Epsd;
  epsd.rolling_friction = 0.1;
  m.set_pair(0, 0, epsd);
  PairInput constant;
  constant.rolling = RollingLaw::ConstantTorque;
  constant.rolling_friction = 0.05;
  constant.friction = 0.3;
  if (twins) {
    m.set_pair(0, 1, epsd);
    m.set_pair(1, 1, epsd);
  } else {
    m.set_pair(1, 1, constant);
  }
  PairInput linear;
  linear.law = NormalLaw::Linear;
  linear.collision_time = 2e-4;
  linear.restitution = 0.7;
  m.set_pair(2, 2, linear);
  m.finalize();
  sim.set_gravity({});
  sim.set_time_step(1e-5);
  sim.set_threads(threads);
  InsertSpec spec;
  spec.region.kind = Region::Kind::Box;
  spec.region.lo = {0, 0, 0};
  spec.region.hi = {0.042, 0.042, 0.042};
  spec.components = {{0, SizeDistribution::single(0.002), 0.4},
                     {1, SizeDistribution::single(0.003), 0.3},
                     {2, SizeDistribution::single(0.0025), 0.3}};
  spec.basis = FractionBasis::Number;
  spec.amount = 2500;
  Rng rng(5);
  insert(sim, spec, rng);
  // Grown by 25 % and set spinning and moving, so that most neighbours touch,
  // many slide, and histories build up over the steps below.
  Particles& p = sim.particles();
  Rng motion(9);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.radius[i] *= 1.25;
    p.v[i] = {motion.uniform(-0.2, 0.2), motion.uniform(-0.2, 0.2), motion.uniform(-0.2, 0.2)};
    p.omega[i] = {motion.uniform(-50, 50), motion.uniform(-50, 50), motion.uniform(-50, 50)};
  }
  sim.particles_changed();
  sim.compute_forces();
  for (int k = 0; k < 20; ++k) sim.step();
  return sim;
}

void expect_one_contact_bits(int threads, bool twins) {
  {
    Simulation sim = mixed_packing(threads, twins);
    sim.compute_forces();  // the list is built: the next call keeps the particle order
    const Particles& p = sim.particles();
    const NeighborList& list = sim.neighbors();
    std::vector<ContactHistory> hist(list.history_size());
    for (std::size_t k = 0; k < hist.size(); ++k) hist[k] = list.history(k);
    // The reference: every pair through pair_contact, in the sweep order.
    std::vector<Vec3> force(p.size()), torque(p.size());
    std::size_t contacts = 0, sliding_or_rolling = 0;
    const auto& rs = list.row_start();
    for (std::size_t i = p.size(); i-- > 0;)
      for (std::int32_t k = rs[i + 1]; k-- > rs[i];) {
        const auto j = static_cast<std::size_t>(list.col()[k]);
        std::uint8_t touching = 1;
        ContactResult r;
        double ratio;
        const ContactHistory before = hist[k];
        if (!pair_contact(p, sim.materials(), i, j, hist[k], touching, 0.0, r, ratio)) continue;
        ++contacts;
        if (!(hist[k].tangential == before.tangential) || !(hist[k].rolling == Vec3{})) ++sliding_or_rolling;
        force[i] += r.force;
        torque[i] += r.torque_i;
        force[j] -= r.force;
        torque[j] += r.torque_j;
      }
    sim.compute_forces();
    ASSERT_GT(contacts, 3000u) << "the packing should be dense";
    ASSERT_GT(sliding_or_rolling, 500u) << "sliding and rolling should be exercised";
    EXPECT_EQ(sim.stats().particle_contacts, contacts);
    EXPECT_EQ(std::memcmp(p.force.data(), force.data(), p.size() * sizeof(Vec3)), 0) << threads << " threads";
    EXPECT_EQ(std::memcmp(p.torque.data(), torque.data(), p.size() * sizeof(Vec3)), 0) << threads << " threads";
    for (std::size_t k = 0; k < hist.size(); ++k) {
      const ContactHistory h = list.history(k);
      ASSERT_EQ(std::memcmp(&h, &hist[k], sizeof(ContactHistory)), 0) << "pair " << k;
    }
  }
}

TEST(PairBatch, SameBitsAsTheOneContactPath) {
  for (int threads : {1, 2}) expect_one_contact_bits(threads, false);
}

TEST(PairBatch, SpeciesOfOneMaterialShareTheirLawAndKeepTheOneContactBits) {
  Simulation sim = mixed_packing(1, true);
  const MaterialTable& m = sim.materials();
  EXPECT_EQ(m.law_count(), 3) << "a-a = a-b = b-b, a-c = b-c, c-c";
  EXPECT_EQ(m.law_id(0, 1), m.law_id(0, 0));
  EXPECT_EQ(m.law_id(1, 1), m.law_id(0, 0));
  EXPECT_EQ(m.law_id(1, 2), m.law_id(0, 2));
  EXPECT_NE(m.law_id(2, 2), m.law_id(0, 0));
  EXPECT_NE(m.law_id(0, 2), m.law_id(0, 0));
  EXPECT_EQ(&m.pair(1, 0), &m.pair(0, 0)) << "one shared object";
  for (int threads : {1, 2}) expect_one_contact_bits(threads, true);
}

}  // namespace
}  // namespace demix
