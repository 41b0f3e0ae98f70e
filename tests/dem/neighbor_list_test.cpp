// The fast path (cell list + Verlet lists with skin, spatial sorting, OpenMP) against the plain
// reference (O(N^2) search without skin, every step, one thread), and determinism per thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "dem_test_util.hpp"

namespace silo::dem {
namespace {

using testing::MakeMaterial;
using testing::MakePair;
using testing::MaxForceDifference;

// A random polydisperse packing in a cone-frustum hopper closed by a disc plug; friction,
// cohesion (sjkr, particle-wall k separate) and gravity.
Simulation RandomPacking(ForceBackend backend, int threads, int sort_interval, double skin = 0.2e-3,
                         bool adapt_threads = true) {
  const Material m = MakeMaterial(5e7, 0.3, 2500);
  MaterialTable t = testing::MakeTable(m, MakeMaterial(7e7, 0.25, 7800), MakePair(0.6, 0.5, 3e5),
                                       MakePair(0.5, 0.3, 1e5));
  SimulationOptions o;
  o.time_step = 2e-6;
  o.backend = backend;
  o.threads = threads;
  o.sort_interval = sort_interval;
  o.skin = skin;
  o.max_expected_speed = 1.0;
  o.allow_initial_overlap = true;
  o.adapt_threads = adapt_threads;
  Simulation sim(std::move(t), o);
  // A jittered cubic lattice with slight overlaps (< 5 % of R) and random velocities, resting on
  // the plug inside the cone: a dense contact network from the first step.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const double a = 0.8e-3;
  std::vector<Vec3> points;
  for (int k = 0; k < 30; ++k)
    for (int j = -8; j <= 8; ++j)
      for (int i = -8; i <= 8; ++i) {
        const Vec3 x{i * a, j * a, 0.42e-3 + k * a};
        const double r_cone = 1.5e-3 + x.z * std::tan(0.3);
        if (std::hypot(x.x, x.y) + 0.45e-3 < r_cone * std::cos(0.3)) points.push_back(x);
      }
  std::stable_sort(points.begin(), points.end(),
                   [](const Vec3& p, const Vec3& q) { return p.z < q.z; });
  for (std::size_t n = 0; n < 400; ++n)
    sim.particles().Add(points.at(n), 0.4e-3 * (1.0 + 0.025 * u(rng)), 2500, 0,
                        {0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)});
  ConeFrustumWall cone;
  cone.z_bottom = 0;
  cone.z_top = 18e-3;
  cone.r_bottom = 1.5e-3;
  cone.r_top = 1.5e-3 + 18e-3 * std::tan(0.3);
  cone.material = 1;
  sim.walls().Add(cone, "cone");
  sim.walls().Add(DiscWall{{0, 0, 0}, {0, 0, 1}, 3e-3, 0, true, true, 1}, "plug");
  sim.Initialize();
  return sim;
}

Simulation RandomPackingWithSkin(double skin, int sort_interval) {
  return RandomPacking(ForceBackend::kVerletList, 1, sort_interval, skin);
}

// Same contacts and forces, at the start and after 400 and 800 steps of settling (many list
// rebuilds with history transfer, spatial sorting every rebuild, 1 and 2 threads). Summation order
// differs between the paths, so results agree to round-off that the dynamics amplifies slowly:
// tolerance 1e-9 of the largest force, and identical contact sets.
TEST(NeighborList, MatchesBruteForceReference) {
  Simulation ref = RandomPacking(ForceBackend::kBruteForce, 1, 0);
  Simulation fast1 = RandomPacking(ForceBackend::kVerletList, 1, 1);
  Simulation fast2 = RandomPacking(ForceBackend::kVerletList, 2, 1);
  std::size_t max_wall_contacts = 0;
  for (int round = 0; round < 3; ++round) {
    for (Simulation* s : {&ref, &fast1, &fast2}) s->Step(round == 0 ? 0 : 400);
    max_wall_contacts = std::max(max_wall_contacts, ref.statistics().wall_contacts);
    EXPECT_EQ(ref.TouchingContacts(), fast1.TouchingContacts());
    EXPECT_EQ(ref.TouchingContacts(), fast2.TouchingContacts());
    double scale = 0.0;
    const double d1 = MaxForceDifference(ref, fast1, &scale);
    const double d2 = MaxForceDifference(ref, fast2, &scale);
    EXPECT_LT(d1, 1e-9 * scale);
    EXPECT_LT(d2, 1e-9 * scale);
    std::printf("[oracle] step %lld: %zu contacts, max |dF|/F_max 1 thread %.3g, 2 threads %.3g\n",
                static_cast<long long>(ref.step()), ref.TouchingContacts().size(), d1 / scale,
                d2 / scale);
  }
  EXPECT_GT(fast1.statistics().rebuilds, 5);
  EXPECT_GT(fast1.statistics().sorts, 5);
  EXPECT_GT(ref.statistics().pair_contacts, 100u);
  EXPECT_GE(max_wall_contacts, 4u);  // the walls (cone, plug) take part
}

// For a given thread count the run is bitwise reproducible.
TEST(NeighborList, DeterministicForGivenThreadCount) {
  Simulation a = RandomPacking(ForceBackend::kVerletList, 2, 3);
  Simulation b = RandomPacking(ForceBackend::kVerletList, 2, 3);
  a.Step(300);
  b.Step(300);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    ASSERT_EQ(a.particles().id[i], b.particles().id[i]);
    ASSERT_EQ(a.particles().x[i], b.particles().x[i]);
    ASSERT_EQ(a.particles().vz[i], b.particles().vz[i]);
    ASSERT_EQ(a.particles().wx[i], b.particles().wx[i]);
  }
}

// adapt_threads moves steps between two threads and one by timing (thread_adapter.hpp); the
// backend keeps its two chunks, so the run is bitwise the same as with the count held at two,
// whichever steps ran on one thread. 1,500 steps hold at least the first probe.
TEST(NeighborList, AdaptingTheThreadCountChangesNoBit) {
  Simulation held = RandomPacking(ForceBackend::kVerletList, 2, 3, 0.2e-3, false);
  Simulation adapted = RandomPacking(ForceBackend::kVerletList, 2, 3, 0.2e-3, true);
  int one_thread_steps = 0;
  for (int s = 0; s < 1500; ++s) {
    held.Step(1);
    adapted.Step(1);
    EXPECT_EQ(held.statistics().step_threads, 2);
    one_thread_steps += adapted.statistics().step_threads == 1;
  }
  std::printf("[oracle] adapted run: %d of 1500 steps on one thread, %d switches\n",
              one_thread_steps, adapted.statistics().thread_switches);
  // At least the first probe (after 40 timed steps; steps with a rebuild are not timed) ran on
  // one thread, whichever count the machine favours, and the statistics count those steps.
  EXPECT_GE(one_thread_steps, ThreadAdapter::kMinProbe);
  EXPECT_EQ(adapted.statistics().one_thread_steps, one_thread_steps);
  EXPECT_GT(adapted.statistics().rebuilds, 5);
  ASSERT_EQ(held.particles().size(), adapted.particles().size());
  EXPECT_EQ(held.particles().x, adapted.particles().x);
  EXPECT_EQ(held.particles().y, adapted.particles().y);
  EXPECT_EQ(held.particles().z, adapted.particles().z);
  EXPECT_EQ(held.particles().vx, adapted.particles().vx);
  EXPECT_EQ(held.particles().wz, adapted.particles().wz);
  EXPECT_EQ(held.TouchingContacts(), adapted.TouchingContacts());
}

// A step asked to run on two threads may get fewer from OpenMP: inside a caller's parallel
// region (nesting off) its region holds one thread. Every particle must still be drifted and
// kicked exactly once, and the backend keeps its two chunks, so the run is bitwise the one on
// two threads. Cutting the ranges by the count asked for, one thread drifted half the particles.
TEST(NeighborList, AStepGivenFewerThreadsThanAskedChangesNoBit) {
  Simulation direct = RandomPacking(ForceBackend::kVerletList, 2, 3, 0.2e-3, false);
  Simulation nested = RandomPacking(ForceBackend::kVerletList, 2, 3, 0.2e-3, false);
  direct.Step(300);
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    nested.Step(300);
  }
  omp_set_max_active_levels(levels);
  EXPECT_EQ(direct.statistics().step_threads, 2);
  EXPECT_EQ(nested.statistics().step_threads, 1);
  EXPECT_GT(nested.statistics().rebuilds, 1);  // the steps with a list build took the same care
  ASSERT_EQ(direct.particles().size(), nested.particles().size());
  EXPECT_EQ(direct.particles().x, nested.particles().x);
  EXPECT_EQ(direct.particles().z, nested.particles().z);
  EXPECT_EQ(direct.particles().vx, nested.particles().vx);
  EXPECT_EQ(direct.particles().wz, nested.particles().wz);
  EXPECT_EQ(direct.TouchingContacts(), nested.TouchingContacts());
}

// Tangential history survives rebuilds and sorting: the same settling packing run with a skin so
// large that the lists are never rebuilt, and with a skin so small that they are rebuilt (and the
// particles re-sorted) almost every step. Were any history lost at a rebuild, static friction
// springs would reset and positions would differ at the scale of the motion (1e-4 m); with it
// kept, only round-off from the changed summation order remains: tolerance 1e-10 m.
TEST(NeighborList, HistorySurvivesRebuildAndSort) {
  Simulation never = RandomPackingWithSkin(5e-3, 0);
  Simulation always = RandomPackingWithSkin(3e-6, 1);
  never.Step(1500);
  always.Step(1500);
  EXPECT_LE(never.statistics().rebuilds, 2);
  EXPECT_GT(always.statistics().rebuilds, 300);
  EXPECT_GT(always.statistics().sorts, 300);
  std::vector<std::size_t> index(always.particles().next_id, 0);
  for (std::size_t i = 0; i < always.particles().size(); ++i) index[always.particles().id[i]] = i;
  double worst = 0.0;
  for (std::size_t i = 0; i < never.particles().size(); ++i)
    worst = std::max(worst, Norm(never.particles().Position(i) -
                                 always.particles().Position(index[never.particles().id[i]])));
  std::printf("[oracle] never vs always rebuilt: max position difference %.3g m\n", worst);
  EXPECT_LT(worst, 1e-10);
}

// Checkpoint: a run saved at step 300 (after the outlet was opened), serialised, restored into a
// freshly built and initialised Simulation and continued for 300 steps is bit-identical to the
// uninterrupted run (2 threads, sorting at every rebuild): exact comparison.
TEST(NeighborList, SaveRestoreIsBitIdentical) {
  Simulation a = RandomPacking(ForceBackend::kVerletList, 2, 1);
  a.Step(100);
  a.walls().OpenOutlet({1, {0}});
  a.Step(200);
  CheckpointFile file;
  a.SaveState(file);
  const CheckpointFile copy = CheckpointFile::Deserialize(file.Serialize(), "test");
  a.Step(300);
  Simulation b = RandomPacking(ForceBackend::kVerletList, 2, 1);
  b.RestoreState(copy);
  EXPECT_FALSE(b.walls()[1].active);
  b.Step(300);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  EXPECT_EQ(a.step(), b.step());
  EXPECT_EQ(a.time(), b.time());
  EXPECT_EQ(a.statistics().rebuilds, b.statistics().rebuilds);
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    ASSERT_EQ(a.particles().id[i], b.particles().id[i]);
    ASSERT_EQ(a.particles().x[i], b.particles().x[i]);
    ASSERT_EQ(a.particles().vz[i], b.particles().vz[i]);
    ASSERT_EQ(a.particles().wy[i], b.particles().wy[i]);
  }
  // A checkpoint of another setup is refused.
  MaterialTable t;
  t.Add(MakeMaterial(5e7, 0.3, 2500), MakePair(0.5, 0.5));
  Simulation other(std::move(t), SimulationOptions{});
  other.particles().Add({0, 0, 0}, 1e-3, 2500, 0);
  other.Initialize();
  EXPECT_THROW(other.RestoreState(copy), Error);
}

}  // namespace
}  // namespace silo::dem
