// Outlet meters on prescribed particle motions with known answers.
#include "silo/analysis/outlet_meter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "particle_arrays.hpp"
#include "silo/core/error.hpp"

namespace silo::analysis {
namespace {

using testing::ParticleArrays;

TEST(OutletMeter, SphereSliceVolumesAreExact) {
  const double R = 1e-3, V = 4.0 / 3.0 * std::numbers::pi * R * R * R;
  EXPECT_NEAR(SphereVolumeBetweenPlanes(0.0, R, -1.0, 1.0), V, 1e-22);
  EXPECT_NEAR(SphereVolumeBetweenPlanes(0.0, R, 0.0, 1.0), V / 2, 1e-22);
  EXPECT_NEAR(SphereVolumeBetweenPlanes(0.0, R, 2 * R, 3 * R), 0.0, 1e-30);
  // A cap of height R/2: pi h^2 (3R - h)/3.
  EXPECT_NEAR(SphereVolumeBetweenPlanes(0.0, R, R / 2, 5 * R),
              std::numbers::pi * R * R / 4 * 2.5 * R / 3, 1e-22);
}

TEST(OutletMeter, ZoneVelocityAndSolidFraction) {
  OutletZone zone{0.0, 0.01, 1e-3};
  ParticleArrays p;
  const double r = 0.25e-3;
  p.Add(0.0, 0.0, 0.5e-3, 0, 0, -0.4, r, 1.0);    // in zone, fully inside the slab
  p.Add(0.005, 0.0, 0.5e-3, 0, 0, -0.2, r, 1.0);  // in zone
  p.Add(0.02, 0.0, 0.5e-3, 0, 0, -5.0, r, 1.0);   // outside the outlet radius: ignored
  p.Add(0.0, 0.005, 5e-3, 0, 0, -9.0, r, 1.0);    // above the zone: ignored
  const OutletSample s = MeasureOutletZone(p.View(), zone);
  EXPECT_EQ(s.particles_in_zone, 2u);
  EXPECT_NEAR(s.v_outlet, 0.3, 1e-15);  // positive for outflow
  const double v_sphere = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(s.solid_fraction, 2 * v_sphere / (std::numbers::pi * 1e-4 * 1e-3), 1e-12);
}

TEST(OutletMeter, CountsEachCrossingOnceWithItsMass) {
  // Particles fall at 1 m/s through the plane z = 0; one bounces back up and falls again (counted
  // once), one passes outside the outlet radius (never counted).
  OutletZone zone{0.0, 0.01, 1e-3};
  OutletCrossingCounter counter(zone);
  ParticleArrays p;
  p.Add(0.0, 0.0, 2e-3, 0, 0, -1, 1e-4, 2.0);
  p.Add(0.003, 0.0, 4e-3, 0, 0, -1, 1e-4, 3.0);
  p.Add(0.02, 0.0, 1e-3, 0, 0, -1, 1e-4, 7.0);
  double total = 0;
  for (int step = 0; step < 100; ++step) {
    for (std::size_t i = 0; i < p.z.size(); ++i) p.z[i] -= 1e-4;
    if (step == 30) p.z[0] = 1e-3;  // particle 0 is knocked back above the plane
    total += counter.Update(p.View());
  }
  EXPECT_DOUBLE_EQ(total, 5.0);
  EXPECT_DOUBLE_EQ(counter.total_mass(), 5.0);
  EXPECT_EQ(counter.total_count(), 2u);
  OutletCrossingCounter resumed(zone);
  resumed.Restore(counter.CrossedIds(), counter.AboveIds(), counter.total_mass());
  EXPECT_EQ(resumed.total_count(), 2u);
  // Both continue identically: move the third particle back above and through the plane inside.
  for (auto* c : {&counter, &resumed}) {
    ParticleArrays q = p;
    q.x[2] = 0.0;
    q.z[2] = 1e-4;
    c->Update(q.View());
    q.z[2] = -1e-4;
    EXPECT_DOUBLE_EQ(c->Update(q.View()), 7.0);
    EXPECT_DOUBLE_EQ(c->total_mass(), 12.0);
  }
}

TEST(OutletMeter, RadialProfileOfAParabolicFlow) {
  // Prescribed v(r) = v0 (1 - r^2/R^2) on a ring of particles per bin: the profile recovers it at
  // the particles' radii exactly.
  OutletZone zone{0.0, 0.01, 1e-3};
  RadialProfile profile(zone, 10);
  ParticleArrays p;
  for (int k = 0; k < 10; ++k) {
    const double r = profile.BinCentre(k);
    for (int a = 0; a < 8; ++a) {
      const double phi = 2 * std::numbers::pi * a / 8;
      p.Add(r * std::cos(phi), r * std::sin(phi), 0.5e-3, 0, 0, -0.5 * (1 - r * r / 1e-4), 1e-4, 1);
    }
  }
  profile.Add(p.View());
  profile.Add(p.View());
  for (int k = 0; k < 10; ++k) {
    const double r = profile.BinCentre(k);
    EXPECT_NEAR(profile.MeanVelocity(k), 0.5 * (1 - r * r / 1e-4), 1e-14);
    EXPECT_EQ(profile.Count(k), 16u);
  }
}

// A slot outlet: the slab |x| < b/2 over all y (periodic depth). Zone volume b h D, so the solid
// fraction of two spheres fully inside is 2 V / (b h D) (exact algebra, 1e-12); a particle at any
// y counts, one beyond |x| = b/2 does not; crossings count inside |x| <= b/2 at any y.
TEST(OutletMeter, SlotZoneCounterAndProfile) {
  OutletZone zone{0.0, 4e-3, 1e-3, OutletShape::kSlot, 6e-3};
  EXPECT_NEAR(zone.Volume(), 8e-3 * 1e-3 * 6e-3, 1e-20);
  ParticleArrays p;
  const double r = 0.25e-3;
  p.Add(-3.5e-3, 5.0, 0.5e-3, 0, 0, -0.4, r, 1.0);  // in zone (y far away: plane flow)
  p.Add(3.5e-3, -2.0, 0.5e-3, 0, 0, -0.2, r, 1.0);  // in zone
  p.Add(4.5e-3, 0.0, 0.5e-3, 0, 0, -5.0, r, 1.0);   // beyond the slot edge: ignored
  const OutletSample s = MeasureOutletZone(p.View(), zone);
  EXPECT_EQ(s.particles_in_zone, 2u);
  EXPECT_NEAR(s.v_outlet, 0.3, 1e-15);
  const double v_sphere = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(s.solid_fraction, 2 * v_sphere / zone.Volume(), 1e-12);
  // Profile across the slot: 8 strips of 1 mm from x = -4 mm; the two particles fall in the
  // first and the last.
  const RadialSample profile = SampleSlotProfile(p.View(), zone, 8);
  EXPECT_EQ(profile.count.front(), 1.0);
  EXPECT_EQ(profile.count.back(), 1.0);
  EXPECT_NEAR(profile.sum.front(), 0.4, 1e-15);
  EXPECT_NEAR(profile.sum.back(), 0.2, 1e-15);
  for (int k = 1; k < 7; ++k) EXPECT_EQ(profile.count[k], 0.0);
  // Crossing z = 0: all three fall through; the one beyond the edge is not counted.
  OutletCrossingCounter counter(zone);
  counter.Update(p.View());
  for (std::size_t i = 0; i < p.z.size(); ++i) p.z[i] = -1e-4;
  EXPECT_DOUBLE_EQ(counter.Update(p.View()), 2.0);
  // A slot zone needs a depth.
  EXPECT_THROW(MeasureOutletZone(p.View(), OutletZone{0.0, 4e-3, 1e-3, OutletShape::kSlot, 0.0}),
               InvalidParameters);
}

TEST(OutletMeter, RejectsBadZoneAndMismatchedArrays) {
  ParticleArrays p;
  p.Add(0, 0, 0, 0, 0, 0, 1e-4, 1);
  EXPECT_THROW(MeasureOutletZone(p.View(), OutletZone{0.0, -1.0, 1e-3}), InvalidParameters);
  ParticleView v = p.View();
  v.mass = {};
  EXPECT_THROW(MeasureOutletZone(v, OutletZone{}), Error);
}

}  // namespace
}  // namespace silo::analysis
