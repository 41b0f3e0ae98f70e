// Walls (geometry of each primitive, the outlet plug), insertion, removal with mass accounting,
// the stability watchdog with its last-good-state dump, and the contact curve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "dem_test_util.hpp"
#include "silo/core/csv.hpp"
#include "silo/dem/contact_curve.hpp"
#include "silo/dem/insertion.hpp"

namespace silo::dem {
namespace {

using testing::MakeMaterial;
using testing::MakePair;

// Closest-point geometry is exact algebra: tolerance 1e-12 m.
TEST(Walls, PlaneDiscAndConeGeometry) {
  const PlaneWall plane{{0, 0, 1}, {0, 0, 1}, 0};
  auto q = plane.Query({0.3, 0.2, 1.4}, 0.5);
  ASSERT_TRUE(q.near);
  EXPECT_NEAR(q.distance, 0.4, 1e-12);
  EXPECT_FALSE(plane.Query({0, 0, 1.6}, 0.5).near);

  DiscWall disc{{0, 0, 0}, {0, 0, 1}, 1.0, 0.2, true, true, 0};
  q = disc.Query({0.5, 0, 0.1}, 0.3);  // over the face
  ASSERT_TRUE(q.near);
  EXPECT_NEAR(q.distance, 0.1, 1e-12);
  EXPECT_NEAR(q.normal.z, 1.0, 1e-12);
  q = disc.Query({1.1, 0, 0.1}, 0.3);  // beyond the outer rim: edge contact
  ASSERT_TRUE(q.near);
  EXPECT_NEAR(q.distance, std::hypot(0.1, 0.1), 1e-12);
  EXPECT_NEAR(q.normal.x, std::sqrt(0.5), 1e-12);
  q = disc.Query({0.1, 0, -0.05}, 0.3);  // over the hole, below: the hole's rim
  ASSERT_TRUE(q.near);
  EXPECT_NEAR(q.distance, std::hypot(0.1, 0.05), 1e-12);
  disc.inner_edge = false;
  EXPECT_FALSE(disc.Query({0.1, 0, -0.05}, 0.3).near);

  const double theta = 0.3;  // half-angle
  ConeFrustumWall cone;
  cone.z_bottom = 0;
  cone.z_top = 1;
  cone.r_bottom = 0.1;
  cone.r_top = 0.1 + std::tan(theta);
  const Vec3 p{0.2, 0, 0.5};  // inside, wall radius there 0.1 + 0.5 tan(theta)
  q = cone.Query(p, 1.0);
  ASSERT_TRUE(q.near);
  EXPECT_NEAR(q.distance, (0.1 + 0.5 * std::tan(theta) - 0.2) * std::cos(theta), 1e-12);
  EXPECT_NEAR(q.normal.x, -std::cos(theta), 1e-12);  // points inward, towards the axis
  EXPECT_NEAR(q.normal.z, std::sin(theta), 1e-12);
  // Below the outlet, just outside the rim circle: the outlet edge.
  const Vec3 below{0.0, 0.13, -0.04};
  q = cone.Query(below, 0.1);
  ASSERT_TRUE(q.near);
  EXPECT_NEAR(q.distance, std::hypot(0.03, 0.04), 1e-12);
  cone.bottom_edge = false;
  EXPECT_FALSE(cone.Query(below, 0.1).near);
}

// The removal tests' spheres (E 5e7 Pa, density 2500 kg/m^3, no cohesion, dt 2e-6 s) in a
// simulation that removes what leaves [lo, hi] (check_interval in steps).
const Material kRemovalMaterial = MakeMaterial(5e7, 0.3, 2500);
Simulation RemovalSimulation(const Vec3& lo, const Vec3& hi, int check_interval) {
  const Material& m = kRemovalMaterial;
  SimulationOptions o;
  o.time_step = 2e-6;
  o.cohesion = CohesionChoice::kNone;
  o.removal.enabled = true;
  o.removal.lo = lo;
  o.removal.hi = hi;
  o.removal.check_interval = check_interval;
  return Simulation(testing::MakeTable(m, m, MakePair(0.5, 0.3), MakePair(0.5, 0.3)), o);
}

// The outlet plug: spheres resting on the plug stay; once the outlet is opened they fall
// through the outlet and are removed below it with their mass accounted to the particle.
TEST(Walls, OutletPlugAndRemovalAccounting) {
  Simulation sim = RemovalSimulation({-0.02, -0.02, -0.005}, {0.02, 0.02, 0.05}, 50);
  ConeFrustumWall cone;
  cone.z_bottom = 0;
  cone.z_top = 0.02;
  cone.r_bottom = 3e-3;
  cone.r_top = 3e-3 + 0.02 * 0.5;
  cone.bottom_edge = false;
  cone.material = 1;
  const std::size_t cone_index = sim.walls().Add(cone, "cone");
  const std::size_t plug_index =
      sim.walls().Add(DiscWall{{0, 0, 0}, {0, 0, 1}, 5e-3, 0, false, false, 1}, "plug");
  InsertionRegion region;
  region.shape = InsertionRegion::Shape::kFrustum;
  region.z_bottom = 0.5e-3;
  region.z_top = 0.015;
  region.r_bottom = 3e-3 + 0.5e-3 * 0.5;
  region.r_top = 3e-3 + 0.015 * 0.5;
  InsertionOptions ins;
  ins.count = 150;
  ins.radius_min = ins.radius_max = 0.5e-3;
  ins.seed = 5;
  const InsertionResult inserted = InsertParticles(sim.particles(), region, ins);
  ASSERT_EQ(inserted.inserted, 150u);
  sim.Initialize();
  sim.Step(15000);  // 30 ms: settled on the plug
  EXPECT_EQ(sim.statistics().removed_particles, 0);
  double min_z = 1.0;
  for (double z : sim.particles().z) min_z = std::min(min_z, z);
  EXPECT_GT(min_z, 0.0);
  sim.walls().OpenOutlet({plug_index, {cone_index}});
  EXPECT_FALSE(sim.walls()[plug_index].active);
  sim.Step(40000);  // 80 ms of discharge
  const auto& st = sim.statistics();
  std::printf("[oracle] discharged %lld of 150 particles in 80 ms\n",
              static_cast<long long>(st.removed_particles));
  EXPECT_GT(st.removed_particles, 20);
  EXPECT_EQ(static_cast<std::size_t>(st.removed_particles) + sim.particles().size(), 150u);
  EXPECT_NEAR(st.removed_mass + sim.particles().TotalMass(), inserted.mass, 1e-12 * inserted.mass);
}

// A particle that has left the removal box goes with the next list build, which its fall brings
// (skin 0.25 d: after 1.25e-4 m, 5 ms from rest), long before the check_interval, which is only
// the latest; until that build it stays. Before, it stayed until the next multiple of
// check_interval steps, which forced a build of its own.
TEST(Walls, AnEscapedParticleLeavesAtTheNextListBuild) {
  Simulation sim = RemovalSimulation({-0.02, -0.02, 0.0}, {0.02, 0.02, 0.05}, 1000000);
  const double density = kRemovalMaterial.density;
  sim.particles().Add({0, 0, -1e-3}, 0.5e-3, density, 0);  // below the box, at rest
  sim.particles().Add({0, 0, 0.01}, 0.5e-3, density, 0);   // inside, falling too
  const double total = sim.particles().TotalMass();
  sim.Initialize();
  const std::int64_t builds = sim.statistics().rebuilds;
  sim.Step(100);  // 0.5 g t^2 = 2e-7 m: no build yet, and the particle stays
  EXPECT_EQ(sim.statistics().rebuilds, builds);
  EXPECT_EQ(sim.statistics().removed_particles, 0);
  EXPECT_EQ(sim.particles().size(), 2u);
  std::int64_t steps = 100;
  while (sim.statistics().rebuilds == builds && steps < 4000) {
    sim.Step(1);
    ++steps;
  }
  EXPECT_GT(steps, 2000);  // the fall of 1.25e-4 m takes 2500 steps
  EXPECT_LT(steps, 4000);
  EXPECT_EQ(sim.statistics().removed_particles, 1);
  ASSERT_EQ(sim.particles().size(), 1u);
  EXPECT_GT(sim.particles().z[0], 0.0);  // the one left is the one inside
  EXPECT_NEAR(sim.statistics().removed_mass + sim.particles().TotalMass(), total, 1e-15 * total);
}

// Insertion places spheres without overlap, fully inside the region, reproducibly per seed.
TEST(Insertion, NoOverlapInsideRegionAndSeeded) {
  InsertionRegion box;
  box.lo = {0, 0, 0};
  box.hi = {0.01, 0.01, 0.01};
  InsertionOptions o;
  o.count = 300;
  o.radius_min = 0.3e-3;
  o.radius_max = 0.6e-3;
  o.clearance = 1e-5;
  Particles a, b;
  EXPECT_EQ(InsertParticles(a, box, o).inserted, 300u);
  EXPECT_EQ(InsertParticles(b, box, o).inserted, 300u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.x[i], b.x[i]);
    EXPECT_GE(a.x[i] - a.radius[i], 0.0);
    EXPECT_LE(a.z[i] + a.radius[i], 0.01);
    for (std::size_t j = 0; j < i; ++j)
      ASSERT_GE(Norm(a.Position(i) - a.Position(j)) - a.radius[i] - a.radius[j], 1e-5 - 1e-15);
  }
  // A second call respects the particles already there, and a full region gives fewer.
  o.count = 100000;
  o.max_attempts = 50;
  const auto more = InsertParticles(a, box, o);
  EXPECT_LT(more.inserted, more.requested);
  for (std::size_t i = 300; i < a.size(); i += 7)
    for (std::size_t j = 0; j < a.size(); ++j)
      if (j != i) {
        ASSERT_GE(Norm(a.Position(i) - a.Position(j)) - a.radius[i] - a.radius[j], 0.0);
      }
}

// The watchdog stops a run whose step is far too large (forced past the refusal) with a
// StabilityError naming the step and the particle, and leaves the last good state on disk.
TEST(Watchdog, StopsUnstableRunAndDumpsLastGoodState) {
  const Material m = MakeMaterial(5e7, 0.3, 2500);
  MaterialTable t = testing::MakeTable(m, m, MakePair(0.9, 0.5), MakePair(0.9, 0.5));
  SimulationOptions o;
  const double dt_r = RayleighTime(0.5e-3, m);
  o.time_step = 3.0 * dt_r;
  o.force_time_step = true;
  o.watchdog.snapshot_interval = 5;
  const std::string dump = std::filesystem::temp_directory_path() / "silo_dem_watchdog_test.csv";
  std::filesystem::remove(dump);
  o.watchdog.failure_dump_path = dump;
  Simulation sim(std::move(t), o);
  sim.walls().Add(PlaneWall{{0, 0, 0}, {0, 0, 1}, 1});
  for (int i = 0; i < 10; ++i)
    sim.particles().Add({i * 1.2e-3, 0, 0.6e-3}, 0.5e-3, 2500, 0, {0, 0, -1.0});
  sim.Initialize();
  ASSERT_FALSE(sim.time_step_report().warnings.empty());
  try {
    sim.Step(100000);
    FAIL() << "the watchdog did not fire";
  } catch (const StabilityError& e) {
    const std::string msg = e.what();
    std::printf("[oracle] %s\n", msg.c_str());
    EXPECT_NE(msg.find("step " + std::to_string(e.step())), std::string::npos);
    EXPECT_NE(msg.find("Likely cause"), std::string::npos);
    EXPECT_NE(msg.find(dump), std::string::npos);
    EXPECT_LT(e.particle_id(), 10u);
    const CsvTable table = CsvTable::Read(dump);
    EXPECT_EQ(table.rows.size(), 10u);
    EXPECT_EQ(table.columns.front(), "id");
  }
}

// The contact curve: at zero speed the loading branch is Hertz minus k A exactly; loading and
// unloading differ by the damping (positive while loading); more cohesion, less force.
TEST(ContactCurve, BranchesAndCohesionOrdering) {
  ContactCurveOptions o;
  o.material = MakeMaterial(3e9, 0.41, 1190);
  o.points = 50;
  const auto curve = ComputeContactCurve(o);
  ASSERT_EQ(curve.size(), 3u * 2u * 50u);
  for (const auto& p : curve) {
    EXPECT_NEAR(p.normal_force, p.elastic_force + p.damping_force - p.cohesion_force,
                1e-9 * p.elastic_force);
    EXPECT_EQ(p.damping_force > 0.0, p.branch == 0);
  }
  // Same overlap, increasing k: decreasing force.
  EXPECT_GT(curve[49].normal_force, curve[100 + 49].normal_force);
  EXPECT_GT(curve[100 + 49].normal_force, curve[200 + 49].normal_force);
  o.speed = 0.0;
  for (const auto& p : ComputeContactCurve(o)) EXPECT_EQ(p.damping_force, 0.0);
}

// With the watchdog off, a position that turns NaN still stops the run (Step's displacement check
// forces a rebuild, which refuses non-finite positions) instead of continuing with NaN.
TEST(Watchdog, NanPositionStopsRunWithoutWatchdog) {
  const Material m = MakeMaterial(5e7, 0.3, 2500);
  for (int threads : {1, 2})
    for (std::size_t bad : {std::size_t{0}, std::size_t{4}, std::size_t{9}}) {
      MaterialTable t = testing::MakeTable(m, m, MakePair(0.9, 0.5), MakePair(0.9, 0.5));
      SimulationOptions o;
      o.time_step = 0.1 * RayleighTime(0.5e-3, m);
      o.watchdog.enabled = false;
      o.threads = threads;
      Simulation sim(std::move(t), o);
      for (int i = 0; i < 10; ++i) sim.particles().Add({i * 1.2e-3, 0, 0}, 0.5e-3, 2500, 0, {});
      sim.Initialize();
      sim.Step(3);
      sim.particles().vx[bad] = std::numeric_limits<double>::quiet_NaN();
      try {
        sim.Step(3);
        ADD_FAILURE() << "a NaN position went on, threads " << threads << ", particle " << bad;
      } catch (const StabilityError& e) {
        EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos) << e.what();
      }
    }
}

}  // namespace
}  // namespace silo::dem
