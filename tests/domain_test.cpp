// The domain's box: a particle is removed at the step its centre leaves the
// box. The drift notes whether a free sphere is outside (it checks each one it
// moves) and the domain looks for it only then; this must find every leaver
// at its step, on one thread and on several (the drift in shares), with a
// rigid body's spheres among the free ones, and a NaN position is outside.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "shape/clump.hpp"
#include "test_support.hpp"

namespace demix {
namespace {

const Species kGlass{"glass", 2500, 1e7, 0.25};

struct Leaver {
  std::int64_t id;
  int step;  // the step at which its centre is outside
};

// A lattice of 18 x 18 x 18 resting spheres (5,832: more than one thread's
// share of the drift) in the box [0, 0.18]^3, far apart, no gravity; a few
// move towards each face so that their centres cross it half a step's travel
// past the end of step `step`.
void expect_leavers_removed_at_their_steps(int threads, bool with_clump) {
  const double dt = 1e-4, h = 0.01, speed = 0.5;
  Simulation sim = testing::make_sim(kGlass, PairInput{}, dt);
  sim.set_threads(threads);
  sim.set_domain(Box{{0, 0, 0}, {18 * h, 18 * h, 18 * h}});
  std::vector<Leaver> leavers;
  auto lattice = [&](int i, int j, int k) { return Vec3{(i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h}; };
  // Towards +x, -x, +y, -y, +z, -z, from cells at the faces.
  const int at[6][3] = {{17, 3, 4}, {0, 9, 9}, {5, 17, 2}, {12, 0, 16}, {8, 8, 17}, {16, 16, 0}};
  const Vec3 dir[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int when[6] = {3, 7, 12, 20, 31, 45};
  std::map<std::size_t, int> leaving;
  for (int f = 0; f < 6; ++f) leaving[(std::size_t(at[f][2]) * 18 + at[f][1]) * 18 + at[f][0]] = f;
  for (int k = 0; k < 18; ++k)
    for (int j = 0; j < 18; ++j)
      for (int i = 0; i < 18; ++i) {
        const std::size_t n = (std::size_t(k) * 18 + j) * 18 + i;
        Vec3 x = lattice(i, j, k), v{};
        if (const auto it = leaving.find(n); it != leaving.end()) {
          const int f = it->second;
          // 0.5 h to the face; start back so that the face is crossed at
          // (when - 0.5) steps' travel.
          const double travel = (when[f] - 0.5) * speed * dt;
          x = x + dir[f] * (0.5 * h - travel);
          v = dir[f] * speed;
        }
        const std::size_t slot = sim.add_particle(0, 0.001, x, v);
        if (const auto it = leaving.find(n); it != leaving.end())
          leavers.push_back({sim.particles().id[slot], when[it->second]});
      }
  if (with_clump) {
    // A resting three-sphere clump in the middle: its spheres are not free
    // and sit in the drift's runs with free ones.
    const std::vector<SphereElement> spheres = {{{-0.0015, 0, 0}, 0.001}, {{0, 0, 0}, 0.001}, {{0.0015, 0, 0}, 0.001}};
    sim.add_clump(0, make_clump(spheres), 0, 1.0, {0.09, 0.09, 0.095}, Quaternion{});
  }
  sim.compute_forces();
  const std::size_t n0 = sim.particles().size();
  for (int s = 1; s <= 50; ++s) {
    sim.step();
    std::size_t expected = 0;
    for (std::size_t f = 0; f < leavers.size(); ++f) {
      expected += leavers[f].step <= s;
      if (leavers[f].step == s) {
        ASSERT_EQ(sim.last_removed().size(), 1u) << "step " << s << ", threads " << threads;
        EXPECT_EQ(sim.last_removed()[0].id, leavers[f].id) << "step " << s;
      }
    }
    ASSERT_EQ(sim.lost_particles(), expected) << "after step " << s << ", threads " << threads;
    EXPECT_EQ(sim.particles().size(), n0 - expected);
  }
  // A NaN position is outside the box too (Box::contains is false for it).
  Particles& p = const_cast<Particles&>(sim.particles());
  p.v[100] = Vec3{std::numeric_limits<double>::quiet_NaN(), 0, 0};
  sim.step();
  EXPECT_EQ(sim.lost_particles(), leavers.size() + 1);
}

TEST(Domain, ASphereLeavesAtTheStepItsCentreCrossesTheBox) {
  for (int threads : {1, 2})
    for (bool clump : {false, true}) expect_leavers_removed_at_their_steps(threads, clump);
}

}  // namespace
}  // namespace demix
