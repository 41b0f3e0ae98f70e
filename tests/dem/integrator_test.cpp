// The velocity-Verlet loops (integrator.hpp), compiled for several instruction sets and
// vectorised, against the plain scalar loop they replace (bitwise, on ranges whose ends are not
// vector-aligned), against free fall in closed form, and on a NaN position, which the largest
// displacement must report even when other particles moved farther.
#include "silo/dem/integrator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "silo/dem/particles.hpp"

namespace silo::dem {
namespace {

Particles RandomParticles(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles p;
  for (std::size_t i = 0; i < n; ++i) {
    p.Add({u(rng), u(rng), u(rng)}, 1e-3 * (1.0 + 0.5 * u(rng)), 2500.0, 0);
    p.vx[i] = u(rng), p.vy[i] = u(rng), p.vz[i] = u(rng);
    p.wx[i] = 100 * u(rng), p.wy[i] = 100 * u(rng), p.wz[i] = 100 * u(rng);
    p.fx[i] = 1e-3 * u(rng), p.fy[i] = 1e-3 * u(rng), p.fz[i] = 1e-3 * u(rng);
    p.tx[i] = 1e-7 * u(rng), p.ty[i] = 1e-7 * u(rng), p.tz[i] = 1e-7 * u(rng);
  }
  return p;
}

// The half kick of particle i as the loops KickDrift and Kick replaced did it (the removed
// KickOne), in the same operation order.
void ReferenceKick(Particles& p, std::size_t i, double h, const Vec3& g) {
  const double a = h * p.inv_mass[i];
  p.vx[i] += a * p.fx[i] + h * g.x;
  p.vy[i] += a * p.fy[i] + h * g.y;
  p.vz[i] += a * p.fz[i] + h * g.z;
  const double b = h * p.inv_inertia[i];
  p.wx[i] += b * p.tx[i];
  p.wy[i] += b * p.ty[i];
  p.wz[i] += b * p.tz[i];
}

// The loop KickDrift replaced, particle by particle, in the same operation order.
double ReferenceKickDrift(Particles& p, std::size_t begin, std::size_t end, double dt,
                          const Vec3& g, const Column<double>& xb, const Column<double>& yb,
                          const Column<double>& zb) {
  const double h = 0.5 * dt;
  double max_d2 = 0.0;
  bool nan = false;
  for (std::size_t i = begin; i < end; ++i) {
    ReferenceKick(p, i, h, g);
    p.x[i] += dt * p.vx[i];
    p.y[i] += dt * p.vy[i];
    p.z[i] += dt * p.vz[i];
    const double dx = p.x[i] - xb[i], dy = p.y[i] - yb[i], dz = p.z[i] - zb[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    max_d2 = d2 > max_d2 ? d2 : max_d2;
    nan = nan || d2 != d2;
  }
  return nan ? std::numeric_limits<double>::quiet_NaN() : max_d2;
}

void ExpectSameBits(const Column<double>& a, const Column<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << what << "[" << i << "]";
}

void ExpectSameState(const Particles& a, const Particles& b) {
  ExpectSameBits(a.x, b.x, "x");
  ExpectSameBits(a.y, b.y, "y");
  ExpectSameBits(a.z, b.z, "z");
  ExpectSameBits(a.vx, b.vx, "vx");
  ExpectSameBits(a.vy, b.vy, "vy");
  ExpectSameBits(a.vz, b.vz, "vz");
  ExpectSameBits(a.wx, b.wx, "wx");
  ExpectSameBits(a.wy, b.wy, "wy");
  ExpectSameBits(a.wz, b.wz, "wz");
}

TEST(Integrator, KickDriftIsBitwiseThePlainLoop) {
  const Vec3 g{0.3, -0.2, -9.81};
  const double dt = 2e-6;
  for (const auto& [begin, end] :
       {std::pair<std::size_t, std::size_t>{0, 1000}, {3, 997}, {5, 6}}) {
    Particles a = RandomParticles(1000, 7), b = a;
    // Positions at the last build: nearby, so that the displacements differ particle by particle.
    Column<double> xb = a.x, yb = a.y, zb = a.z;
    for (std::size_t i = 0; i < xb.size(); ++i) xb[i] += 1e-6 * std::sin(double(i));
    const double got = KickDrift(a, begin, end, dt, g, xb.data(), yb.data(), zb.data());
    const double want = ReferenceKickDrift(b, begin, end, dt, g, xb, yb, zb);
    EXPECT_EQ(got, want) << "[" << begin << ", " << end << ")";
    EXPECT_GT(got, 0.0);
    ExpectSameState(a, b);
  }
}

TEST(Integrator, KickIsBitwiseThePlainLoop) {
  const Vec3 g{0.0, 0.0, -9.81};
  const double dt = 2e-6, h = 0.5 * dt;
  Particles a = RandomParticles(333, 11), b = a;
  Kick(a, 1, 330, dt, g);
  for (std::size_t i = 1; i < 330; ++i) ReferenceKick(b, i, h, g);
  ExpectSameState(a, b);
}

// No force: one step (half kick, drift, half kick) is free fall in closed form,
// v = v0 + g dt and x = x0 + v0 dt + g dt^2 / 2, up to rounding.
TEST(Integrator, OneStepWithoutForceIsFreeFall) {
  const Vec3 g{0.0, 0.0, -9.81};
  const double dt = 1e-3;
  Particles p;
  p.Add({0.0, 0.0, 1.0}, 1e-3, 2500.0, 0);
  p.vx[0] = 0.5;
  p.vz[0] = 2.0;
  const Column<double> xb = p.x, yb = p.y, zb = p.z;
  const double d2 = KickDrift(p, 0, 1, dt, g, xb.data(), yb.data(), zb.data());
  Kick(p, 0, 1, dt, g);
  EXPECT_DOUBLE_EQ(p.vz[0], 2.0 - 9.81 * dt);
  EXPECT_DOUBLE_EQ(p.z[0], 1.0 + 2.0 * dt - 0.5 * 9.81 * dt * dt);
  EXPECT_DOUBLE_EQ(p.x[0], 0.5 * dt);
  const double dz = 2.0 * dt - 0.5 * 9.81 * dt * dt, dx = 0.5 * dt;
  // The displacement is z - z0 at z ~ 1 m: one rounding of z (1e-16 m) is 5e-14 of dz = 2 mm.
  EXPECT_NEAR(d2, dx * dx + dz * dz, 1e-12 * (dx * dx + dz * dz));
}

TEST(Integrator, KickDriftReportsANanPositionEvenWhenOthersMovedFarther) {
  Particles p = RandomParticles(100, 3);
  const Column<double> xb = p.x, yb = p.y, zb = p.z;
  p.vx[10] = 1e6;  // far the largest displacement
  p.z[57] = std::numeric_limits<double>::quiet_NaN();
  const double d2 = KickDrift(p, 0, 100, 2e-6, {0, 0, -9.81}, xb.data(), yb.data(), zb.data());
  EXPECT_TRUE(std::isnan(d2));
}

}  // namespace
}  // namespace silo::dem
