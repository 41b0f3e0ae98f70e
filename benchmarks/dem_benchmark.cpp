// Google Benchmark programs for the DEM core (timings live here, never in tests):
//  - BM_ContactKernel: one Hertz-Mindlin + sjkr evaluation (the inner loop's cost);
//  - BM_PairBatchKernel: the vectorised batch kernel (pair_batch.hpp) on one 128-contact batch
//    held in L1, as the force loop uses it: its arithmetic and gathers without cache misses;
//  - BM_PackingStep / BM_HopperStep: full steps of the benchmark scenes (benchmark_scene.hpp),
//    N = 20000 and 200000 spheres, 1 and 2 threads; counters report particle-steps per second and
//    bytes per particle. `silo dem bench` and scripts/bench_dem measure the same scenes.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "silo/dem/benchmark_scene.hpp"
#include "silo/dem/contact_model.hpp"
#include "silo/dem/pair_batch.hpp"

namespace {

using namespace silo::dem;

// The default material with sjkr cohesion k = 1e5 J/m^3, as in the bench scenes.
MaterialTable CohesiveMaterial() {
  MaterialTable t;
  PairProperties pp;
  pp.cohesion_energy_density = 1e5;
  t.Add(Material{}, pp);
  t.Finalize();
  return t;
}

void BM_ContactKernel(benchmark::State& state) {
  const MaterialTable t = CohesiveMaterial();
  const PairParameters p = t.Pair(0, 0);
  const double R = 0.5e-3, r = 2 * R - 1e-6;
  ContactGeometry g = MakePairContact({r, 0, 0}, r, R, R, 1e-6, 1e-6);
  g.velocity_rel = {-0.01, 0.002, 0.001};
  g.omega_i = {1, 2, 3};
  double h[3] = {0, 0, 0};
  for (auto _ : state) {
    benchmark::DoNotOptimize(g);
    const auto res = ContactModel<CohesionSjkr, NoRolling>::Evaluate(g, p, {}, 1e-6, h);
    benchmark::DoNotOptimize(res);
  }
}
BENCHMARK(BM_ContactKernel);

void BM_PairBatchKernel(benchmark::State& state) {
  const MaterialTable t = CohesiveMaterial();
  constexpr std::size_t kContacts = 128;  // the force loop's batch
  constexpr std::size_t kParticles = 64;  // partners repeat, as in a packing
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v[8];  // vx vy vz wx wy wz radius mass
  for (auto& a : v) a.resize(kParticles);
  for (std::size_t q = 0; q < kParticles; ++q) {
    for (int c = 0; c < 3; ++c) v[c][q] = 0.01 * u(rng);
    for (int c = 3; c < 6; ++c) v[c][q] = 5 * u(rng);
    v[6][q] = 0.5e-3;
    v[7][q] = 1.3e-6;
  }
  const PairBatchParticles view{v[0].data(), v[1].data(), v[2].data(), v[3].data(),
                                v[4].data(), v[5].data(), v[6].data(), v[7].data()};
  PairBatch batch(kContacts);
  for (std::size_t k = 0; k < kContacts; ++k) {
    const std::size_t s = batch.Push();
    const double r = 1e-3 * (1.0 - 1e-3 * (1.5 + u(rng)));
    Vec3 d{u(rng), u(rng), u(rng)};
    d *= r / Norm(d);
    const double values[] = {d.x, d.y, d.z, Dot(d, d), 0.0, 0.0, 0.0};
    for (int c = 0; c <= PairBatch::kH2; ++c)
      batch.col(static_cast<PairBatch::Column>(c))[s] = values[c];
    batch.entry()[s] = static_cast<std::uint32_t>(s);
    batch.owner()[s] = k * kParticles / kContacts;
    batch.partner()[s] = (k * 7 + 3) % kParticles;
    batch.pair()[s] = 0;
  }
  for (auto _ : state) {
    EvaluatePairBatch(CohesionChoice::kSjkr, true, state.range(0) != 0, batch, view, &t.Pair(0, 0),
                      ContactSettings{}, 1e-6);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kContacts));
}
BENCHMARK(BM_PairBatchKernel)->Arg(0)->Arg(1);  // 1: the monodisperse variant

void RunScene(benchmark::State& state, BenchmarkOptions::Scene scene) {
  BenchmarkOptions o;
  o.scene = scene;
  o.particles = static_cast<std::size_t>(state.range(0));
  o.threads = static_cast<int>(state.range(1));
  auto sim = MakeBenchmarkScene(o);
  sim->Step(10);
  double particle_steps = 0.0;
  for (auto _ : state) {
    particle_steps += static_cast<double>(sim->particles().size());
    sim->Step(1);
  }
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
  state.counters["bytes_per_particle"] =
      static_cast<double>(sim->MemoryBytes()) / static_cast<double>(sim->particles().size());
}

void BM_PackingStep(benchmark::State& state) { RunScene(state, BenchmarkOptions::Scene::kPacking); }
void BM_HopperStep(benchmark::State& state) { RunScene(state, BenchmarkOptions::Scene::kHopper); }
BENCHMARK(BM_PackingStep)
    ->ArgsProduct({{20000, 200000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_HopperStep)
    ->ArgsProduct({{20000, 200000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
