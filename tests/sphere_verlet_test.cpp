// The spheres' integrator keeps dt/2 over mass and inertia per particle
// between steps; after spheres are appended (a pour's batch) it adds only
// theirs. A kept integrator must then move every particle exactly as a new one
// does, whether all particles are free, some belong to rigid bodies (whose
// runs the kicks skip), or an appended particle is a body's.
#include "sim/sphere_verlet.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace demix {
namespace {

Particles random_bed(int n, std::mt19937_64& rng, bool with_body_particles) {
  std::uniform_real_distribution<double> u(0, 1);
  Particles p;
  for (int i = 0; i < n; ++i) {
    p.add(i + 1, 0, 0.001 + 0.001 * u(rng), 1000 + 2000 * u(rng), {u(rng), u(rng), u(rng)},
          {u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5});
    p.force[i] = {u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
    p.torque[i] = {1e-6 * (u(rng) - 0.5), 1e-6 * u(rng), -1e-6 * u(rng)};
    if (with_body_particles && i >= 100 && i < 260) p.body[i] = 0;  // a run of a body's particles
  }
  return p;
}

void append(Particles& p, int count, std::mt19937_64& rng, bool body) {
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < count; ++k) {
    const std::size_t i = p.add(100000 + static_cast<std::int64_t>(p.size()), 0, 0.0015, 500 + 3000 * u(rng),
                                {u(rng), u(rng), u(rng)}, {u(rng), 0, -u(rng)});
    p.force[i] = {u(rng), u(rng), u(rng)};
    if (body && k == 0) p.body[i] = 0;
  }
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

TEST(SphereVerlet, AppendedSpheresMoveAsWithAFreshIntegrator) {
  const double dt = 1e-5;
  const NeighborList nlist;  // never built: no rebuild rule to apply
  for (bool bodies : {false, true})
    for (bool body_appended : {false, true})
      for (int appended : {1, 7, 300}) {
        std::mt19937_64 rng(17);
        Particles kept_p = random_bed(1000, rng, bodies);
        SphereVerlet kept;
        kept.first_half(kept_p, nlist, dt, 1, 0);  // its quotients now kept
        append(kept_p, appended, rng, body_appended);
        Particles fresh_p = kept_p;
        kept.particles_appended();
        kept.first_half(kept_p, nlist, dt, 1, 1);
        kept.second_half(kept_p, 0, kept_p.size());
        SphereVerlet fresh;
        fresh.first_half(fresh_p, nlist, dt, 1, 1);
        fresh.second_half(fresh_p, 0, fresh_p.size());
        const std::string what = std::string(bodies ? "with" : "without") + " body particles, " +
                                 std::to_string(appended) + " appended" + (body_appended ? ", one a body's" : "");
        EXPECT_TRUE(same_bits(kept_p.x, fresh_p.x)) << what;
        EXPECT_TRUE(same_bits(kept_p.v, fresh_p.v)) << what;
        EXPECT_TRUE(same_bits(kept_p.omega, fresh_p.omega)) << what;
      }
}

}  // namespace
}  // namespace demix
