// The plane strip wall (wall_plane_strip.hpp) of the slot hopper: closest-point geometry against
// exact algebra, a sphere rolling down an inclined strip against rigid-body theory, a sphere at
// the outlet edge, and the slot's outlet plug (a horizontal strip) opened by Walls::OpenOutlet.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem_test_util.hpp"

namespace silo::dem {
namespace {

using testing::MakeMaterial;
using testing::MakePair;

constexpr double kAlpha = 0.35;  // inclination of the test strip from the horizontal [rad]

// A strip from the origin rising at kAlpha in the x-z plane, 1 m long.
PlaneStripWall InclinedStrip() {
  PlaneStripWall w;
  w.origin = {0, 0, 0};
  w.direction = {std::cos(kAlpha), 0, std::sin(kAlpha)};
  w.length = 1.0;
  return w;
}

// Closest-point geometry is exact algebra: tolerance 1e-12 m (and 1e-12 on unit normals).
TEST(PlaneStripWall, DistanceAndNormalToFaceEdgesAndBeyond) {
  const PlaneStripWall w = InclinedStrip();
  const Vec3 n{-std::sin(kAlpha), 0, std::cos(kAlpha)};  // face normal on the upper side
  // Over the face, on both sides, at any y (the strip is unbounded along y).
  for (double y : {-3.0, 0.0, 7.5}) {
    const Vec3 p = 0.4 * w.direction + 0.05 * n + Vec3{0, y, 0};
    const WallProximity q = w.Query(p, 0.1);
    ASSERT_TRUE(q.near);
    EXPECT_NEAR(q.distance, 0.05, 1e-12);
    EXPECT_NEAR(q.normal.x, n.x, 1e-12);
    EXPECT_NEAR(q.normal.y, 0.0, 1e-15);
    EXPECT_NEAR(q.normal.z, n.z, 1e-12);
  }
  WallProximity q = w.Query(0.4 * w.direction - 0.03 * n, 0.1);  // lower side: two-sided
  ASSERT_TRUE(q.near);
  EXPECT_NEAR(q.distance, 0.03, 1e-12);
  EXPECT_NEAR(q.normal.z, -n.z, 1e-12);
  EXPECT_FALSE(w.Query(0.4 * w.direction + 0.2 * n, 0.1).near);  // beyond the cutoff

  // Beyond the end (s > length): the distance is to the end edge, a line along y.
  const Vec3 beyond = w.End() + 0.03 * w.direction + 0.04 * n + Vec3{0, 2.0, 0};
  q = w.Query(beyond, 0.1);
  ASSERT_TRUE(q.near);
  EXPECT_NEAR(q.distance, 0.05, 1e-12);
  EXPECT_NEAR(q.normal.x, (0.03 * w.direction.x + 0.04 * n.x) / 0.05, 1e-12);
  EXPECT_NEAR(q.normal.z, (0.03 * w.direction.z + 0.04 * n.z) / 0.05, 1e-12);
  PlaneStripWall no_end = w;
  no_end.end_edge = false;
  EXPECT_FALSE(no_end.Query(beyond, 0.1).near);
  // Before the start (s < 0) with the start edge on and off.
  const Vec3 before{-0.06, 0.0, -0.08};
  q = w.Query(before, 0.2);
  ASSERT_TRUE(q.near);
  EXPECT_NEAR(q.distance, 0.1, 1e-12);
  EXPECT_NEAR(q.normal.x, -0.6, 1e-12);
  EXPECT_NEAR(q.normal.z, -0.8, 1e-12);
  PlaneStripWall no_start = w;
  no_start.start_edge = false;
  EXPECT_FALSE(no_start.Query(before, 0.2).near);
  EXPECT_FALSE(w.Query(before, 0.09).near);  // the edge, but farther than the cutoff
}

// Walls::Validate: a direction with a y component, or a zero length, is named.
TEST(PlaneStripWall, DegenerateStripIsRejected) {
  Walls walls;
  PlaneStripWall w = InclinedStrip();
  w.direction = {0, 1, 0};
  walls.Add(w, "bad strip");
  try {
    walls.Validate();
    FAIL() << "no error";
  } catch (const InvalidParameters& e) {
    EXPECT_NE(std::string(e.what()).find("bad strip"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("x-z plane"), std::string::npos) << e.what();
  }
  Walls short_walls;
  w = InclinedStrip();
  w.length = 0;
  short_walls.Add(w, "short");
  EXPECT_THROW(short_walls.Validate(), InvalidParameters);
}

// A sphere released on an inclined strip with enough friction rolls without slipping: the
// centre accelerates at a = 5/7 g sin(alpha) along the strip (J = 2/5 m R^2) and presses it with
// m g cos(alpha), so the overlap is the Hertz one, (3 m g cos(alpha) / (4 Y* sqrt R))^(2/3).
// The sphere starts at that overlap, at rest; the Mindlin spring adds a small oscillation while
// the contact loads up: tolerance 1e-3 relative on the distance after 0.1 s and 1e-2 on the
// overlap (its damped normal oscillation).
TEST(PlaneStripWall, SphereRollsDownAnInclinedStrip) {
  const Material m = MakeMaterial(5e7, 0.3, 2500);
  MaterialTable t = testing::MakeTable(m, m, MakePair(0.5, 0.8), MakePair(0.5, 0.8));
  SimulationOptions o;
  o.time_step = 1e-6;
  o.cohesion = CohesionChoice::kNone;
  Simulation sim(std::move(t), o);
  PlaneStripWall w = InclinedStrip();
  w.material = 1;
  sim.walls().Add(w, "incline");
  const double R = 1e-3, rho = 2500, mass = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const double g = kStandardGravity;
  const double y_star = 1.0 / (2.0 * (1.0 - 0.3 * 0.3) / 5e7);  // wall and sphere alike
  const double overlap =
      std::pow(3.0 * mass * g * std::cos(kAlpha) / (4.0 * y_star * std::sqrt(R)), 2.0 / 3.0);
  const Vec3 n{-std::sin(kAlpha), 0, std::cos(kAlpha)};
  const Vec3 start = 0.2 * w.direction + (R - overlap) * n;
  sim.particles().Add(start, R, rho, 0);
  sim.Initialize();
  const double time = 0.1;
  sim.Step(static_cast<std::int64_t>(std::llround(time / o.time_step)));
  const Vec3 moved = sim.particles().Position(0) - start;
  const double along = -Dot(moved, w.direction);
  const double expected = 0.5 * (5.0 / 7.0) * g * std::sin(kAlpha) * time * time;
  std::printf("[oracle] rolled %.6g m (rigid-body theory %.6g m), overlap %.4g m (Hertz %.4g m)\n",
              along, expected, R - Dot(sim.particles().Position(0), n), overlap);
  EXPECT_NEAR(along, expected, 1e-3 * expected);
  EXPECT_NEAR(R - Dot(sim.particles().Position(0), n), overlap, 1e-2 * overlap);
  EXPECT_NEAR(moved.y, 0.0, 1e-15);
}

// A sphere resting in the V of a slot hopper's inclined strips (walls at +-theta from the
// vertical, slot narrower than the sphere), frictionless so that the equilibrium is unique: each
// wall carries N = m g / (2 sin(theta)) along its normal, so the Hertz overlap is
// delta = (3 N / (4 Y* sqrt R))^(2/3) and the centre sits on the axis where its distance to a
// wall, (b/2) cos(theta) + z sin(theta), is R - delta. Damped (e = 0.3) for 0.2 s, the normal
// oscillation has decayed: tolerance 1e-3 relative on delta, 1e-9 m on x (symmetry), and the
// sphere is at rest (|v| < 1e-6 m/s).
TEST(PlaneStripWall, SphereRestsBetweenInclinedStrips) {
  const Material m = MakeMaterial(5e7, 0.3, 2500);
  MaterialTable t = testing::MakeTable(m, m, MakePair(0.3, 0.0), MakePair(0.3, 0.0));
  SimulationOptions o;
  o.time_step = 1e-6;
  o.cohesion = CohesionChoice::kNone;
  Simulation sim(std::move(t), o);
  const double theta = 0.35, half_b = 0.6e-3, R = 1e-3;
  for (const double side : {1.0, -1.0}) {
    PlaneStripWall w;
    w.origin = {side * half_b, 0, 0};
    w.direction = {side * std::sin(theta), 0, std::cos(theta)};
    w.length = 0.01;
    w.start_edge = false;
    w.material = 1;
    sim.walls().Add(w, side > 0 ? "right" : "left");
  }
  const double rho = 2500, mass = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const double y_star = 1.0 / (2.0 * (1.0 - 0.3 * 0.3) / 5e7);
  const double normal_force = mass * kStandardGravity / (2.0 * std::sin(theta));
  const double overlap = std::pow(3.0 * normal_force / (4.0 * y_star * std::sqrt(R)), 2.0 / 3.0);
  const double z_touch = (R - half_b * std::cos(theta)) / std::sin(theta);  // just touching
  sim.particles().Add({0.0, 0.3, z_touch}, R, rho, 0);
  sim.Initialize();
  sim.Step(200000);
  const Vec3 c = sim.particles().Position(0);
  const double measured = R - (half_b * std::cos(theta) + c.z * std::sin(theta));
  std::printf("[oracle] resting overlap %.6g m (Hertz with N = m g / (2 sin theta): %.6g m)\n",
              measured, overlap);
  EXPECT_NEAR(measured, overlap, 1e-3 * overlap);
  EXPECT_NEAR(c.x, 0.0, 1e-9);
  EXPECT_LT(Norm(sim.particles().Velocity(0)), 1e-6);
  EXPECT_EQ(sim.statistics().wall_contacts, 2u);
}

// The outlet edge of a slot: a strip starting at the outlet (x = b/2, z = 0) and rising outwards;
// a sphere just below the outlet level, inside the slot, touches only the start edge: distance
// to the edge line, normal from the edge to the centre (exact algebra, 1e-12). Switched off (the
// plug is in), the sphere does not see it; OpenOutlet switches it on and removes the plug strip,
// and Flags/SetFlags carry both through a checkpoint.
TEST(PlaneStripWall, OutletEdgeAndPlugOfASlot) {
  const double half_b = 4e-3, theta = 0.35;  // half-angle from the vertical
  PlaneStripWall right;
  right.origin = {half_b, 0, 0};
  right.direction = {std::sin(theta), 0, std::cos(theta)};
  right.length = 0.02;
  right.start_edge = false;
  PlaneStripWall left = right;
  left.origin = {-half_b, 0, 0};
  left.direction = {-std::sin(theta), 0, std::cos(theta)};
  PlaneStripWall plug;
  plug.origin = {-half_b, 0, 0};
  plug.direction = {1, 0, 0};
  plug.length = 2 * half_b;
  plug.start_edge = plug.end_edge = false;
  Walls walls;
  const std::size_t r = walls.Add(right, "right"), l = walls.Add(left, "left"),
                    p = walls.Add(plug, "plug");
  walls.Validate();
  const Vec3 centre{half_b - 0.3e-3, 1.234, -0.4e-3};  // below the edge, inside the slot
  EXPECT_FALSE(walls[r].Query(centre, 1e-3).near);
  EXPECT_TRUE(walls[p].Query(centre, 1e-3).near);  // the plug holds it
  const std::vector<std::uint32_t> closed = walls.Flags();
  walls.OpenOutlet({p, {r, l}});
  EXPECT_FALSE(walls[p].active);
  const WallProximity q = walls[r].Query(centre, 1e-3);
  ASSERT_TRUE(q.near);
  EXPECT_NEAR(q.distance, 0.5e-3, 1e-12);
  EXPECT_NEAR(q.normal.x, -0.6, 1e-12);
  EXPECT_NEAR(q.normal.z, -0.8, 1e-12);
  EXPECT_TRUE(walls[l].Query(Vec3{-centre.x, 0.0, centre.z}, 1e-3).near);  // mirror image
  const std::vector<std::uint32_t> open = walls.Flags();
  walls.SetFlags(closed);
  EXPECT_TRUE(walls[p].active);
  EXPECT_FALSE(walls[r].Query(centre, 1e-3).near);
  walls.SetFlags(open);
  EXPECT_TRUE(walls[r].Query(centre, 1e-3).near);
  // A plane wall cannot open as an outlet.
  walls.Add(PlaneWall{}, "floor");
  EXPECT_THROW(walls.OpenOutlet({p, {3}}), InvalidParameters);
}

}  // namespace
}  // namespace silo::dem
