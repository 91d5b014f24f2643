// Google Benchmark of the shape kernels (src/shape/): each superquadric narrow
// phase per call, cold (no history) and warm (the pair's last solution, after
// a step of motion), against the sphere-sphere contact geometry and the
// contact law, with the Newton iterations per call as a counter.
//   build/bench/demix_shape_bench --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include <vector>

#include "contact/contact_law.hpp"
#include "core/rng.hpp"
#include "shape/clump.hpp"
#include "shape/growth_lanes.hpp"
#include "shape/superquadric_contact.hpp"
#include "shape/superquadric_wall.hpp"

namespace demix {
namespace {

constexpr int kPoses = 512;

Vec3 random_unit(Rng& rng) { return normalized(Vec3{rng.normal(), rng.normal(), rng.normal()}); }

// Pairs of equal-axis superquadrics (a = 1 mm) in random poses, overlapping
// by up to 1 % of their touching distance, as in a dense bed.
struct PairSet {
  Superquadric shape;
  std::vector<PlacedSuperquadric> a, b;
};

PairSet near_contact_pairs(double n) {
  PairSet s{make_superquadric({1e-3, 1e-3, 1e-3}, n), {}, {}};
  Rng rng(17);
  for (int k = 0; k < kPoses; ++k) {
    PlacedSuperquadric a = place(s.shape, {0, 0, 0}, random_orientation(rng));
    PlacedSuperquadric b = place(s.shape, random_unit(rng) * 2e-4, random_orientation(rng));
    const double sigma = superquadric_contact(a, b, nullptr).growth / 2e-4;  // exact: they overlap here
    b.centre = b.centre / norm(b.centre) * ((1 - rng.uniform(0, 0.01)) / sigma);
    s.a.push_back(a);
    s.b.push_back(b);
  }
  return s;
}

void BM_SphereSphereGeometry(benchmark::State& state) {
  Rng rng(1);
  std::vector<Vec3> xj(kPoses);
  for (Vec3& x : xj) x = random_unit(rng) * 1.99e-3;
  const double ri = 1e-3, rj = 1e-3;
  std::size_t k = 0;
  for (auto _ : state) {
    const Vec3 d = Vec3{} - xj[k];
    const double dist = norm(d);
    const Vec3 n = d / dist;
    const double overlap = ri + rj - dist;
    const Vec3 point = n * -(ri - 0.5 * overlap);
    benchmark::DoNotOptimize(point);
    benchmark::DoNotOptimize(overlap);
    k = (k + 1) % kPoses;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SphereSphereGeometry);

void BM_SphereContactLaw(benchmark::State& state) {
  MaterialTable m;
  m.add_species({"glass", 2500, 1e7, 0.25});
  m.set_default(PairInput{});
  m.finalize();
  const PairParams p = m.pair(0, 0);
  ContactGeometry g{};
  g.normal = normalized(Vec3{0.3, 0.2, 1});
  g.overlap = 2e-5;
  g.r_eff = 5e-4;
  g.m_eff = 5e-6;
  g.arm_i = g.arm_j = 1e-3;
  g.v_rel = {0.01, -0.02, -0.003};
  ContactHistory h{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(g);
    ContactResult r = evaluate_contact(p, g, h, 1e-5);
    benchmark::DoNotOptimize(r);
    if (norm2(h.tangential) > 1e-6) h = {};
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SphereContactLaw);

// Superquadric pairs; range(0) = 100 n, range(1) = 1 for warm starts. Warm:
// each visit to a pose moves body b between two poses one step apart (a turn
// of 2e-3 rad and a shift of 1e-3 of the size), so the warm start always
// sees one step of motion.
// Each pose's body b one step of motion later, and (warm) each pair's warm
// start from its first pose.
struct MovedPairs {
  std::vector<PlacedSuperquadric> moved;
  std::vector<PairWarmStart> warm;
};
MovedPairs one_step_later(const PairSet& s, bool warm) {
  MovedPairs m{s.b, std::vector<PairWarmStart>(kPoses)};
  const Mat3 turn = to_matrix(from_axis_angle({0.3, 0.5, 0.8}, 2e-3));
  for (int k = 0; k < kPoses; ++k) {
    m.moved[k].rotation = turn * s.b[k].rotation;
    m.moved[k].centre += Vec3{1e-6, 0, 0};
    if (warm) superquadric_contact(s.a[k], s.b[k], &m.warm[k]);
  }
  return m;
}

void BM_SuperquadricPair(benchmark::State& state) {
  PairSet s = near_contact_pairs(state.range(0) / 100.0);
  const bool warm = state.range(1) == 1;
  MovedPairs m = one_step_later(s, warm);
  std::vector<PlacedSuperquadric>& moved = m.moved;
  std::vector<PairWarmStart>& w = m.warm;
  std::vector<char> phase(kPoses, 1);
  std::size_t k = 0;
  double iterations = 0, calls = 0;
  for (auto _ : state) {
    const PlacedSuperquadric& b = warm && phase[k] ? moved[k] : s.b[k];
    phase[k] ^= 1;
    const PairContact c = superquadric_contact(s.a[k], b, warm ? &w[k] : nullptr);
    benchmark::DoNotOptimize(c);
    iterations += c.counts.iterations;
    calls += 1;
    k = (k + 1) % kPoses;
  }
  state.counters["newton_iterations"] = iterations / calls;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SuperquadricPair)
    ->Args({200, 0})->Args({200, 1})->Args({455, 0})->Args({455, 1})->Args({1005, 0})->Args({1005, 1})
    ->ArgNames({"n100", "warm"});

// The warm pairs of BM_SuperquadricPair through superquadric_contacts, a
// batch of kLanes pairs per visit (the SIMD lanes, shape/growth_lanes.hpp);
// items are pairs. The same poses and motion, so the two compare per pair.
void BM_SuperquadricPairLanes(benchmark::State& state) {
  PairSet s = near_contact_pairs(state.range(0) / 100.0);
  MovedPairs m = one_step_later(s, true);
  std::vector<PlacedSuperquadric>& moved = m.moved;
  std::vector<PairWarmStart>& w = m.warm;
  std::vector<char> phase(kPoses / kLanes, 1);
  PlacedSuperquadric b[kLanes];
  PairWarmStart* wp[kLanes];
  PairContact c[kLanes];
  std::size_t k = 0;
  double iterations = 0, calls = 0, scalar = 0;
  for (auto _ : state) {
    const std::size_t batch = k / kLanes;
    for (std::size_t l = 0; l < kLanes; ++l) {
      b[l] = phase[batch] ? moved[k + l] : s.b[k + l];
      wp[l] = &w[k + l];
    }
    phase[batch] ^= 1;
    superquadric_contacts(&s.a[k], b, wp, kLanes, c);
    benchmark::DoNotOptimize(c);
    for (const PairContact& x : c) {
      iterations += x.counts.iterations;
      scalar += !x.counts.on_lanes;
    }
    calls += kLanes;
    k = (k + kLanes) % kPoses;
  }
  state.counters["newton_iterations"] = iterations / calls;
  state.counters["scalar_share"] = scalar / calls;
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kLanes));
}
BENCHMARK(BM_SuperquadricPairLanes)->Arg(200)->Arg(455)->Arg(1005)->ArgName("n100");

void BM_SuperquadricSphere(benchmark::State& state) {
  const Superquadric sq = make_superquadric({1e-3, 1e-3, 1e-3}, state.range(0) / 100.0);
  Rng rng(3);
  std::vector<PlacedSuperquadric> a;
  std::vector<PlacedSphere> b;
  for (int k = 0; k < kPoses; ++k) {
    a.push_back(place(sq, {0, 0, 0}, random_orientation(rng)));
    const Vec3 u = random_unit(rng);
    const double reach = a.back().support_about_centre(u);
    b.push_back({u * ((reach + 1e-3) * (1 - rng.uniform(0, 0.01))), 1e-3});
  }
  std::size_t k = 0;
  double iterations = 0, calls = 0;
  for (auto _ : state) {
    const PairContact c = superquadric_sphere_contact(a[k], b[k], nullptr);
    benchmark::DoNotOptimize(c);
    iterations += c.counts.iterations;
    calls += 1;
    k = (k + 1) % kPoses;
  }
  state.counters["newton_iterations"] = iterations / calls;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SuperquadricSphere)->Arg(455)->Arg(1005)->ArgName("n100");

// A superquadric (n = 4.55) touching each kind of surface; range(0) picks it.
void BM_SuperquadricSurface(benchmark::State& state) {
  const Superquadric sq = make_superquadric({1e-3, 1e-3, 1e-3}, 4.55);
  Rng rng(5);
  std::vector<PlacedSuperquadric> p;
  const int kind = static_cast<int>(state.range(0));
  const double R = 0.05;  // cylinder radius (m)
  for (int k = 0; k < kPoses; ++k) {
    PlacedSuperquadric s = place(sq, {}, random_orientation(rng));
    const double depth = rng.uniform(0, 1e-5);
    switch (kind) {
      case 0:  // plane z = 0
      case 1:  // triangle in z = 0, face
        s.centre = {rng.uniform(0.2, 0.4) * 1e-2, rng.uniform(0.2, 0.4) * 1e-2, s.support_about_centre({0, 0, -1}) - depth};
        break;
      case 2:  // rectangle edge at x = 0.01
        s.centre = {0.01 + rng.uniform(-0.5, 0.5) * 1e-3, 0, s.support_about_centre({0, 0, -1}) * 0.5};
        break;
      case 3:  // inside a cylinder about z
      case 4: {  // outside a pillar about z
        const double phi = rng.uniform(0, 6.28);
        const Vec3 e{std::cos(phi), std::sin(phi), 0};
        s.centre = kind == 3 ? e * (R - s.support_about_centre(e) + depth) : e * (R + s.support_about_centre(-e) - depth);
        break;
      }
    }
    p.push_back(s);
  }
  std::size_t k = 0;
  double iterations = 0, calls = 0;
  for (auto _ : state) {
    SurfaceContact c;
    switch (kind) {
      case 0: c = superquadric_plane_contact(p[k], {0, 0, 0}, {0, 0, 1}); break;
      case 1: c = superquadric_triangle_contact(p[k], {0, 0, 0}, {0.02, 0, 0}, {0, 0.02, 0}); break;
      case 2: c = superquadric_rectangle_contact(p[k], {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, 0.01, 0.01); break;
      case 3: c = superquadric_cylinder_contact(p[k], {0, 0, 0}, {0, 0, 1}, R, -1, 1, true); break;
      case 4: c = superquadric_cylinder_contact(p[k], {0, 0, 0}, {0, 0, 1}, R, -1, 1, false); break;
    }
    benchmark::DoNotOptimize(c);
    iterations += c.counts.iterations;
    calls += 1;
    k = (k + 1) % kPoses;
  }
  state.counters["iterations"] = iterations / calls;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SuperquadricSurface)->DenseRange(0, 4)->ArgName("plane0_tri1_edge2_cylin3_pillar4");

// Set-up cost: the mass properties of study 003's three-sphere clump.
void BM_ClumpMassProperties(benchmark::State& state) {
  const std::vector<SphereElement> s{{{-0.6, 0, 0}, 0.5}, {{0, 0.2, 0}, 0.55}, {{0.6, 0, 0.1}, 0.45}};
  for (auto _ : state) benchmark::DoNotOptimize(clump_mass_properties(s));
}
BENCHMARK(BM_ClumpMassProperties);

}  // namespace
}  // namespace demix

BENCHMARK_MAIN();
