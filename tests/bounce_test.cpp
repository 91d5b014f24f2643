// A ball dropped on a floor under gravity: apex heights of the centre after k
// bounces are h_k = r + e^(2k) (h0 - r), since each impact multiplies the
// impact speed by e and the ballistic flight converts v^2 / (2g) into height
// (elementary mechanics: v_k = e^k v_0 and h_k - r = v_k^2 / (2 g)). The
// linear spring-dashpot law restitutes exactly
// e in the absence of gravity (Schwager & Poeschel 2007; see
// restitution_test.cpp), so it is used here.
//
// Two small effects make the engine differ from h_k:
//  * Gravity acts during the contact. Solving m d'' = m g - k d - g_n d' with
//    d(0) = 0, d'(0) = v to first order in the static overlap d_s = m g / k
//    gives a rebound speed e v - 2 gamma (1 + e) d_s with gamma = -ln e / t_c,
//    omega_0^2 = (pi^2 + ln^2 e) / t_c^2, i.e. a restitution lower by
//      c(v) = 2 (1 + e) (-ln e) g t_c / ((pi^2 + ln^2 e) v).
//  * Time stepping: |de| < 2 dt / t_c (restitution_test.cpp explains the bound).
// The relative error in h_k - r is then at most 2 sum_j (c(v_j) + 2 dt / t_c) / e
// over the k impacts, 1e-4 to 4e-4 here; that is the tolerance. (A restitution
// wrong by 1e-3 moves h_3 - r by ~1e-2 relative.)
//
// In free flight velocity Verlet is exact for a constant force, so the test
// takes large steps while the ball is well clear of the floor, shrinks them as
// it approaches (each covers at most a quarter of the gap) and takes small
// ones in contact (each step uses the force at its own ends, so changing dt
// between steps is consistent). The apex is computed from the flight state,
// z + v_z^2 / (2 g), which is exact for a ballistic flight.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "test_support.hpp"

namespace demix {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Bounce, ApexHeightsFollowRestitutionSquared) {
  const double g = 9.81, r = 0.005, h0 = 0.055, tc = 2e-6;
  const double dt_small = tc / 100000, dt_big = 1e-4;
  for (double e : {0.5, 0.8, 0.95}) {
    const Species ball{"ball", 2500, 1e9, 0.25}, floor_species{"floor", 0, 1e12, 0.25};
    PairInput pi;
    pi.law = NormalLaw::Linear;
    pi.restitution = e;
    pi.friction = 0.3;
    pi.collision_time = tc;
    Simulation sim = testing::make_sim(ball, floor_species, pi, dt_big, {0, 0, -g});
    Wall floor;
    floor.species = 1;
    floor.primitives.push_back(make_plane({0, 0, 0}, {0, 0, 1}));
    sim.add_wall(floor);
    sim.add_particle(0, r, {0, 0, h0});
    sim.compute_forces();

    const double le = std::log(e);
    auto c = [&](double v) { return 2 * (1 + e) * (-le) * g * tc / ((kPi * kPi + le * le) * v); };
    double bound = 0;          // accumulated relative tolerance on h_k - r
    double v_impact = std::sqrt(2 * g * (h0 - r));
    bool in_contact = false;
    int k = 0;
    for (long n = 0; n < 2000000 && k < 3; ++n) {
      const auto& p = sim.particles();
      const double gap = p.x[0].z - r;
      const double vz = p.v[0].z;
      const double dt = gap <= 0 ? dt_small : 0.25 * gap / (std::fabs(vz) + std::sqrt(g * gap));
      sim.set_time_step(std::clamp(dt, dt_small, dt_big));
      sim.step();
      const bool touching = sim.particles().x[0].z < r;
      if (touching) in_contact = true;
      if (in_contact && !touching) {
        // Contact over: the ball is in ballistic flight.
        in_contact = false;
        ++k;
        bound += 2 * (c(v_impact) + 2 * dt_small / tc) / e;
        const double z = sim.particles().x[0].z, w = sim.particles().v[0].z;
        ASSERT_GT(w, 0);
        const double apex = z + w * w / (2 * g);
        const double expect = r + std::pow(e, 2 * k) * (h0 - r);
        EXPECT_NEAR((apex - r) / (expect - r), 1.0, bound) << "e = " << e << ", bounce " << k;
        v_impact = std::sqrt(2 * g * (apex - r));
      }
    }
    EXPECT_EQ(k, 3) << e;
    EXPECT_LT(bound, 5e-4) << "tolerance too loose for this test to mean anything";
  }
}

}  // namespace
}  // namespace demix
