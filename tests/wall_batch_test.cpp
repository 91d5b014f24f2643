// The batched (SIMD) wall loop gives the same forces, torques and contact
// histories, to the last bit, as the one-contact path (wall_geometry and
// evaluate_contact) applied wall by wall and primitive by primitive, with
// every law side by side in one batch, a conveyor and a rotating wall.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/rng.hpp"
#include "sim/simulation.hpp"
#include "contact/contact_law.hpp"
#include "sim/wall_batch.hpp"
#include "sim/wall_contact.hpp"

namespace demix {
namespace {

// Spheres of three species spaced so that no two touch, each pressed into a
// conveyor floor and some into a rotating ring, with random velocities and
// spins so that springs load, slide and roll.
Simulation spheres_on_walls(int threads) {
  Simulation sim;
  MaterialTable& m = sim.materials();
  m.add_species({"a", 2500, 1e7, 0.25});
  m.add_species({"b", 1500, 5e6, 0.3});
  m.add_species({"c", 4000, 2e7, 0.2});
  m.add_species({"steel", 7800, 2e8, 0.3});
  PairInput epsd;
  epsd.rolling = RollingLaw::Epsd;
  epsd.rolling_friction = 0.1;
  m.set_pair(0, 3, epsd);
  PairInput constant;
  constant.rolling = RollingLaw::ConstantTorque;
  constant.rolling_friction = 0.05;
  constant.friction = 0.3;
  m.set_pair(1, 3, constant);
  PairInput linear;
  linear.law = NormalLaw::Linear;
  linear.collision_time = 2e-4;
  linear.restitution = 0.7;
  m.set_pair(2, 3, linear);
  m.finalize();
  sim.set_gravity({});
  sim.set_time_step(1e-5);
  sim.set_threads(threads);

  const double ring = 0.05;
  Wall floor;
  floor.name = "belt";
  floor.species = 3;
  floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
  floor.motion.type = MotionType::Conveyor;
  floor.motion.velocity = {0.3, -0.1, 0};  // the belt's surface velocity
  sim.add_wall(floor);
  Wall drum;
  drum.name = "ring";
  drum.species = 3;
  drum.primitives.push_back(make_cylinder({0, 0, 0}, {0, 0, 1}, ring, -0.1, 0.1, true));
  drum.motion.type = MotionType::Rotation;
  drum.motion.pivot = {0, 0, 0};
  drum.motion.omega = 3;
  sim.add_wall(drum);

  Rng rng(5);
  const double r = 0.002, spacing = 3 * r;
  auto place = [&](double x, double y) {
    const int species = static_cast<int>(rng.uniform() * 3);
    const Vec3 at{x, y, r * (1 - 0.05 * rng.uniform())};  // pressed into the floor by up to 5 % of r
    const Vec3 v{rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.05, 0.05)};
    const std::size_t i = sim.add_particle(species, r, at, v);
    sim.particles().omega[i] = {rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)};
  };
  for (double x = -ring; x <= ring; x += spacing)  // on the floor only
    for (double y = -ring; y <= ring; y += spacing)
      if (std::hypot(x, y) + r < ring - spacing) place(x, y);
  const int around = static_cast<int>(2 * M_PI * ring / spacing);
  for (int k = 0; k < around; ++k) {  // and pressed into the ring by up to 5 % of r
    const double angle = 2 * M_PI * k / around, rho = ring - r * (1 - 0.05 * rng.uniform());
    place(rho * std::cos(angle), rho * std::sin(angle));
  }
  sim.compute_forces();
  for (int k = 0; k < 5; ++k) sim.step();  // springs loaded, before the spheres leave the floor
  return sim;
}

TEST(WallBatch, SameBitsAsTheOneContactPath) {
  for (int threads : {1, 2}) {
    Simulation sim = spheres_on_walls(threads);
    const Particles& p = sim.particles();
    // The reference: every particle against every primitive, in wall order.
    std::vector<Vec3> force(p.size()), torque(p.size());
    std::vector<std::vector<ContactHistory>> hist;
    std::size_t contacts = 0, sliding = 0;
    for (std::size_t w = 0; w < sim.walls().size(); ++w) {
      const Wall& wall = sim.walls()[w];
      const WallPoseView view(wall);
      hist.push_back(sim.wall_history(w, 0));
      for (std::size_t i = 0; i < p.size(); ++i) {
        const auto hit = touch(wall.primitives[0], view.local(p.x[i]), p.radius[i]);
        if (!hit) continue;
        Vec3 cp;
        const ContactGeometry g = wall_geometry(view, p, i, hit->normal, hit->point, hit->overlap, cp);
        const ContactHistory before = hist.back()[i];
        const ContactResult r =
            evaluate_contact(sim.materials().pair(p.species[i], wall.species), g, hist.back()[i], 0.0);
        ++contacts;
        sliding += !(hist.back()[i].tangential == before.tangential);
        force[i] += r.force;
        torque[i] += r.torque_i;
      }
    }
    sim.compute_forces();
    ASSERT_EQ(sim.stats().particle_contacts, 0u) << "the spheres should not touch each other";
    ASSERT_GT(contacts, 200u);
    ASSERT_GT(sim.stats().wall_contacts, p.size()) << "some spheres should touch both walls";
    ASSERT_GT(sliding, 20u) << "the Coulomb limit should be reached";
    EXPECT_EQ(sim.stats().wall_contacts, contacts);
    EXPECT_EQ(std::memcmp(p.force.data(), force.data(), p.size() * sizeof(Vec3)), 0) << threads << " threads";
    EXPECT_EQ(std::memcmp(p.torque.data(), torque.data(), p.size() * sizeof(Vec3)), 0) << threads << " threads";
    for (std::size_t w = 0; w < hist.size(); ++w)
      EXPECT_EQ(std::memcmp(sim.wall_history(w, 0).data(), hist[w].data(), p.size() * sizeof(ContactHistory)), 0)
          << "wall " << w;
  }
}


// A mesh wall's contacts each carry their own history (one of the particle's
// slots, stage_own): two or three contacts per particle, each with a loaded
// spring, give the bits of evaluate_contact one by one, and |F_n| for the
// triangle loads.
TEST(WallBatch, ContactsWithTheirOwnHistoriesGiveTheOneContactBits) {
  MaterialTable m;
  m.add_species({"a", 2500, 1e7, 0.25});
  m.add_species({"b", 1500, 5e6, 0.3});
  m.add_species({"steel", 7800, 2e8, 0.3});
  PairInput epsd;
  epsd.rolling = RollingLaw::Epsd;
  epsd.rolling_friction = 0.1;
  m.set_pair(0, 2, epsd);
  m.finalize();
  Particles p;
  Rng rng(9);
  for (int k = 0; k < 40; ++k) {
    const std::size_t i = p.add(k, k % 2, 0.002 + 0.001 * rng.uniform(), 2500, {0.01 * k, 0, 0},
                                {rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)});
    p.omega[i] = {rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-40, 40)};
  }
  struct Staged {
    std::int32_t i;
    Vec3 normal, cp, wall_velocity;
    double overlap;
  };
  std::vector<Staged> staged;
  std::vector<ContactHistory> mine, reference;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int c = 0; c < 2 + static_cast<int>(i % 2); ++c) {
      const Vec3 n = normalized(Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.2, 1)});
      staged.push_back({static_cast<std::int32_t>(i), n, p.x[i] - n * p.radius[i],
                        {rng.uniform(-0.1, 0.1), 0, rng.uniform(-0.1, 0.1)}, 0.05 * p.radius[i] * rng.uniform()});
      ContactHistory h;
      h.tangential = Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)} * 1e-5;
      h.rolling = Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)} * 1e-3;
      mine.push_back(h);
    }
  reference = mine;
  const Vec3 wall_omega{0, 0.5, 0};
  const double dt = 1e-5;
  WallBatch batch(p, m, 2, wall_omega, nullptr, dt);
  std::size_t checked = 0;
  auto check = [&](std::size_t first) {
    batch.evaluate();
    for (std::size_t b = 0; b < batch.size(); ++b) {
      const Staged& s = staged[first + b];
      WallBodies<double> bodies;
      bodies.normal = s.normal;
      bodies.wall_velocity = s.wall_velocity;
      bodies.wall_omega = wall_omega;
      bodies.overlap = s.overlap;
      bodies.radius = p.radius[s.i];
      bodies.mass = p.mass[s.i];
      bodies.inertia = p.inertia[s.i];
      bodies.v = p.v[s.i];
      bodies.omega = p.omega[s.i];
      const ContactResult r =
          evaluate_contact(m.pair(p.species[s.i], 2), wall_body_geometry(bodies), reference[first + b], dt);
      EXPECT_EQ(batch.force(b), r.force) << first + b;
      EXPECT_EQ(batch.torque_i(b), r.torque_i) << first + b;
      EXPECT_EQ(batch.torque_j(b), r.torque_j) << first + b;
      EXPECT_EQ(batch.normal_force(b), std::fabs(r.normal_force)) << first + b;
      EXPECT_EQ(std::memcmp(&mine[first + b], &reference[first + b], sizeof(ContactHistory)), 0) << first + b;
      ++checked;
    }
    batch.clear();
  };
  std::size_t first = 0;
  for (std::size_t k = 0; k < staged.size(); ++k) {
    const Staged& s = staged[k];
    batch.stage_own(s.i, &mine[k], s.normal, s.cp, s.wall_velocity, s.overlap);
    if (batch.full()) {
      check(first);
      first = k + 1;
    }
  }
  check(first);
  EXPECT_EQ(checked, staged.size());
  ASSERT_GT(staged.size(), WallBatch::kCapacity) << "more than one batch, the last one partly filled";
}

}  // namespace
}  // namespace demix
