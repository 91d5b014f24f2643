// Superquadric pairs on the SIMD lanes (superquadric_contacts,
// shape/growth_lanes.hpp) against the scalar solver from the same warm
// start: the same contact to the solver's tolerances over random poses and
// shapes one step after they touched, most of them solved on the lanes, the
// others (the lanes gave up) the scalar's to the bit; a pair's result does
// not depend on its batch; the sphere limit is the sphere contact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/lanes.hpp"
#include "core/rng.hpp"
#include "shape/superquadric_contact.hpp"

namespace demix {
namespace {

Vec3 random_unit(Rng& rng) { return normalized(Vec3{rng.normal(), rng.normal(), rng.normal()}); }

// Pairs that touched at the last step (their warm starts kept) and have moved
// by one step since: random half-axes, a random pose, an overlap of up to 8 %
// of the touching distance (by default; a negative overlap is a gap).
struct WarmPairs {
  std::vector<Superquadric> shapes;
  std::vector<PlacedSuperquadric> a, b;
  std::vector<PairWarmStart> warm;
};

WarmPairs warm_pairs(double n, int count, std::uint64_t seed, double least_overlap = 0, double most_overlap = 0.08) {
  Rng rng(seed);
  WarmPairs w;
  w.shapes.reserve(2 * static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    w.shapes.push_back(make_superquadric({rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5)}, n));
    w.shapes.push_back(make_superquadric({rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5)}, n));
  }
  for (int k = 0; k < count; ++k) {
    const PlacedSuperquadric a = place(w.shapes[2 * k], {0, 0, 0}, random_orientation(rng));
    PlacedSuperquadric b = place(w.shapes[2 * k + 1], random_unit(rng) * 2, random_orientation(rng));
    // Moved in close enough to overlap, the growth distance is exact and scales with distance.
    const Vec3 u = normalized(b.centre);
    PlacedSuperquadric close = b;
    close.centre = u * 0.1;
    const double sigma = superquadric_contact(a, close, nullptr).growth / 0.1;
    b.centre = u * ((1 - rng.uniform(least_overlap, most_overlap)) / sigma);
    PairWarmStart warm;
    superquadric_contact(a, b, &warm);
    // One step later: b moved and turned a little.
    b.centre += random_unit(rng) * rng.uniform(0.0, 2e-3);
    b.rotation = to_matrix(from_axis_angle(random_unit(rng), 2e-3)) * b.rotation;
    w.a.push_back(a);
    w.b.push_back(b);
    w.warm.push_back(warm);
  }
  return w;
}

std::vector<PairContact> on_lanes(const WarmPairs& w, std::vector<PairWarmStart>& warm) {
  std::vector<PairWarmStart*> wp;
  for (PairWarmStart& x : warm) wp.push_back(&x);
  std::vector<PairContact> out(w.a.size());
  superquadric_contacts(w.a.data(), w.b.data(), wp.data(), w.a.size(), out.data());
  return out;
}

bool same_bits(const PairContact& x, const PairContact& y) {
  return x.touching == y.touching && std::memcmp(&x.normal, &y.normal, sizeof(Vec3)) == 0 &&
         std::memcmp(&x.point, &y.point, sizeof(Vec3)) == 0 &&
         std::memcmp(&x.overlap, &y.overlap, sizeof(double)) == 0 &&
         std::memcmp(&x.growth, &y.growth, sizeof(double)) == 0;
}

TEST(SuperquadricLanes, LanesGiveTheScalarSolversContact) {
  for (const double n : {2.0, 4.55, 10.05}) {
    const int count = 1000;
    const WarmPairs w = warm_pairs(n, count, 21);
    std::vector<PairWarmStart> lane_warm = w.warm, scalar_warm = w.warm;
    const std::vector<PairContact> lanes = on_lanes(w, lane_warm);
    int solved = 0, touching = 0;
    for (int k = 0; k < count; ++k) {
      const PairContact s = superquadric_contact(w.a[k], w.b[k], &scalar_warm[k]);
      const PairContact& l = lanes[k];
      const double size = std::max(w.a[k].bounding_radius(), w.b[k].bounding_radius());
      ASSERT_EQ(l.touching, s.touching) << n << " " << k;
      if (!l.counts.on_lanes) {
        // Given up on the lanes: the scalar solver's own result.
        EXPECT_TRUE(same_bits(l, s)) << n << " " << k;
        continue;
      }
      ++solved;
      touching += l.touching;
      EXPECT_TRUE(l.counts.converged);
      // Both met the convergence test: sigma to ~1e-13, the normal to the
      // angle tolerance (its conditioning along a flat face allows 1e-9).
      EXPECT_NEAR(l.growth, s.growth, 1e-12) << n << " " << k;
      EXPECT_LT(norm(l.normal - s.normal), 1e-9) << n << " " << k;
      EXPECT_NEAR(l.overlap, s.overlap, 1e-11 * size) << n << " " << k;
      // The point along a flat face is fixed only by round-off (the warm and
      // cold scalar solutions differ as much: superquadric_contact_test).
      EXPECT_LT(norm(l.point - s.point), 1e-6 * size) << n << " " << k;
      EXPECT_NEAR(l.gauge_slope, s.gauge_slope, 1e-9 * s.gauge_slope) << n << " " << k;
      EXPECT_LE(l.counts.iterations, 8);
    }
    // Measured (seed 21): 996, 994 and 994 of the 1,000 pairs solved on the
    // lanes for n = 2, 4.55 and 10.05; those that leave came apart or stalled.
    EXPECT_GT(solved, 0.9 * count) << n;
    EXPECT_GT(touching, 0.8 * count) << n;
    RecordProperty("solved_on_lanes_n" + std::to_string(static_cast<int>(n * 100)), solved);
  }
}

// Pairs apart at the last step (a gap of up to 5 % of the touching distance,
// moved by a step since): the lanes test the last step's axis; where it still
// separates them they are apart as the scalar solver finds them, with the
// same lower bound on sigma*; the others (now touching, or the axis no
// longer separating) are the scalar solver's to the bit.
TEST(SuperquadricLanes, PairsApartAtTheLastStepKeepTheirSeparatingAxis) {
  for (const double n : {2.0, 4.55, 10.05}) {
    const int count = 1000;
    const WarmPairs w = warm_pairs(n, count, 24, -0.05, -0.001);
    std::vector<PairWarmStart> lane_warm = w.warm, scalar_warm = w.warm;
    const std::vector<PairContact> lanes = on_lanes(w, lane_warm);
    int proved = 0;
    for (int k = 0; k < count; ++k) {
      ASSERT_FALSE(w.warm[k].has_midway && w.warm[k].growth < 1) << k;  // apart at the last step
      const PairContact s = superquadric_contact(w.a[k], w.b[k], &scalar_warm[k]);
      const PairContact& l = lanes[k];
      ASSERT_EQ(l.touching, s.touching) << n << " " << k;
      if (!l.counts.on_lanes) {
        EXPECT_TRUE(same_bits(l, s) || (!l.touching && l.growth == 0)) << n << " " << k;  // or the boxes apart
        continue;
      }
      ++proved;
      EXPECT_FALSE(l.touching);
      EXPECT_NEAR(l.growth, s.growth, 1e-13 * s.growth) << n << " " << k;
      EXPECT_EQ(std::memcmp(&l.normal, &s.normal, sizeof(Vec3)), 0) << n << " " << k;  // the same axis
    }
    // Measured (seed 24): 987, 978 and 990 of 1,000 for n = 2, 4.55, 10.05.
    EXPECT_GT(proved, 0.9 * count) << n;
    RecordProperty("proved_apart_n" + std::to_string(static_cast<int>(n * 100)), proved);
  }
}

// A sphere of random radius beside superquadric a, overlapping by up to 8 %
// of the touching distance or apart by up to 5 %, its warm start recorded
// there, then moved by one step (of a random length up to 2e-3, or 1e-3).
PlacedSphere warm_sphere(const PlacedSuperquadric& a, Rng& rng, bool random_step, PairWarmStart& warm) {
  const Vec3 u = random_unit(rng);
  const double r = rng.uniform(0.3, 1.5);
  // The touching distance along u: the growth distance scales with the
  // centres' distance, and is exact where the pair overlaps.
  const double t0 = 0.1 * r;
  const double touch = t0 / superquadric_sphere_contact(a, PlacedSphere{u * t0, r}, nullptr).growth;
  PlacedSphere s{u * (touch * (1 - rng.uniform(-0.05, 0.08))), r};
  superquadric_sphere_contact(a, s, &warm);
  const Vec3 step = random_unit(rng);
  s.centre += step * (random_step ? rng.uniform(0.0, 2e-3) : 1e-3);
  return s;
}

// count superquadrics of random half-axes and exponent n, each with a
// sphere from warm_sphere (a random step since its warm start).
struct SpherePairs {
  std::vector<Superquadric> shapes;
  std::vector<PlacedSuperquadric> a;
  std::vector<PlacedSphere> b;
  std::vector<PairWarmStart> warm;
};
SpherePairs sphere_pairs(double n, int count, Rng& rng) {
  SpherePairs w;
  w.shapes.reserve(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    w.shapes.push_back(make_superquadric({rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5)}, n));
    w.a.push_back(place(w.shapes.back(), {0, 0, 0}, random_orientation(rng)));
    w.warm.emplace_back();
    w.b.push_back(warm_sphere(w.a.back(), rng, true, w.warm.back()));
  }
  return w;
}

// A superquadric with a sphere (superquadric_sphere_contacts): one step after
// touching (overlap up to 8 %) or after being apart (gap up to 5 %), the
// scalar solver's contact to its tolerances, or its result to the bit where
// the lanes gave the pair back.
TEST(SuperquadricLanes, SuperquadricsWithSpheresOnTheLanes) {
  for (const double n : {2.0, 4.55, 10.05}) {
    Rng rng(25);
    const int count = 1000;
    SpherePairs pairs = sphere_pairs(n, count, rng);
    const std::vector<PlacedSuperquadric>& a = pairs.a;
    const std::vector<PlacedSphere>& b = pairs.b;
    std::vector<PairWarmStart>& warm = pairs.warm;
    std::vector<PairWarmStart> lane_warm = warm, scalar_warm = warm;
    std::vector<PairWarmStart*> wp;
    for (PairWarmStart& x : lane_warm) wp.push_back(&x);
    std::vector<PairContact> lanes(count);
    superquadric_sphere_contacts(a.data(), b.data(), wp.data(), count, lanes.data());
    int on_lanes = 0, touching = 0;
    for (int k = 0; k < count; ++k) {
      const PairContact s = superquadric_sphere_contact(a[k], b[k], &scalar_warm[k]);
      const PairContact& l = lanes[k];
      ASSERT_EQ(l.touching, s.touching) << n << " " << k;
      if (!l.counts.on_lanes) {
        EXPECT_TRUE(same_bits(l, s)) << n << " " << k << " " << l.touching << " " << l.growth << " " << s.growth;
        continue;
      }
      ++on_lanes;
      touching += l.touching;
      const double size = std::max(a[k].bounding_radius(), b[k].radius);
      if (l.touching) {
        EXPECT_NEAR(l.growth, s.growth, 1e-12) << n << " " << k;
        EXPECT_LT(norm(l.normal - s.normal), 1e-9) << n << " " << k;
        EXPECT_NEAR(l.overlap, s.overlap, 1e-11 * size) << n << " " << k;
        EXPECT_LT(norm(l.point - s.point), 1e-6 * size) << n << " " << k;
        EXPECT_NEAR(l.gauge_slope, s.gauge_slope, 1e-9 * s.gauge_slope) << n << " " << k;
      } else {
        EXPECT_NEAR(l.growth, s.growth, 1e-13 * s.growth) << n << " " << k;
      }
    }
    // Measured (seed 25): 943, 948 and 960 of 1,000 on the lanes for n = 2,
    // 4.55 and 10.05, 607 of them touching.
    EXPECT_GT(on_lanes, 0.9 * count) << n;
    EXPECT_GT(touching, 0.5 * count) << n;
    RecordProperty("sphere_pairs_on_lanes_n" + std::to_string(static_cast<int>(n * 100)), on_lanes);
    RecordProperty("sphere_pairs_touching_n" + std::to_string(static_cast<int>(n * 100)), touching);
  }
}

bool same_warm(const PairWarmStart& x, const PairWarmStart& y) {
  return std::memcmp(&x.midway_in_i, &y.midway_in_i, sizeof(Vec3)) == 0 &&
         std::memcmp(&x.normal_in_i, &y.normal_in_i, sizeof(Vec3)) == 0 &&
         std::memcmp(&x.mu, &y.mu, sizeof(double)) == 0 && std::memcmp(&x.growth, &y.growth, sizeof(double)) == 0 &&
         x.has_midway == y.has_midway && x.has_normal == y.has_normal &&
         std::memcmp(x.drift, y.drift, sizeof(x.drift)) == 0 && x.mu_drift == y.mu_drift &&
         std::memcmp(x.axis_in_j, y.axis_in_j, sizeof(x.axis_in_j)) == 0 && x.apart_reach == y.apart_reach;
}

// The pairs of `all` (computed as one batch) again in reverse order, in
// batches of three: the same contacts and warm starts to the bit.
template <class B, class F>
void expect_batch_independent(const std::vector<PlacedSuperquadric>& a, const std::vector<B>& b,
                              const std::vector<PairWarmStart>& warm0, F contacts) {
  std::vector<PairWarmStart> warm = warm0;
  std::vector<PairWarmStart*> wp;
  for (PairWarmStart& x : warm) wp.push_back(&x);
  std::vector<PairContact> all(a.size());
  contacts(a.data(), b.data(), wp.data(), a.size(), all.data());
  int touching = 0, apart = 0;  // on the lanes: both batches exercised
  for (const PairContact& c : all)
    if (c.counts.on_lanes) ++(c.touching ? touching : apart);
  EXPECT_GT(touching, 0);
  EXPECT_GT(apart, 0);
  for (std::size_t k = 0; k < a.size(); k += 3) {
    const std::size_t first = a.size() - std::min(a.size(), k + 3), last = a.size() - k;
    std::vector<PlacedSuperquadric> ra;
    std::vector<B> rb;
    std::vector<PairWarmStart> rw;
    for (std::size_t i = last; i-- > first;) {
      ra.push_back(a[i]);
      rb.push_back(b[i]);
      rw.push_back(warm0[i]);
    }
    std::vector<PairWarmStart*> rwp;
    for (PairWarmStart& x : rw) rwp.push_back(&x);
    std::vector<PairContact> out(ra.size());
    contacts(ra.data(), rb.data(), rwp.data(), ra.size(), out.data());
    for (std::size_t i = 0; i < out.size(); ++i) {
      const std::size_t original = last - 1 - i;
      EXPECT_TRUE(same_bits(out[i], all[original])) << original;
      EXPECT_TRUE(same_warm(rw[i], warm[original])) << original;
    }
  }
}

TEST(SuperquadricLanes, APairsResultDoesNotDependOnItsBatch) {
  // Two superquadrics, touching and apart at the last step.
  const WarmPairs w = warm_pairs(4.55, 203, 22, -0.05, 0.08);
  expect_batch_independent(w.a, w.b, w.warm, superquadric_contacts);
  // A superquadric and a sphere.
  Rng rng(26);
  std::vector<PlacedSphere> spheres;
  std::vector<PairWarmStart> warm;
  for (std::size_t k = 0; k < w.a.size(); ++k) {
    warm.emplace_back();
    spheres.push_back(warm_sphere(w.a[k], rng, false, warm.back()));
  }
  expect_batch_independent(w.a, spheres, warm, superquadric_sphere_contacts);
  // Exponents mixed within the batches (n = 2.5, 4.55 and 16: the series'
  // reach per lane, and its coefficients kept per thread, Exponents::of).
  const WarmPairs mixed[3] = {warm_pairs(2.5, 70, 23, -0.05, 0.08), warm_pairs(4.55, 70, 24, -0.05, 0.08),
                              warm_pairs(16.0, 70, 25, -0.05, 0.08)};
  std::vector<PlacedSuperquadric> ma, mb;
  std::vector<PairWarmStart> mw;
  for (std::size_t k = 0; k < 70; ++k)
    for (const WarmPairs& m : mixed) {
      ma.push_back(m.a[k]);
      mb.push_back(m.b[k]);
      mw.push_back(m.warm[k]);
    }
  expect_batch_independent(ma, mb, mw, superquadric_contacts);
}

// n = 2, a = b = c: the sphere contact (overlap, normal, point r_i - delta/2
// from i's centre) to 1e-9 relative, as the scalar solver gives it.
TEST(SuperquadricLanes, SphereLimitGivesTheSphereContact) {
  Rng rng(23);
  const double ri = 1e-3, rj = 0.7e-3;
  const Superquadric si = make_superquadric({ri, ri, ri}, 2.0), sj = make_superquadric({rj, rj, rj}, 2.0);
  std::vector<PlacedSuperquadric> a, b;
  std::vector<PairWarmStart> warm;
  for (std::size_t k = 0; k < 3 * kLanes; ++k) {
    const Vec3 u = random_unit(rng);
    a.push_back(place(si, {0, 0, 0}, random_orientation(rng)));
    b.push_back(place(sj, u * ((ri + rj) * (1 - 0.01 * rng.uniform(0.1, 1))), random_orientation(rng)));
    PairWarmStart w;
    superquadric_contact(a.back(), b.back(), &w);
    b.back().centre += random_unit(rng) * 1e-6;  // one step of motion
    warm.push_back(w);
  }
  std::vector<PairWarmStart*> wp;
  for (PairWarmStart& x : warm) wp.push_back(&x);
  std::vector<PairContact> out(a.size());
  superquadric_contacts(a.data(), b.data(), wp.data(), a.size(), out.data());
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Vec3 d = a[k].centre - b[k].centre;
    const double dist = norm(d), delta = ri + rj - dist;
    const Vec3 n = d / dist;
    ASSERT_TRUE(out[k].touching);
    EXPECT_TRUE(out[k].counts.on_lanes) << k;
    EXPECT_NEAR(out[k].overlap, delta, 1e-9 * delta) << k;
    EXPECT_LT(norm(out[k].normal - n), 1e-9) << k;
    EXPECT_LT(norm(out[k].point - (a[k].centre - n * (ri - 0.5 * delta))), 1e-9 * ri) << k;
  }
}

// Pairs in steady relative motion (b moves and turns by the same small step
// each call, as in a settled bed): after a fresh warm start the first call
// starts from it (no change recorded yet), the second from the last solution
// moved on by its last change (PairWarmStart::drift). That second call needs
// fewer Newton iterations than the first (one for most pairs), and the
// contact is the scalar solver's (started from the plain warm start) to its
// tolerances.
TEST(SuperquadricLanes, SteadyMotionConvergesFromThePredictedStart) {
  for (const double n : {4.55, 10.05}) {
    const int count = 400;
    WarmPairs w = warm_pairs(n, count, 31, 0.01, 0.05);
    for (int k = 0; k < count; ++k) {  // a fresh warm start at the current pose: no change recorded yet
      w.warm[k] = PairWarmStart{};
      superquadric_contact(w.a[k], w.b[k], &w.warm[k]);
    }
    Rng rng(32);
    std::vector<Vec3> step(count);
    std::vector<Quaternion> turn(count);
    for (int k = 0; k < count; ++k) {
      step[k] = random_unit(rng) * 1e-4;
      turn[k] = from_axis_angle(random_unit(rng), 1e-4);
    }
    std::vector<PairWarmStart> warm = w.warm;
    double iterations[2] = {0, 0};
    int solved[2] = {0, 0};
    for (int call = 0; call < 2; ++call) {
      for (int k = 0; k < count; ++k) {
        w.b[k].centre += step[k];
        w.b[k].rotation = to_matrix(turn[k]) * w.b[k].rotation;
      }
      std::vector<PairWarmStart> before = warm;
      const std::vector<PairContact> lanes = on_lanes(w, warm);
      for (int k = 0; k < count; ++k) {
        const PairContact& l = lanes[k];
        if (!l.counts.on_lanes || !l.touching) continue;
        ++solved[call];
        iterations[call] += l.counts.iterations;
        PairWarmStart plain = before[k];
        plain.drift[0] = plain.drift[1] = plain.drift[2] = plain.mu_drift = 0;
        const PairContact s = superquadric_contact(w.a[k], w.b[k], &plain);
        const double size = std::max(w.a[k].bounding_radius(), w.b[k].bounding_radius());
        EXPECT_NEAR(l.growth, s.growth, 1e-12) << n << " " << k;
        EXPECT_LT(norm(l.normal - s.normal), 1e-9) << n << " " << k;
        EXPECT_NEAR(l.overlap, s.overlap, 1e-11 * size) << n << " " << k;
        EXPECT_LT(norm(l.point - s.point), 1e-6 * size) << n << " " << k;
      }
      if (call == 0) {
        // The first call had no change to go on: no drift was used.
        for (const PairWarmStart& x : before) EXPECT_EQ(x.drift[0], 0.0f);
      }
    }
    ASSERT_GT(solved[0], 0.9 * count) << n;
    ASSERT_GT(solved[1], 0.9 * count) << n;
    const double plain = iterations[0] / solved[0], predicted = iterations[1] / solved[1];
    EXPECT_LT(predicted, 0.75 * plain) << n;
    EXPECT_LT(predicted, 1.3) << n;
    RecordProperty("iterations_plain_n" + std::to_string(static_cast<int>(n * 100)), std::to_string(plain));
    RecordProperty("iterations_predicted_n" + std::to_string(static_cast<int>(n * 100)), std::to_string(predicted));
  }
}

// Pairs proved apart on the lanes keep their proof while it still holds:
// the next call skips the support evaluations (PairWarmStart::apart_reach)
// where the bodies moved little, and whatever the motion (steps up to a
// tenth of the size, turns up to 0.3 rad, so that many pairs come to touch)
// a pair the kept proof calls apart is apart for the scalar solver from no
// warm start, and every contact is the one the full test gives.
TEST(SuperquadricLanes, AKeptSeparationProofHoldsOnlyWhileThePairIsApart) {
  for (const double n : {2.0, 4.55, 10.05}) {
    const int count = 1000;
    WarmPairs w = warm_pairs(n, count, 41, -0.05, -0.001);  // apart by up to 5 %
    std::vector<PairWarmStart> warm = w.warm;
    on_lanes(w, warm);  // the lanes prove them apart and keep the proofs
    int kept = 0;
    for (const PairWarmStart& x : warm) kept += x.apart_reach > 0;
    EXPECT_GT(kept, 0.9 * count) << n;
    Rng rng(42);
    for (const double size : {1e-6, 1e-3, 0.1}) {
      WarmPairs moved = w;
      for (int k = 0; k < count; ++k) {
        moved.b[k].centre += random_unit(rng) * rng.uniform(0, size);
        moved.b[k].rotation = to_matrix(from_axis_angle(random_unit(rng), 3 * size)) * moved.b[k].rotation;
      }
      std::vector<PairWarmStart> with_proof = warm, without = warm;
      for (PairWarmStart& x : without) x.apart_reach = 0;
      const std::vector<PairContact> fast = on_lanes(moved, with_proof), full = on_lanes(moved, without);
      int skipped = 0;
      for (int k = 0; k < count; ++k) {
        ASSERT_EQ(fast[k].touching, full[k].touching) << n << " " << size << " " << k;
        if (fast[k].touching || full[k].counts.evaluations == 0) continue;
        if (fast[k].counts.evaluations == 0 && warm[k].apart_reach > 0) {
          ++skipped;
          EXPECT_FALSE(superquadric_contact(moved.a[k], moved.b[k], nullptr).touching) << n << " " << size << " " << k;
          EXPECT_EQ(std::memcmp(&fast[k].normal, &full[k].normal, sizeof(Vec3)), 0) << n << " " << k;
          EXPECT_LE(fast[k].growth, full[k].growth) << n << " " << k;  // a weaker lower bound
          EXPECT_GE(fast[k].growth, 1.0) << n << " " << k;
        }
      }
      if (size == 1e-6) EXPECT_GT(skipped, 0.9 * kept) << n;
      RecordProperty("kept_proofs_n" + std::to_string(static_cast<int>(n * 100)) + "_step" +
                         std::to_string(static_cast<int>(-std::log10(size))),
                     skipped);
    }
  }
}

// The same for a superquadric and a sphere, whose support does not turn.
TEST(SuperquadricLanes, AKeptSeparationProofFromASphereHoldsOnlyWhileApart) {
  for (const double n : {2.0, 4.55, 10.05}) {
    Rng rng(43);
    const int count = 1000;
    SpherePairs pairs = sphere_pairs(n, count, rng);
    const std::vector<PlacedSuperquadric>& a = pairs.a;
    const std::vector<PlacedSphere>& b = pairs.b;
    std::vector<PairWarmStart>& warm = pairs.warm;
    auto contacts = [&](const std::vector<PlacedSphere>& spheres, std::vector<PairWarmStart>& ws) {
      std::vector<PairWarmStart*> wp;
      for (PairWarmStart& x : ws) wp.push_back(&x);
      std::vector<PairContact> out(count);
      superquadric_sphere_contacts(a.data(), spheres.data(), wp.data(), count, out.data());
      return out;
    };
    contacts(b, warm);  // the apart ones proved so on the lanes, their proofs kept
    int kept = 0, skipped = 0;
    for (const PairWarmStart& x : warm) kept += x.apart_reach > 0;
    EXPECT_GT(kept, 0.2 * count) << n;
    for (const double size : {1e-6, 1e-2, 0.1}) {
      std::vector<PlacedSphere> moved = b;
      for (PlacedSphere& x : moved) x.centre += random_unit(rng) * rng.uniform(0, size);
      std::vector<PairWarmStart> with_proof = warm, without = warm;
      for (PairWarmStart& x : without) x.apart_reach = 0;
      const std::vector<PairContact> fast = contacts(moved, with_proof), full = contacts(moved, without);
      for (int k = 0; k < count; ++k) {
        ASSERT_EQ(fast[k].touching, full[k].touching) << n << " " << size << " " << k;
        if (fast[k].touching || fast[k].counts.evaluations != 0 || !(warm[k].apart_reach > 0)) continue;
        ++skipped;
        EXPECT_FALSE(superquadric_sphere_contact(a[k], moved[k], nullptr).touching) << n << " " << size << " " << k;
        EXPECT_LE(fast[k].growth, full[k].growth) << n << " " << k;
      }
    }
    EXPECT_GT(skipped, kept) << n;  // most proofs kept at the smallest step, some at the others
  }
}

}  // namespace
}  // namespace demix
