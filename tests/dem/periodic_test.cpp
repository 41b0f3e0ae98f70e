// Periodic boundaries (periodic.hpp): the minimum image in the pair loop, the wrapping cell list
// against the brute-force reference, conservation, checkpoints across wraps, insertion with
// images, the removal box, and the rule on the box length.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "dem_test_util.hpp"
#include "silo/dem/insertion.hpp"

namespace silo::dem {
namespace {

using testing::MakeMaterial;
using testing::MakePair;

// Dyadic lengths, so that the coordinates and their differences (with and without a shift by
// the box length) are exact in binary: the straddling and the shifted pair then have the same
// separation to the last bit.
constexpr double kL = 0.0078125;      // 2^-7 m: periodic box length along y
constexpr double kR = 0.00048828125;  // 2^-11 m: radius

PeriodicOptions PeriodicY(double lo, double hi) {
  PeriodicOptions p;
  p.y = {true, lo, hi};
  return p;
}

MaterialTable CohesiveTable() {
  PairProperties pp = MakePair(0.5, 0.5, 2e5);
  pp.rolling_friction = 0.1;
  MaterialTable t;
  t.Add(MakeMaterial(5e7, 0.3, 2500), pp);
  return t;
}

// Two spheres touching along y (overlap 2^-20 m), approaching at 0.02 m/s with relative sliding
// and spin, so that elastic, damping, friction, cohesion and rolling resistance all act, with a
// common drift of -0.3 m/s along y that carries sphere i through the boundary at y = lo.
Simulation Pair(double yi, double yj, bool periodic) {
  SimulationOptions o = testing::NoGravity(1e-6);
  o.rolling = RollingChoice::kElasticPlastic;
  o.skin = 4e-6;                   // rebuilt (and wrapped) every ~7 steps
  o.allow_initial_overlap = true;  // they start in contact (the check itself sees the image)
  if (periodic) o.periodic = PeriodicY(0.0, kL);
  Simulation sim(CohesiveTable(), o);
  sim.particles().Add({0.0, yi, 0.0}, kR, 2500, 0, {0.02, -0.3, 0.01}, {30, 0, -20});
  sim.particles().Add({0.0, yj, 0.0}, kR, 2500, 0, {-0.01, -0.28, 0.0}, {0, 10, 40});
  sim.Initialize();
  return sim;
}

// Forces and torques of `a` and `b` by persistent id: the largest difference relative to the
// largest force (torque) [-].
double Mismatch(const Simulation& a, const Simulation& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    const std::size_t j = b.particles().id[0] == a.particles().id[i] ? 0 : 1;
    const Vec3 f = a.particles().Force(i), g = b.particles().Force(j);
    const Vec3 t{a.particles().tx[i], a.particles().ty[i], a.particles().tz[i]};
    const Vec3 u{b.particles().tx[j], b.particles().ty[j], b.particles().tz[j]};
    worst = std::max({worst, Norm(f - g) / Norm(f), Norm(t - u) / Norm(t)});
  }
  return worst;
}

// A pair across the boundary (i just above lo, j just below hi) and the same pair moved inside
// the box by half its length (periodic and, as the plain-geometry oracle, not periodic): the
// separation is the same to the last bit, so forces and torques agree to 1e-15 relative at the
// first evaluation (they are in fact equal). After 50 steps (of a ~100-step collision) i has
// drifted through lo and been wrapped to the top; positions then differ by the rounding of
// y + v dt at different magnitudes (~1e-18 m a step against an overlap of ~1e-6 m), which the
// contact accumulates: 1e-9 relative on forces and torques, the same contacts.
TEST(Periodic, PairAcrossTheBoundaryMatchesThePairInside) {
  const double yi = 0.00000762939453125;              // 2^-17 above lo = 0
  const double dy = 2 * kR - 0.00000095367431640625;  // 2R - 2^-20: touching
  const double yj = yi + kL - dy;                     // j's image below i, exactly
  Simulation straddling = Pair(yi, yj, true);
  Simulation inside = Pair(yi + 0.5 * kL, yj - 0.5 * kL, true);
  Simulation bounded = Pair(yi + 0.5 * kL, yj - 0.5 * kL, false);
  ASSERT_EQ(straddling.statistics().pair_contacts, 1u);
  EXPECT_LE(Mismatch(straddling, inside), 1e-15);
  EXPECT_LE(Mismatch(straddling, bounded), 1e-15);
  for (Simulation* s : {&straddling, &inside, &bounded}) s->Step(50);
  ASSERT_EQ(straddling.statistics().pair_contacts, 1u);
  ASSERT_EQ(bounded.statistics().pair_contacts, 1u);
  std::printf("[oracle] after 50 steps: mismatch %.3g (periodic inside), %.3g (bounded)\n",
              Mismatch(straddling, inside), Mismatch(straddling, bounded));
  EXPECT_LE(Mismatch(straddling, inside), 1e-9);
  EXPECT_LE(Mismatch(straddling, bounded), 1e-9);
  EXPECT_EQ(straddling.TouchingContacts(), bounded.TouchingContacts());
  EXPECT_GT(straddling.statistics().rebuilds, 5);
  // i really crossed lo and was wrapped to the top of the box.
  EXPECT_GT(straddling.particles().y[straddling.particles().id[0] == 0 ? 0 : 1], 0.5 * kL);
}

// A dense, cohesive, frictional packing in a slot (floor and two vertical strips, periodic
// along y, depth 6 d) settling under gravity: the fast path (wrapping cell list, Verlet lists
// with skin, sorting every rebuild, 1 and 2 threads) against the brute-force reference (minimum
// image over all pairs, no skin, every step). Summation order differs, so positions agree to
// round-off that the dynamics amplifies slowly: 1e-12 m after 300 steps (positions are compared
// as minimum images: the paths wrap at different steps), identical contact sets.
Simulation SlotPacking(ForceBackend backend, int threads) {
  const Material m = MakeMaterial(5e7, 0.3, 2500);
  MaterialTable t = testing::MakeTable(m, MakeMaterial(7e7, 0.25, 7800), MakePair(0.6, 0.5, 3e5),
                                       MakePair(0.5, 0.3, 1e5));
  SimulationOptions o;
  o.time_step = 2e-6;
  o.backend = backend;
  o.threads = threads;
  o.sort_interval = 1;
  o.skin = 0.05e-3;  // rebuilt every ~20 steps
  o.allow_initial_overlap = true;
  const double a = 0.8e-3, depth = 6 * a;
  o.periodic = PeriodicY(0.0, depth);
  Simulation sim(std::move(t), o);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = -4; i <= 4; ++i)
        sim.particles().Add({i * a, (j + 0.5) * a, 0.42e-3 + k * a},
                            0.4e-3 * (1.0 + 0.025 * u(rng)), 2500, 0,
                            {0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)});
  sim.walls().Add(PlaneWall{{0, 0, 0}, {0, 0, 1}, 1}, "floor");
  for (double side : {-1.0, 1.0}) {
    PlaneStripWall wall;
    wall.origin = {side * (4 * a + 0.43e-3), 0, 0};
    wall.direction = {0, 0, 1};
    wall.length = 0.02;
    wall.material = 1;
    sim.walls().Add(wall, side < 0 ? "left" : "right");
  }
  sim.Initialize();
  return sim;
}

TEST(Periodic, VerletListMatchesBruteForceInADenseCohesivePacking) {
  Simulation ref = SlotPacking(ForceBackend::kBruteForce, 1);
  Simulation fast1 = SlotPacking(ForceBackend::kVerletList, 1);
  Simulation fast2 = SlotPacking(ForceBackend::kVerletList, 2);
  const PeriodicBox box(ref.options().periodic);
  std::size_t across = 0;  // contacts whose partners lie on both sides of the boundary
  for (int round = 0; round < 3; ++round) {
    for (Simulation* s : {&ref, &fast1, &fast2}) s->Step(round == 0 ? 0 : 150);
    EXPECT_EQ(ref.TouchingContacts(), fast1.TouchingContacts());
    EXPECT_EQ(ref.TouchingContacts(), fast2.TouchingContacts());
    double worst = 0.0;
    for (const Simulation* fast : {&fast1, &fast2}) {
      std::vector<std::size_t> index(fast->particles().next_id, 0);
      for (std::size_t i = 0; i < fast->particles().size(); ++i) index[fast->particles().id[i]] = i;
      for (std::size_t i = 0; i < ref.particles().size(); ++i) {
        const Vec3 d =
            ref.particles().Position(i) - fast->particles().Position(index[ref.particles().id[i]]);
        worst = std::max(worst, Norm(box.Image(d)));
      }
    }
    EXPECT_LT(worst, 1e-12);
    const auto& p = ref.particles();
    across = 0;
    for (const auto& c : ref.TouchingContacts()) {
      if (c[1] >= 0xFFFF0000u) continue;
      std::size_t i = 0, j = 0;
      for (std::size_t k = 0; k < p.size(); ++k) {
        if (p.id[k] == c[0]) i = k;
        if (p.id[k] == c[1]) j = k;
      }
      if (std::abs(p.y[i] - p.y[j]) > 0.5 * box.length[1]) ++across;
    }
    std::printf(
        "[oracle] step %lld: %zu contacts (%zu across the boundary), max position difference %.3g "
        "m\n",
        static_cast<long long>(ref.step()), ref.TouchingContacts().size(), across, worst);
  }
  EXPECT_GT(across, 10u);
  EXPECT_GT(fast1.statistics().rebuilds, 3);
  EXPECT_GT(ref.statistics().wall_contacts, 10u);
}

// An isolated cohesive, frictional cluster with rolling resistance colliding with its own
// periodic images along y (the box is shorter than the cluster): contact forces are equal and
// opposite whatever the image, so linear momentum is conserved to round-off, 1e-10 of sum m |v|
// over 3000 steps, on 1 and 2 threads. (Angular momentum is not conserved by periodic images.)
TEST(Periodic, LinearMomentumIsConserved) {
  for (int threads : {1, 2}) {
    SimulationOptions o = testing::NoGravity(1e-6);
    o.rolling = RollingChoice::kElasticPlastic;
    o.threads = threads;
    o.max_expected_speed = 0.5;
    o.periodic = PeriodicY(-3.3e-3, 3.3e-3);  // six spacings: images as close as neighbours
    Simulation sim(CohesiveTable(), o);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    const double R = 0.5e-3;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 6; ++j)
        for (int k = 0; k < 4; ++k) {
          const Vec3 x{(i - 2) * 2.2 * R, (j - 2.5) * 2.2 * R, (k - 1.5) * 2.2 * R};
          sim.particles().Add(x, R * (0.9 + 0.1 * u(rng)), 2500, 0,
                              Vec3{-100.0 * x.x, 0.3 * u(rng), -100.0 * x.z} +
                                  Vec3{0.05 * u(rng), 0.05 * u(rng), 0},
                              {100 * u(rng), 100 * u(rng), 100 * u(rng)});
        }
    sim.Initialize();
    const Vec3 p0 = sim.particles().LinearMomentum();
    double scale = 0.0;
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      scale += sim.particles().mass[i] * Norm(sim.particles().Velocity(i));
    sim.Step(3000);
    EXPECT_GT(sim.statistics().pair_contacts, 20u);
    const double err = Norm(sim.particles().LinearMomentum() - p0) / scale;
    std::printf("[oracle] threads %d: |dP|/scale %.3g, contacts %zu\n", threads, err,
                sim.statistics().pair_contacts);
    EXPECT_LT(err, 1e-10);
  }
}

// A gas of cohesive spheres drifting along y at 2 m/s through the periodic boundary, on a
// floor: saved at step 300, serialised, restored into a new Simulation and continued for 600
// steps it is bit-identical to the uninterrupted run (2 threads, sorting at every rebuild):
// exact comparison. Particles wrap before and after the checkpoint.
Simulation DriftingGas() {
  SimulationOptions o;
  o.time_step = 2e-6;
  o.threads = 2;
  o.sort_interval = 1;
  o.max_expected_speed = 3.0;
  o.periodic = PeriodicY(0.0, 6e-3);
  Simulation sim(CohesiveTable(), o);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 3; ++k)
        sim.particles().Add({i * 1.1e-3, (j + 0.5) * 1.2e-3, 0.5e-3 + k * 1.05e-3}, 0.5e-3, 2500, 0,
                            {0.2 * u(rng), 2.0 + 0.2 * u(rng), 0.2 * u(rng)});
  sim.walls().Add(PlaneWall{{0, 0, 0}, {0, 0, 1}, 0}, "floor");
  sim.Initialize();
  return sim;
}

TEST(Periodic, CheckpointRestoreIsBitIdenticalAcrossWraps) {
  Simulation a = DriftingGas();
  const auto y0 = a.particles().y;
  a.Step(300);
  CheckpointFile file;
  a.SaveState(file);
  const CheckpointFile copy = CheckpointFile::Deserialize(file.Serialize(), "test");
  a.Step(600);
  Simulation b = DriftingGas();
  b.RestoreState(copy);
  b.Step(600);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  EXPECT_EQ(a.statistics().rebuilds, b.statistics().rebuilds);
  std::size_t wrapped = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    ASSERT_EQ(a.particles().id[i], b.particles().id[i]);
    ASSERT_EQ(a.particles().y[i], b.particles().y[i]);
    ASSERT_EQ(a.particles().vx[i], b.particles().vx[i]);
    ASSERT_EQ(a.particles().wz[i], b.particles().wz[i]);
    if (a.particles().y[i] < y0[a.particles().id[i]]) ++wrapped;  // drifted +y, now lower
  }
  EXPECT_GT(wrapped, 5u);
  // Restoring into a setup without (or with other) periodic boundaries is refused.
  SimulationOptions o;
  o.time_step = 2e-6;
  Simulation bounded(CohesiveTable(), o);
  bounded.particles().Add({0, 0, 1e-3}, 0.5e-3, 2500, 0);
  bounded.walls().Add(PlaneWall{{0, 0, 0}, {0, 0, 1}, 0}, "floor");
  bounded.Initialize();
  EXPECT_THROW(bounded.RestoreState(copy), Error);
}

// Insertion into a periodic box region: no sphere overlaps another or its periodic image, and
// along y the centres fill [lo, hi) without a wall gap (spheres cross the boundary).
TEST(Periodic, InsertionRespectsImages) {
  Particles p;
  InsertionRegion box;
  box.lo = {0, 0, 0};
  box.hi = {4e-3, 3e-3, 6e-3};
  InsertionOptions o;
  o.count = 25;
  o.radius_min = o.radius_max = 0.5e-3;
  o.periodic = PeriodicY(0.0, 3e-3);
  const InsertionResult r = InsertParticles(p, box, o);
  EXPECT_EQ(r.inserted, 25u);
  const PeriodicBox image(o.periodic);
  std::size_t straddling = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.y[i], 0.0);
    EXPECT_LT(p.y[i], 3e-3);
    if (p.y[i] < 0.5e-3 || p.y[i] > 2.5e-3) ++straddling;
    for (std::size_t j = i + 1; j < p.size(); ++j)
      EXPECT_GE(Norm(image.Image(p.Position(i) - p.Position(j))), 1e-3 - 1e-15) << i << " " << j;
  }
  EXPECT_GT(straddling, 0u);
  InsertionRegion frustum;
  frustum.shape = InsertionRegion::Shape::kFrustum;
  EXPECT_THROW(InsertParticles(p, frustum, o), InvalidParameters);
}

// The removal box ignores a periodic axis: a particle far outside it in y stays, one below it
// in z is removed.
TEST(Periodic, RemovalBoxIgnoresThePeriodicAxis) {
  SimulationOptions o = testing::NoGravity(1e-6);
  o.periodic = PeriodicY(0.0, 0.01);
  o.removal.enabled = true;
  o.removal.lo = {-1, 0.004, 0};
  o.removal.hi = {1, 0.006, 1};
  o.removal.check_interval = 1;
  Simulation sim(CohesiveTable(), o);
  sim.particles().Add({0, 0.001, 0.01}, 0.5e-3, 2500, 0);
  sim.particles().Add({0.005, 0.009, -0.01}, 0.5e-3, 2500, 0);
  sim.Initialize();
  sim.Step(1);
  EXPECT_EQ(sim.particles().size(), 1u);
  EXPECT_EQ(sim.statistics().removed_particles, 1);
}

// The box must exceed 2 x (largest diameter + skin) and hold three cells; the message names the
// axis, the length, the diameter, the skin and the rule. hi <= lo is an invalid option.
TEST(Periodic, TooShortBoxIsRejected) {
  auto initialise = [](double length) {
    SimulationOptions o = testing::NoGravity(1e-6);
    o.skin = 0.25e-3;
    o.periodic = PeriodicY(0.0, length);
    Simulation sim(CohesiveTable(), o);
    sim.particles().Add({0, 0.5e-3, 0}, 0.5e-3, 2500, 0);
    sim.Initialize();
  };
  try {
    initialise(2.4e-3);
    FAIL() << "no error";
  } catch (const InvalidParameters& e) {
    const std::string m = e.what();
    for (const char* s : {"periodic.y", "0.0024", "0.001", "0.00025", "2 x (largest diameter"})
      EXPECT_NE(m.find(s), std::string::npos) << s << " in: " << m;
  }
  try {
    initialise(3.6e-3);  // > 2 x 1.25 mm but < 3 x 1.25 mm: fewer than three cells
    FAIL() << "no error";
  } catch (const InvalidParameters& e) {
    EXPECT_NE(std::string(e.what()).find("at least 3 cells"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(initialise(3.8e-3));
  SimulationOptions o;
  o.periodic = PeriodicY(1.0, 1.0);
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("periodic.y.hi"), std::string::npos) << error;
}

}  // namespace
}  // namespace silo::dem
