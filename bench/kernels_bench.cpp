// Inner-kernel benchmarks (Google Benchmark): the contact law alone, the pair
// loop and the neighbour-list build on a dense random packing, so a change to
// one of them can be measured by itself.
//   build/bench/demix_kernels_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include "contact/contact_law.hpp"
#include "core/rng.hpp"
#include "fill/insertion.hpp"
#include "sim/simulation.hpp"

namespace demix {
namespace {

PairParams hertz_params(RollingLaw rolling) {
  MaterialTable m;
  m.add_species({"glass", 2500, 1e7, 0.25});
  PairInput in;
  in.rolling = rolling;
  in.rolling_friction = rolling == RollingLaw::None ? 0.0 : 0.01;
  m.set_default(in);
  m.finalize();
  return m.pair(0, 0);
}

void BM_ContactLaw(benchmark::State& state) {
  const PairParams p = hertz_params(static_cast<RollingLaw>(state.range(0)));
  ContactGeometry g{};
  g.normal = normalized(Vec3{0.3, 0.2, 1});
  g.overlap = 2e-5;
  g.r_eff = 7e-4;
  g.m_eff = 5e-6;
  g.arm_i = g.arm_j = 1e-3;
  g.inertia_roll = 1e-12;
  g.v_rel = {0.01, -0.02, -0.003};
  g.omega_rel = {1, 2, 0.5};
  ContactHistory h{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(g);
    ContactResult r = evaluate_contact(p, g, h, 1e-5);
    benchmark::DoNotOptimize(r);
    if (norm2(h.tangential) > 1e-6) h = {};
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ContactLaw)->Arg(0)->Arg(1)->Arg(2)->ArgName("rolling");

// A dense random packing of 2 and 4 mm spheres, compressed a little so that
// most neighbours touch (like the dense-bed benchmark).
Simulation dense_packing(std::size_t n, int threads) {
  Simulation sim;
  sim.materials().add_species({"glass", 2500, 1e7, 0.25});
  sim.materials().finalize();
  sim.set_gravity({});
  sim.set_threads(threads);
  InsertSpec spec;
  spec.region.kind = Region::Kind::Box;
  const double side = std::cbrt(static_cast<double>(n) * 1.9e-8 / 0.3);
  spec.region.lo = {0, 0, 0};
  spec.region.hi = {side, side, side};
  spec.components = {{0, SizeDistribution::single(0.002), 0.5}, {0, SizeDistribution::single(0.004), 0.5}};
  spec.basis = FractionBasis::Number;
  spec.amount = static_cast<double>(n);
  Rng rng(1);
  insert(sim, spec, rng);
  // Grow the spheres by 20 % so that contacts form.
  for (std::size_t i = 0; i < sim.particles().size(); ++i) sim.particles().radius[i] *= 1.2;
  sim.set_skin(0.0004);
  sim.compute_forces();
  return sim;
}

void BM_ForceStep(benchmark::State& state) {
  Simulation sim = dense_packing(static_cast<std::size_t>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) sim.compute_forces();
  state.counters["contacts"] = static_cast<double>(sim.stats().particle_contacts);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ForceStep)->Args({20000, 1})->Args({20000, 2})->ArgNames({"particles", "threads"})->UseRealTime();

void BM_NeighborBuild(benchmark::State& state) {
  Simulation sim = dense_packing(static_cast<std::size_t>(state.range(0)), 1);
  NeighborList list(0.0004);
  for (auto _ : state) list.build(sim.particles());
  state.counters["pairs"] = static_cast<double>(list.pair_count());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_NeighborBuild)->Arg(20000)->ArgName("particles");

}  // namespace
}  // namespace demix

BENCHMARK_MAIN();
