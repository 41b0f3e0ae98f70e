// Options and input validation: defaults are valid, and bad input gives a clear error naming the
// field, its value and the rule.
#include <gtest/gtest.h>

#include "dem_test_util.hpp"
#include "silo/dem/benchmark_scene.hpp"
#include "silo/dem/contact_curve.hpp"
#include "silo/dem/insertion.hpp"

namespace silo::dem {
namespace {

using testing::MakeMaterial;
using testing::MakePair;

TEST(Validation, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(Material{}.IsValid(&error)) << error;
  EXPECT_TRUE(PairProperties{}.IsValid(&error)) << error;
  EXPECT_TRUE(SimulationOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(WatchdogOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(RemovalOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(FluidOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(InsertionOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(InsertionRegion{}.IsValid(&error)) << error;
  EXPECT_TRUE(ContactCurveOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(BenchmarkOptions{}.IsValid(&error)) << error;
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Validation, BadMaterialsAndPairs) {
  std::string error;
  Material m;
  m.poisson_ratio = 0.5;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_NE(error.find("poisson_ratio = 0.5"), std::string::npos) << error;
  m.poisson_ratio = 0.3;
  m.youngs_modulus = -1;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_NE(error.find("youngs_modulus"), std::string::npos);
  for (double e : {0.0, -0.1, 1.01}) {
    PairProperties p;
    p.restitution = e;
    EXPECT_FALSE(p.IsValid(&error));
    EXPECT_NE(error.find("restitution"), std::string::npos);
    EXPECT_NE(error.find("(0, 1]"), std::string::npos);
  }
  MaterialTable t;
  t.Add(MakeMaterial(5e7, 0.6, 2500));
  const std::string msg = MessageOf([&] { t.Finalize(); });
  EXPECT_NE(msg.find("poisson_ratio = 0.6"), std::string::npos) << msg;
}

TEST(Validation, NegativeRadiusIsRejected) {
  Particles p;
  const std::string msg = MessageOf([&] { p.Add({0, 0, 0}, -1e-3, 2500, 0); });
  EXPECT_NE(msg.find("radius"), std::string::npos) << msg;
  EXPECT_NE(msg.find("must be > 0"), std::string::npos) << msg;
  EXPECT_TRUE(p.empty());
}

TEST(Validation, OverlappingInitialParticles) {
  auto build = [](bool allow) {
    MaterialTable t;
    t.Add(MakeMaterial(5e7, 0.3, 2500), MakePair(0.5, 0.5));
    SimulationOptions o;
    o.allow_initial_overlap = allow;
    Simulation sim(std::move(t), o);
    sim.particles().Add({0, 0, 0}, 1e-3, 2500, 0);
    sim.particles().Add({1.95e-3, 0, 0}, 1e-3, 2500, 0);  // 2.5 % overlap
    sim.Initialize();
  };
  const std::string msg = MessageOf([&] { build(false); });
  EXPECT_NE(msg.find("initial particles 0 and 1 overlap"), std::string::npos) << msg;
  EXPECT_EQ(MessageOf([&] { build(true); }), "");
}

TEST(Validation, TimeStepWarnsAndRefuses) {
  auto build = [](double fraction, bool force) {
    MaterialTable t;
    t.Add(MakeMaterial(5e7, 0.3, 2500), MakePair(0.5, 0.5));
    const double bound = RayleighTime(1e-3, MakeMaterial(5e7, 0.3, 2500));
    SimulationOptions o;
    o.time_step = fraction * bound;
    o.force_time_step = force;
    o.max_expected_speed = 1e-6;  // Rayleigh bound governs
    auto sim = std::make_unique<Simulation>(std::move(t), o);
    sim->particles().Add({0, 0, 0}, 1e-3, 2500, 0);
    sim->Initialize();
    return sim;
  };
  EXPECT_TRUE(build(0.1, false)->time_step_report().warnings.empty());
  const auto warned = build(0.5, false);
  ASSERT_EQ(warned->time_step_report().warnings.size(), 1u);
  EXPECT_NE(warned->time_step_report().warnings[0].find("50.0 %"), std::string::npos);
  const std::string msg = MessageOf([&] { build(1.5, false); });
  EXPECT_NE(msg.find("150.0 % of the stability bound"), std::string::npos) << msg;
  EXPECT_NO_THROW(build(1.5, true));
  // The report carries the derived quantities a scene echoes.
  const auto& r = warned->time_step_report();
  EXPECT_NEAR(r.rayleigh_time, RayleighTime(1e-3, MakeMaterial(5e7, 0.3, 2500)), 1e-20);
  EXPECT_GT(r.hertz_time, r.rayleigh_time);
  EXPECT_GT(r.impact_stiffness, 0.0);
}

TEST(Validation, BadOptionsNameTheField) {
  std::string error;
  SimulationOptions o;
  o.time_step = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("time_step = 0"), std::string::npos);
  o = {};
  o.watchdog.max_overlap_fraction = 2;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("watchdog.max_overlap_fraction"), std::string::npos);
  o = {};
  o.fluid.viscosity = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("fluid.viscosity"), std::string::npos);
  // The bench's skin: positive and at most a diameter (a larger one only lengthens the lists).
  BenchmarkOptions b;
  for (double skin : {0.0, -1e-4, 1.5e-3}) {
    b.skin = skin;
    EXPECT_FALSE(b.IsValid(&error)) << skin;
    EXPECT_NE(error.find("skin"), std::string::npos) << error;
  }
  b.skin = b.diameter;
  EXPECT_TRUE(b.IsValid(&error)) << error;
  Walls w;
  w.Add(DiscWall{{0, 0, 0}, {0, 0, 1}, 1e-3, 2e-3}, "plate");
  EXPECT_NE(MessageOf([&] { w.Validate(); }).find("wall 'plate'"), std::string::npos);
}

}  // namespace
}  // namespace silo::dem
