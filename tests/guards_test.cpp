// Each guard fires on a case crafted to trigger it, and names what went wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "run/guards.hpp"
#include "test_support.hpp"

namespace demix {
namespace {

Simulation two_spheres() {
  PairInput pi;
  pi.restitution = 0.5;
  Simulation sim = testing::make_sim({"glass", 2500, 1e7, 0.25}, pi, 1e-6, {0, 0, -9.81});
  sim.add_particle(0, 0.001, {0, 0, 0.01});
  sim.add_particle(0, 0.001, {0.01, 0, 0.01});
  sim.compute_forces();
  return sim;
}

std::string fire(Guards& g, Simulation& sim, bool energy_input = false, std::size_t lost_before = 0) {
  try {
    g.after_step(sim, "test", lost_before, energy_input);
  } catch (const RunError& e) {
    return e.what();
  }
  return "";
}

TEST(Guards, NonFiniteStateNamesTheParticle) {
  Simulation sim = two_spheres();
  Guards g(GuardConfig{});
  while ((sim.step_count() & 15) != 15) sim.step();
  sim.particles().v[1].y = std::numeric_limits<double>::quiet_NaN();
  sim.step();
  const std::string m = fire(g, sim);
  EXPECT_NE(m.find("particle 2 has a non-finite"), std::string::npos) << m;
  EXPECT_NE(m.find("time step"), std::string::npos) << m;
}

TEST(Guards, DeepOverlapNamesThePair) {
  PairInput pi;
  Simulation sim = testing::make_sim({"glass", 2500, 1e7, 0.25}, pi, 1e-6);
  sim.add_particle(0, 0.001, {0, 0, 0});
  sim.add_particle(0, 0.001, {0.0012, 0, 0});  // overlap 0.8 mm = 80 % of the radius
  sim.compute_forces();
  Guards g(GuardConfig{});
  const std::string m = fire(g, sim);
  EXPECT_NE(m.find("particles 1 and 2 overlap by 80.0%"), std::string::npos) << m;
  // Below the threshold nothing fires.
  Simulation ok = testing::make_sim({"glass", 2500, 1e7, 0.25}, pi, 1e-6);
  ok.add_particle(0, 0.001, {0, 0, 0});
  ok.add_particle(0, 0.001, {0.0019, 0, 0});  // 10 %
  ok.compute_forces();
  EXPECT_EQ(fire(g, ok), "");
}

TEST(Guards, LeavingTheDomainStopsWhenAskedTo) {
  PairInput pi;
  Simulation sim = testing::make_sim({"glass", 2500, 1e7, 0.25}, pi, 1e-3);
  sim.set_domain(Box{{-1, -1, -1}, {1, 1, 1}});
  sim.add_particle(0, 0.001, {0.9995, 0, 0}, {1, 0, 0});
  sim.compute_forces();
  const std::size_t before = sim.lost_particles();
  sim.step();
  ASSERT_EQ(sim.lost_particles(), 1u);
  GuardConfig stop;
  stop.stop_on_lost = true;
  Guards g(stop);
  const std::string m = fire(g, sim, false, before);
  EXPECT_NE(m.find("particle 1 left the domain"), std::string::npos) << m;
  Guards lenient(GuardConfig{});  // default: remove and count
  EXPECT_EQ(fire(lenient, sim, false, before), "");
}

TEST(Guards, EnergyGrowthWithoutInputFires) {
  Simulation sim = two_spheres();
  Guards g(GuardConfig{});
  auto step_to_check = [&] {
    do sim.step();
    while (sim.step_count() % 100 != 0);
  };
  step_to_check();
  EXPECT_EQ(fire(g, sim), "");  // starts the watch
  step_to_check();
  EXPECT_EQ(fire(g, sim), "");  // free fall: E = KE + PE constant
  // A blow-up: the spheres suddenly move at 10 m/s.
  sim.particles().v[0] = {10, 0, 0};
  step_to_check();
  const std::string m = fire(g, sim);
  EXPECT_NE(m.find("mechanical energy grew"), std::string::npos) << m;
  // With an energy input (a pour, a moving wall) the check stands aside.
  Guards fed(GuardConfig{});
  EXPECT_EQ(fire(fed, sim, true), "");
}

}  // namespace
}  // namespace demix
