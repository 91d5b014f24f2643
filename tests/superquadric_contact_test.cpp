// Superquadric pair contacts (shape/superquadric_contact.hpp): the sphere
// limit against the sphere formula, face-face, edge-face, corner-face and
// random poses against the derivative-free dual search of
// superquadric_brute.hpp, symmetry under exchange, continuity under small pose
// changes with and without warm starts, bounded iteration counts over many
// poses, the ellipsoid-method fallback on its own, and the broad-phase tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/rng.hpp"
#include "shape/growth_distance.hpp"
#include "shape/superquadric_contact.hpp"
#include "superquadric_brute.hpp"

namespace demix {
namespace {

constexpr double kPi = std::numbers::pi;

Vec3 random_unit(Rng& rng) { return normalized(Vec3{rng.normal(), rng.normal(), rng.normal()}); }

// Moves b along the line of centres so that the pair overlaps by the factor
// 1 - gap of its touching distance (the growth distance scales with distance).
void set_gap(const PlacedSuperquadric& a, PlacedSuperquadric& b, double gap) {
  const double sigma = testing::brute_contact(a, b).sigma;
  b.centre = a.centre + (b.centre - a.centre) * ((1 - gap) / sigma);
}

// The same from the kernel itself, faster: with b moved in close enough to
// overlap, the growth distance it reports is exact (and scales with distance).
void set_gap_fast(const PlacedSuperquadric& a, PlacedSuperquadric& b, double gap) {
  const Vec3 u = normalized(b.centre - a.centre);
  PlacedSuperquadric close = b;
  close.centre = a.centre + u * 0.1;
  const double sigma = superquadric_contact(a, close, nullptr).growth / 0.1;
  b.centre = a.centre + u * ((1 - gap) / sigma);
}

// The gap function near the contact is 1/2 dx^T K dx with K the sum of the
// two surfaces' curvature tensors: the contact point matters in that metric,
// and not at all along a direction both surfaces are straight in.
Mat3 curvature_tensor(const PlacedSuperquadric& s, const Vec3& world_point) {
  const GaugeDerivatives d = gauge_derivatives(*s.shape, transpose_times(s.rotation, world_point - s.centre));
  const Vec3 n = d.grad / norm(d.grad);
  const Mat3 p = Mat3::identity() - outer(n, n);
  return s.rotation * (p * d.hess * p * (1 / norm(d.grad))) * transpose(s.rotation);
}

void expect_matches_brute(const PlacedSuperquadric& a, const PlacedSuperquadric& b, const char* what) {
  const PairContact c = superquadric_contact(a, b, nullptr);
  const testing::BruteContact r = testing::brute_contact(a, b);
  const double size = std::max(a.bounding_radius(), b.bounding_radius());
  ASSERT_EQ(c.touching, r.sigma < 1) << what;
  if (!c.touching) {
    // A lower bound from a separating axis (or 0: the bounding spheres are apart).
    EXPECT_TRUE(c.growth == 0 || (c.growth >= 1 && c.growth <= r.sigma + 1e-12)) << what << " " << c.growth;
    return;
  }
  EXPECT_NEAR(c.growth, r.sigma, 1e-12) << what;
  EXPECT_TRUE(c.counts.converged) << what;
  // The brute force resolves the normal to ~1e-8 (a golden search near a smooth maximum).
  EXPECT_LT(norm(c.normal - r.normal), 3e-7) << what;
  EXPECT_NEAR(c.overlap, r.overlap, 1e-7 * size) << what;
  const Vec3 err = c.point - r.point;
  const Mat3 k = curvature_tensor(a, c.point_i) + curvature_tensor(b, c.point_j);
  EXPECT_LT(std::fabs(dot(err, c.normal)), 1e-7 * size) << what;
  EXPECT_LT(dot(err, k * err), 1e-10 * size) << what << " point error " << norm(err);
  // The contact point lies in both bodies (in the overlap).
  EXPECT_LT(a.gauge_value(c.point), 1) << what;
  EXPECT_LT(b.gauge_value(c.point), 1) << what;
}

// n = 2 and a = b = c = r is the sphere: overlap, normal and point (r_i -
// delta/2 from i's centre) to 1e-9 relative, as superquadric-superquadric and
// as superquadric-sphere, in both orders, cold and warm-started.
TEST(SuperquadricContact, SphereLimitGivesTheSphereContact) {
  Rng rng(1);
  int touching = 0;
  for (int k = 0; k < 2000; ++k) {
    const double ri = rng.uniform(0.1, 2), rj = rng.uniform(0.1, 2);
    const Superquadric si = make_superquadric({ri, ri, ri}, 2), sj = make_superquadric({rj, rj, rj}, 2);
    const Vec3 ci{rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5)};
    const double dist = (ri + rj) * rng.uniform(0.9, 1.02);
    const Vec3 cj = ci + random_unit(rng) * dist;
    const PlacedSuperquadric a = place(si, ci, random_orientation(rng)), b = place(sj, cj, random_orientation(rng));
    const double delta = ri + rj - dist;
    const Vec3 n = (ci - cj) / dist;
    const Vec3 point = ci - n * (ri - delta / 2);
    // A warm start from a pose one step away: Newton then converges to the same contact.
    PairWarmStart warm;
    PlacedSuperquadric before = b;
    before.centre += Vec3{1, -1, 0.5} * (1e-3 * rj);
    superquadric_contact(a, before, &warm);
    const PairContact c[4] = {superquadric_contact(a, b, nullptr), superquadric_sphere_contact(a, {cj, rj}, nullptr),
                              swapped(superquadric_contact(b, a, nullptr)), superquadric_contact(a, b, &warm)};
    for (const PairContact& x : c) {
      ASSERT_EQ(x.touching, delta > 0) << delta;
      if (!x.touching) continue;
      EXPECT_NEAR(x.overlap, delta, 1e-9 * delta + 1e-15 * (ri + rj));
      EXPECT_LT(norm(x.normal - n), 1e-9);
      EXPECT_LT(norm(x.point - point), 1e-9 * (ri + rj));
      EXPECT_LT(norm(x.point_i - (ci - n * ri)), 1e-9 * ri);
      EXPECT_LT(norm(x.point_j - (cj + n * rj)), 1e-9 * rj);
    }
    touching += delta > 0;
  }
  EXPECT_GT(touching, 1000);
}

TEST(SuperquadricContact, FaceEdgeAndCornerPosesMatchBruteForce) {
  const Quaternion corner_up =
      from_axis_angle(normalized(cross(Vec3{1, 1, 1}, Vec3{0, 0, 1})), std::acos(1 / std::sqrt(3.0)));
  for (const double n : {4.55, 10.05}) {
    const Superquadric cube = make_superquadric({1, 1, 1}, n), brick = make_superquadric({1.2, 0.8, 0.6}, n);
    const PlacedSuperquadric top = place(cube, {0, 0, 0}, from_axis_angle({0.3, 1, 0}, 0.004));
    struct Pose {
      const char* name;
      Quaternion q;
      Vec3 offset;
      double gap;
    };
    const Pose poses[] = {
        {"face-face, tilted 0.02 rad", from_axis_angle({1, 0.2, 0}, 0.02), {0.3, -0.2, -2}, 2e-3},
        {"face-face, twisted and tilted", from_axis_angle({0, 0, 1}, 0.5) * from_axis_angle({1, 0, 0}, 0.05), {0.1, 0.1, -2}, 5e-3},
        {"edge-face", from_axis_angle({1, 0, 0}, kPi / 4) * from_axis_angle({0, 0, 1}, 0.1), {0.2, 0.1, -2.3}, 2e-3},
        {"corner-face", corner_up, {0.25, -0.1, -2.4}, 2e-3},
        {"corner-face, deeper", corner_up * from_axis_angle({1, 1, 1}, 0.3), {0.1, 0.1, -2.4}, 3e-2},
    };
    for (const Pose& p : poses) {
      PlacedSuperquadric bottom = place(brick, p.offset, p.q);
      set_gap(top, bottom, p.gap);
      expect_matches_brute(top, bottom, p.name);
      expect_matches_brute(bottom, top, p.name);
    }
  }
}

TEST(SuperquadricContact, RandomPosesMatchBruteForce) {
  Rng rng(2);
  for (const double n : {2.0, 4.55, 10.05})
    for (int k = 0; k < 25; ++k) {
      const Superquadric si = make_superquadric({rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)}, n);
      const Superquadric sj = make_superquadric({rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)}, n);
      const PlacedSuperquadric a = place(si, {0.1, -0.2, 0.3}, random_orientation(rng));
      PlacedSuperquadric b = place(sj, a.centre + random_unit(rng), random_orientation(rng));
      set_gap(a, b, rng.uniform(-0.01, 0.04));
      expect_matches_brute(a, b, "random");
    }
}

TEST(SuperquadricContact, ExchangingTheBodiesFlipsTheNormal) {
  Rng rng(3);
  for (const double n : {2.0, 4.55, 10.05})
    for (int k = 0; k < 100; ++k) {
      const Superquadric si = make_superquadric({rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)}, n);
      const Superquadric sj = make_superquadric({rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)}, n);
      const PlacedSuperquadric a = place(si, {0, 0, 0}, random_orientation(rng));
      PlacedSuperquadric b = place(sj, random_unit(rng) * 2.5, random_orientation(rng));
      set_gap_fast(a, b, rng.uniform(0.001, 0.05));
      const PairContact ij = superquadric_contact(a, b, nullptr), ji = superquadric_contact(b, a, nullptr);
      ASSERT_TRUE(ij.touching && ji.touching);
      EXPECT_LT(norm(ij.normal + ji.normal), 1e-13);
      EXPECT_NEAR(ij.overlap, ji.overlap, 1e-12 * ij.overlap);
      EXPECT_LT(norm(ij.point - ji.point), 1e-13);
      EXPECT_LT(norm(ij.point_i - ji.point_j), 1e-13);
    }
}

// A body turned in small steps through face-face, edge-face and corner-face
// poses, its distance set for a fixed relative gap: overlap, normal and point
// change by amounts of the order of the step (no jumps), and the
// warm-started sequence gives the cold results. (Starting from an exactly
// aligned face-face pose the point would move like tilt^(1/(n-1)) at first:
// continuous, but not Lipschitz; the sweep starts tilted.)
TEST(SuperquadricContact, ContinuousUnderSmallPoseChanges) {
  for (const double n : {4.55, 10.05}) {
    const Superquadric cube = make_superquadric({1, 1, 1}, n);
    const PlacedSuperquadric top = place(cube, {0, 0, 0}, {});
    PairWarmStart warm;
    const double step = 2e-3;
    PairContact last;
    int warm_iterations = 0, max_warm = 0;
    for (int k = 0; k <= 500; ++k) {
      const double angle = 0.05 + k * step;  // about a skew axis, through edge and corner poses
      PlacedSuperquadric bottom = place(cube, {0.05 * std::sin(angle), 0.02, -2}, from_axis_angle({1, 0.4, 0}, angle));
      set_gap_fast(top, bottom, 2e-3);
      const PairContact w = superquadric_contact(top, bottom, &warm), c = superquadric_contact(top, bottom, nullptr);
      ASSERT_TRUE(w.touching && c.touching) << k;
      EXPECT_NEAR(w.overlap, c.overlap, 1e-11) << k;
      EXPECT_LT(norm(w.normal - c.normal), 1e-9) << k;
      EXPECT_LT(norm(w.point - c.point), 1e-6) << k;
      if (k > 0) {
        EXPECT_LT(std::fabs(w.overlap - last.overlap), step) << k;
        EXPECT_LT(norm(w.normal - last.normal), 2 * step) << k;
        EXPECT_LT(norm(w.point - last.point), 20 * step) << k;
      }
      warm_iterations += w.counts.iterations;
      max_warm = std::max(max_warm, int(w.counts.iterations));
      last = w;
    }
    EXPECT_LT(warm_iterations / 501.0, 4) << n;
    EXPECT_LE(max_warm, 10) << n;
  }
}

// Iterations stay bounded over many poses near contact, cold and warm, and
// the fallback is not needed.
TEST(SuperquadricContact, IterationCountsAreBounded) {
  Rng rng(4);
  for (const double n : {2.0, 4.55, 10.05}) {
    int max_cold = 0, max_warm = 0, fallback = 0, failures = 0;
    long cold_sum = 0;
    const int poses = 1500;
    for (int k = 0; k < poses; ++k) {
      const Superquadric si = make_superquadric({rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5)}, n);
      const Superquadric sj = make_superquadric({rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5)}, n);
      const PlacedSuperquadric a = place(si, {0, 0, 0}, random_orientation(rng));
      PlacedSuperquadric b = place(sj, random_unit(rng) * 2, random_orientation(rng));
      set_gap_fast(a, b, rng.uniform(-0.02, 0.08));
      PairWarmStart warm;
      const PairContact c = superquadric_contact(a, b, &warm);
      max_cold = std::max(max_cold, int(c.counts.iterations));
      cold_sum += c.counts.iterations;
      fallback += c.counts.fallback_iterations > 0;
      failures += !c.counts.converged;
      // One step later: both bodies moved and turned a little.
      b.centre += random_unit(rng) * 1e-3;
      b.rotation = to_matrix(from_axis_angle(random_unit(rng), 2e-3)) * b.rotation;
      const PairContact w = superquadric_contact(a, b, &warm);
      max_warm = std::max(max_warm, int(w.counts.iterations));
      failures += !w.counts.converged;
    }
    // Measured (seed 4): n = 2: 6 cold, 3 warm; 4.55: 10, 4; 10.05: 13, 6.
    EXPECT_LE(max_cold, 20) << n;
    EXPECT_LE(max_warm, 10) << n;
    EXPECT_LT(cold_sum / double(poses), 8) << n;
    EXPECT_EQ(fallback, 0) << n;
    EXPECT_EQ(failures, 0) << n;
  }
}

// The fallback on its own: the ellipsoid method from a ball around a's
// centre reaches the growth distance from the dual search.
TEST(SuperquadricContact, EllipsoidFallbackConverges) {
  Rng rng(5);
  for (const double n : {2.0, 4.55, 10.05})
    for (int k = 0; k < 10; ++k) {
      const Superquadric si = make_superquadric({rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)}, n);
      const Superquadric sj = make_superquadric({rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)}, n);
      const PlacedSuperquadric a = place(si, {0, 0, 0}, random_orientation(rng));
      PlacedSuperquadric b = place(sj, random_unit(rng) * 2, random_orientation(rng));
      set_gap(a, b, 0.01);
      const double sigma = testing::brute_contact(a, b).sigma;
      growth::State s;
      s.x = b.centre * 0.5;
      NarrowPhaseCounts counts;
      growth::evaluate(a, b, s, counts);
      growth::ellipsoid(a, b, s, a.centre, 2 * a.bounding_radius(), counts);
      EXPECT_NEAR(std::max(s.a.value, s.b.value), sigma, 1e-9) << n;
      EXPECT_LE(counts.fallback_iterations, growth::kMaxEllipsoid);
    }
}

// Separated pairs are not touching; the bounding spheres and the boxes never
// reject a touching pair.
TEST(SuperquadricContact, SeparatedPairsAndBroadPhase) {
  Rng rng(6);
  int touching = 0, apart = 0, box_rejected = 0;
  for (int k = 0; k < 3000; ++k) {
    const double n = rng.uniform(2, 12);
    const Superquadric si = make_superquadric({rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5)}, n);
    const Superquadric sj = make_superquadric({rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5)}, n);
    const PlacedSuperquadric a = place(si, {0, 0, 0}, random_orientation(rng));
    const PlacedSuperquadric b = place(sj, random_unit(rng) * rng.uniform(0.5, 4), random_orientation(rng));
    const PairContact c = superquadric_contact(a, b, nullptr);
    if (c.touching) {
      ++touching;
      EXPECT_TRUE(bounding_spheres_overlap(a, b));
      EXPECT_TRUE(boxes_overlap(bounding_box(a), bounding_box(b)));
      EXPECT_GT(c.overlap, 0);
    } else {
      ++apart;
      box_rejected += !boxes_overlap(bounding_box(a), bounding_box(b));
      // Some surface point of b inside a would prove contact: there is none.
      for (int i = 0; i < 20; ++i) {
        const Vec3 p = b.centre + b.rotation * surface_point(sj, rng.uniform(-kPi / 2, kPi / 2), rng.uniform(-kPi, kPi));
        EXPECT_GE(a.gauge_value(p), 1 - 1e-12);
      }
    }
  }
  EXPECT_GT(touching, 500);
  EXPECT_GT(apart, 500);
  EXPECT_GT(box_rejected, 100);
}


// Two n = 4.55 blocks of the settled superquadric bed (bench/superquadrics),
// both lying on the floor, side faces nearly parallel, 1e-7 of overlap: a
// pose where Newton stalls (from the warm start it moved the midway point by
// 1e-6 of the size per iteration for its 40; from the cold start it found no
// descent after 8) and the ellipsoid fallback finds sigma*. The pose as
// dumped from the run, to the bit, with its warm start.
TEST(SuperquadricContact, BlocksSideBySideOnAFloorMatchBruteForce) {
  const double a = 0x1.4f496cfe4f083p-10;
  const Superquadric shape = make_superquadric({a, a, a}, 0x1.2333333333333p+2);
  Mat3 ri, rj;
  const double ri_rows[3][3] = {{0x1.b7377a6d0ba84p-2, 0x1.ce82bed279a98p-1, 0x1.50beb0d713fccp-24},
                                {0x1.ce82bed279ab6p-1, -0x1.b7377a6d0ba5cp-2, -0x1.5d7bb5a7b7cp-25},
                                {-0x1.ad3e1f278731p-29, 0x1.7b256ba53a2aap-24, -0x1.fffffffffffdcp-1}};
  const double rj_rows[3][3] = {{0x1.c9fe735f545b8p-2, -0x1.86b68a3cfp-18, 0x1.c9ef568e3b608p-1},
                                {0x1.c9ef568d9638p-1, -0x1.84ed3a7f6p-17, -0x1.c9fe735ffb033p-2},
                                {0x1.b33b93f2b8p-17, 0x1.ffffffff4702ep-1, 0x1.8d8a9b4p-26}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      ri(r, c) = ri_rows[r][c];
      rj(r, c) = rj_rows[r][c];
    }
  const PlacedSuperquadric i{&shape, {0x1.be080529b1fa2p-5, 0x1.40fd461215b38p-5, 0x1.4efb1fea6ded1p-10}, ri};
  const PlacedSuperquadric j{&shape, {0x1.d07f50815599fp-5, 0x1.36f3e0d99d1e4p-5, 0x1.4efb1ebff4bf2p-10}, rj};
  PairWarmStart warm;
  warm.has_midway = warm.has_normal = true;
  warm.midway_in_i = {-0x1.9f9c8f030df15p-12, 0x1.4eea8454fa3fbp-10, -0x1.5fa713e3d6577p-17};
  warm.mu = 0x1.005dddd002984p-1;
  warm.growth = 0x1.fffad51527dd1p-1;
  warm.normal_in_i = {0x1.00f6b5220e868p-6, -0x1.ffefe0d9858d8p-1, 0x1.51b17856dc062p-25};
  const testing::BruteContact r = testing::brute_contact(i, j);
  ASSERT_LT(r.sigma, 1);
  for (const bool warm_start : {true, false}) {
    PairWarmStart w = warm;
    const PairContact c = superquadric_contact(i, j, warm_start ? &w : nullptr);
    ASSERT_TRUE(c.touching) << warm_start;
    EXPECT_TRUE(c.counts.converged) << warm_start;
    EXPECT_NEAR(c.growth, r.sigma, 1e-12) << warm_start;
    EXPECT_NEAR(c.overlap, r.overlap, 1e-7 * a) << warm_start;
    EXPECT_LT(norm(c.normal - r.normal), 3e-7) << warm_start;
    EXPECT_LE(c.counts.fallback_iterations, growth::kMaxEllipsoid) << warm_start;
    EXPECT_LT(i.gauge_value(c.point), 1) << warm_start;
    EXPECT_LT(j.gauge_value(c.point), 1) << warm_start;
  }
}

}  // namespace
}  // namespace demix
