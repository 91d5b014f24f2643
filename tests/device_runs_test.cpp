// The built-in devices hold particles: a bed inserted into each device's fill
// region and left to settle loses no particle through a gap. And a drum made of
// triangles moves a small bed as the analytic cylinder drum does.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "devices/devices.hpp"
#include "fill/insertion.hpp"
#include "sim/simulation.hpp"

namespace demix {
namespace {

// Glass spheres (species 0) and steel walls (species 1).
Simulation glass_and_steel(double friction, double dt) {
  Simulation sim;
  sim.materials().add_species({"glass", 2500, 1e7, 0.25});
  sim.materials().add_species({"steel", 0, 1e7, 0.3});
  PairInput pi;
  pi.restitution = 0.3;
  pi.friction = friction;
  sim.materials().set_default(pi);
  sim.materials().finalize();
  sim.set_time_step(dt);
  return sim;
}

Simulation sim_for(const devices::Device& d, double dt) {
  Simulation sim = glass_and_steel(0.5, dt);
  for (const auto& dw : d.walls) {
    Wall w;
    w.name = dw.name;
    w.species = 1;
    w.mesh = std::make_shared<const MeshSurface>(dw.mesh);
    sim.add_wall(w);
  }
  // Any particle that slips through a gap falls out of this box and is counted.
  Vec3 lo{1e9, 1e9, 1e9}, hi = -lo;
  for (const Wall& w : sim.walls())
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], w.mesh->lo()[k]);
      hi[k] = std::max(hi[k], w.mesh->hi()[k]);
    }
  sim.set_domain(Box{lo - Vec3{0.01, 0.01, 0.01}, hi + Vec3{0.01, 0.01, 0.5}});
  return sim;
}

std::size_t settle_and_count_lost(const devices::Device& d, double diameter, int count) {
  Simulation sim = sim_for(d, 2e-5);
  InsertSpec spec;
  spec.name = d.name;
  spec.region = d.fill.to_region();
  spec.components = {{0, SizeDistribution::single(diameter), 1.0}};
  spec.amount = count;
  Rng rng(5);
  insert(sim, spec, rng);
  sim.compute_forces();
  for (int k = 0; k < 10000; ++k) sim.step();  // 0.2 s: the bed falls and settles
  EXPECT_GT(sim.stats().wall_contacts, 0u) << d.name << ": the bed should rest on the walls";
  return sim.lost_particles();
}

TEST(DeviceRuns, EveryDeviceHoldsASettlingBed) {
  EXPECT_EQ(settle_and_count_lost(devices::build(devices::VibratedCylinder{}), 0.006, 600), 0u);
  EXPECT_EQ(settle_and_count_lost(devices::build(devices::WedgeHopper{}), 0.004, 600), 0u);
  EXPECT_EQ(settle_and_count_lost(devices::build(devices::Silo{}), 0.008, 600), 0u);
  EXPECT_EQ(settle_and_count_lost(devices::build(devices::HopperChuteBin{}), 0.012, 300), 0u);
  devices::Drum drum;
  drum.lifters = 3;
  EXPECT_EQ(settle_and_count_lost(devices::build(drum), 0.004, 400), 0u);
}

TEST(DeviceRuns, RemovingTheGateEmptiesTheHopper) {
  // The check above can fail: the same bed without the gate falls out.
  const devices::Device d = devices::build(devices::WedgeHopper{});
  Simulation sim = sim_for(d, 2e-5);
  sim.walls()[sim.find_wall("gate")].active = false;
  InsertSpec spec;
  spec.region = d.fill.to_region();
  spec.components = {{0, SizeDistribution::single(0.004), 1.0}};
  spec.amount = 300;
  Rng rng(6);
  insert(sim, spec, rng);
  sim.compute_forces();
  for (int k = 0; k < 25000; ++k) sim.step();
  EXPECT_GT(sim.lost_particles(), 250u);
}

// A small bed in a drum rotating at 30 rpm: the meshed drum (96 facets) and the
// analytic one (cylinder plus two end disks) lift the bed to the same angle.
// The bed's centre of mass is averaged over 0.5-1 s, once the motion is steady;
// individual trajectories diverge (granular flow is chaotic), the bed's
// position must not. (Seen: -0.438 rad analytic, -0.454 rad meshed.)
TEST(DeviceRuns, MeshedDrumMovesTheBedAsTheAnalyticDrum) {
  const devices::Drum drum;  // radius 50 mm, length 50 mm, axis y
  const double omega = 30 * 2 * std::numbers::pi / 60;
  auto run = [&](bool meshed) {
    Simulation sim = glass_and_steel(0.6, 2e-5);
    Motion spin;
    spin.type = MotionType::Rotation;
    spin.axis = {0, 1, 0};
    spin.omega = omega;
    if (meshed) {
      for (const auto& dw : devices::walls(drum)) {
        Wall w;
        w.name = dw.name;
        w.species = 1;
        w.mesh = std::make_shared<const MeshSurface>(dw.mesh);
        w.motion = spin;
        sim.add_wall(w);
      }
    } else {
      Wall w;
      w.species = 1;
      w.primitives.push_back(make_cylinder({0, -drum.length / 2, 0}, {0, 1, 0}, drum.radius, 0, drum.length, true));
      w.primitives.push_back(make_disk({0, -drum.length / 2, 0}, {0, 1, 0}, drum.radius));
      w.primitives.push_back(make_disk({0, drum.length / 2, 0}, {0, -1, 0}, drum.radius));
      w.motion = spin;
      sim.add_wall(w);
    }
    InsertSpec spec;
    spec.region.kind = Region::Kind::Box;
    spec.region.lo = {-0.025, -0.022, -0.045};
    spec.region.hi = {0.025, 0.022, -0.01};
    spec.components = {{0, SizeDistribution::single(0.004), 1.0}};
    spec.amount = 300;
    Rng rng(7);
    insert(sim, spec, rng);
    sim.compute_forces();
    Vec3 com;
    int samples = 0;
    for (int k = 0; k < 50000; ++k) {
      sim.step();
      if (k >= 25000 && k % 250 == 0) {  // average over the second half second
        Vec3 c;
        for (const Vec3& x : sim.particles().x) c += x;
        com += c / double(sim.particles().size());
        ++samples;
      }
    }
    return com / samples;
  };
  const Vec3 a = run(false), m = run(true);
  // The bed is lifted up the rising side: its centre sits off the bottom.
  EXPECT_GT(std::fabs(a.x), 0.005);
  const double angle_a = std::atan2(a.x, -a.z), angle_m = std::atan2(m.x, -m.z);
  RecordProperty("bed_angle_analytic", std::to_string(angle_a));
  RecordProperty("bed_angle_mesh", std::to_string(angle_m));
  EXPECT_NEAR(angle_m, angle_a, 0.05) << "bed angle (rad): analytic " << angle_a << ", mesh " << angle_m;
  EXPECT_NEAR(std::hypot(m.x, m.z), std::hypot(a.x, a.z), 0.002);
}

}  // namespace
}  // namespace demix
