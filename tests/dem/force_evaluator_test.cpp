// The force backends behind the ForceEvaluator seam (force_evaluator.hpp) on the same contact
// state: the OpenMP backend on one thread agrees with the plain per-contact reference bit for bit
// (forces, torques, history, statistics), as both form every sum in the same order; on two
// threads it sums the chunks' buffers in another order, so it agrees to round-off.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dem_test_util.hpp"
#include "silo/dem/contact_list_builder.hpp"
#include "silo/dem/openmp_force_evaluator.hpp"
#include "silo/dem/reference_force_evaluator.hpp"

namespace silo::dem {
namespace {

using testing::MakeMaterial;
using testing::MakePair;

struct Scene {
  MaterialTable materials;
  Particles particles;
  Walls walls;
  ContactState contacts;
};

// A jittered lattice of 300 spheres with overlaps up to ~5 % of R and random velocities and
// spins, on a plane wall (z = 0) and inside a cylinder, with friction and cohesion; lists built by
// the cell-list builder.
Scene MakeScene(int history_size) {
  Scene s;
  s.materials = testing::MakeTable(MakeMaterial(5e7, 0.3, 2500), MakeMaterial(7e7, 0.25, 7800),
                                   MakePair(0.6, 0.5, 3e5), MakePair(0.5, 0.3, 1e5));
  s.materials.Finalize();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const double a = 0.78e-3;
  for (int k = 0; k < 12; ++k)
    for (int j = -2; j <= 2; ++j)
      for (int i = -2; i <= 2; ++i)
        s.particles.Add({i * a + 0.02e-3 * u(rng), j * a + 0.02e-3 * u(rng), 0.39e-3 + k * a},
                        0.4e-3 * (1.0 + 0.025 * u(rng)), 2500, 0,
                        {0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)},
                        {50 * u(rng), 50 * u(rng), 50 * u(rng)});
  s.walls.Add(PlaneWall{{0, 0, 0}, {0, 0, 1}, 1}, "floor");
  ConeFrustumWall cone;
  cone.z_bottom = 0;
  cone.z_top = 10e-3;
  cone.r_bottom = 2.5e-3;  // the lattice's corner columns touch it
  cone.r_top = 2.5e-3;
  cone.material = 1;
  s.walls.Add(cone, "cone");
  ContactListBuilder builder;
  builder.Configure(false, 1, history_size, PeriodicBox{});
  s.contacts.Reset(history_size);
  builder.Build(s.particles, s.walls, 0.1e-3, SortRequest::kNo, nullptr, s.contacts);
  return s;
}

// Three evaluations in a row (the tangential history accumulates).
ForceStatistics Evaluate(ForceEvaluator& f, Scene& s) {
  const ForceInputs in{s.particles, s.contacts, s.walls, s.materials};
  f.Prepare(in);
  const std::size_t n = s.particles.size();
  const int nt = f.threads();
  for (int round = 0; round < 3; ++round) {
#pragma omp parallel num_threads(nt) if (nt > 1)
    {
      const int t = omp_get_thread_num();
      f.Compute(t, in);
      f.Reduce(s.particles, n * t / nt, n * (t + 1) / nt);
    }
  }
  return f.Statistics();
}

// Pair history, forces and torques of `s` bitwise those of `ref`.
void ExpectSameForcesAndHistory(const Scene& s, const Scene& ref) {
  EXPECT_EQ(s.contacts.pairs.history, ref.contacts.pairs.history);
  EXPECT_EQ(s.particles.fx, ref.particles.fx);
  EXPECT_EQ(s.particles.fy, ref.particles.fy);
  EXPECT_EQ(s.particles.fz, ref.particles.fz);
  EXPECT_EQ(s.particles.tx, ref.particles.tx);
  EXPECT_EQ(s.particles.ty, ref.particles.ty);
  EXPECT_EQ(s.particles.tz, ref.particles.tz);
}

class ForceEvaluatorTest : public ::testing::TestWithParam<RollingChoice> {};

TEST_P(ForceEvaluatorTest, OpenMpBackendMatchesTheReferenceLoop) {
  ForceSettings settings;
  settings.time_step = 1e-6;
  settings.gravity = {0, 0, -9.81};
  settings.rolling = GetParam();
  ReferenceForceEvaluator reference;
  reference.Configure(settings);
  Scene ref = MakeScene(reference.history_size());
  const ForceStatistics rs = Evaluate(reference, ref);
  ASSERT_GT(rs.pair_contacts, 200u);
  ASSERT_GT(rs.wall_contacts, 10u);
  for (int threads : {1, 2}) {
    settings.threads = threads;
    OpenMpForceEvaluator fast;
    fast.Configure(settings);
    ASSERT_EQ(fast.history_size(), reference.history_size());
    Scene s = MakeScene(fast.history_size());
    const ForceStatistics fs = Evaluate(fast, s);
    EXPECT_EQ(fs.pair_contacts, rs.pair_contacts);
    EXPECT_EQ(fs.wall_contacts, rs.wall_contacts);
    EXPECT_EQ(fs.max_overlap_fraction, rs.max_overlap_fraction);
    EXPECT_EQ(fs.max_overlap_particle, rs.max_overlap_particle);
    EXPECT_EQ(s.contacts.pairs.history, ref.contacts.pairs.history);
    EXPECT_EQ(s.contacts.walls.history, ref.contacts.walls.history);
    const Particles &p = s.particles, &q = ref.particles;
    double scale = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      scale = std::max(scale, Norm(q.Force(i)));
      worst = std::max(
          {worst, Norm(p.Force(i) - q.Force(i)), Norm(p.Torque(i) - q.Torque(i)) / q.radius[i]});
      if (threads == 1) {
        ASSERT_EQ(p.fx[i], q.fx[i]) << i;
        ASSERT_EQ(p.fy[i], q.fy[i]) << i;
        ASSERT_EQ(p.fz[i], q.fz[i]) << i;
        ASSERT_EQ(p.tx[i], q.tx[i]) << i;
        ASSERT_EQ(p.ty[i], q.ty[i]) << i;
        ASSERT_EQ(p.tz[i], q.tz[i]) << i;
      }
    }
    EXPECT_LT(worst, 1e-12 * scale) << threads << " threads";
  }
}

// Software prefetching (PrefetchPolicy) only moves data: forces, torques, history and statistics
// are bitwise those without it, on one and two threads. kAuto leaves it off for a system whose
// pair loop fits a last-level cache.
TEST(OpenMpForceEvaluator, PrefetchingChangesNoBit) {
  for (int threads : {1, 2}) {
    ForceSettings settings;
    settings.time_step = 1e-6;
    settings.gravity = {0, 0, -9.81};
    settings.threads = threads;
    settings.prefetch = PrefetchPolicy::kNever;
    OpenMpForceEvaluator plain;
    plain.Configure(settings);
    Scene ref = MakeScene(plain.history_size());
    const ForceStatistics rs = Evaluate(plain, ref);
    EXPECT_FALSE(rs.prefetching);
    for (PrefetchPolicy policy : {PrefetchPolicy::kAlways, PrefetchPolicy::kAuto}) {
      settings.prefetch = policy;
      OpenMpForceEvaluator fast;
      fast.Configure(settings);
      Scene s = MakeScene(fast.history_size());
      const ForceStatistics fs = Evaluate(fast, s);
      EXPECT_EQ(fs.prefetching, policy == PrefetchPolicy::kAlways);
      EXPECT_EQ(fs.pair_contacts, rs.pair_contacts);
      EXPECT_EQ(fs.max_overlap_fraction, rs.max_overlap_fraction);
      ExpectSameForcesAndHistory(s, ref);
    }
  }
}

// Simulation's adapt_threads runs the steps of a two-thread backend on one thread while that is
// faster: one thread then computes both chunks, into their own buffers, summed in the same order.
// Forces, torques, history and statistics must be bitwise those of two threads.
TEST(OpenMpForceEvaluator, FewerThreadsThanChunksChangeNoBit) {
  ForceSettings settings;
  settings.time_step = 1e-6;
  settings.gravity = {0, 0, -9.81};
  settings.threads = 2;
  OpenMpForceEvaluator two;
  two.Configure(settings);
  Scene ref = MakeScene(two.history_size());
  const ForceStatistics rs = Evaluate(two, ref);
  OpenMpForceEvaluator one;  // the same two chunks, run by one thread
  one.Configure(settings);
  Scene s = MakeScene(one.history_size());
  const ForceInputs in{s.particles, s.contacts, s.walls, s.materials};
  one.Prepare(in);
  for (int round = 0; round < 3; ++round) {
    one.Compute(0, in);  // outside a parallel region: one thread
    one.Reduce(s.particles, 0, s.particles.size());
  }
  const ForceStatistics fs = one.Statistics();
  EXPECT_EQ(fs.pair_contacts, rs.pair_contacts);
  EXPECT_EQ(fs.wall_contacts, rs.wall_contacts);
  EXPECT_EQ(fs.max_overlap_fraction, rs.max_overlap_fraction);
  EXPECT_EQ(fs.max_overlap_particle, rs.max_overlap_particle);
  ExpectSameForcesAndHistory(s, ref);
  EXPECT_EQ(s.contacts.walls.history, ref.contacts.walls.history);
}

// The kAuto rule on the bench packing's sizes (about 8 list entries per particle): 20,000
// particles stay below the 32 MiB cut (they gain nothing from prefetching), 200,000 are above.
TEST(OpenMpForceEvaluator, AutoPrefetchCut) {
  const std::size_t cut = OpenMpForceEvaluator::kPrefetchWorkingSetBytes;
  EXPECT_LT(OpenMpForceEvaluator::WorkingSet(20000, 160000, 3), cut);
  EXPECT_GT(OpenMpForceEvaluator::WorkingSet(200000, 1600000, 3), cut);
}

INSTANTIATE_TEST_SUITE_P(Rolling, ForceEvaluatorTest,
                         ::testing::Values(RollingChoice::kNone, RollingChoice::kElasticPlastic));

}  // namespace
}  // namespace silo::dem
