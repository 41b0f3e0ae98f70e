// Plane-flow (x-z) coarse-grained fields of the slot hopper, on a known lattice and on rigid
// motions, as the axisymmetric fields are tested (coarse_graining_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "particle_arrays.hpp"
#include "silo/analysis/coarse_graining.hpp"
#include "silo/core/error.hpp"

namespace silo::analysis {
namespace {

using testing::ParticleArrays;

struct Vec3Like {
  double x, y, z;
};

constexpr double kD = 1e-3;        // particle diameter and lattice spacing [m]
constexpr double kDepth = 6 * kD;  // periodic depth: six lattice planes along y

// Simple cubic lattice of touching spheres in |x| < 12 d, 0 <= z < 20 d, y in [0, depth), with
// the rigid velocity v = v0 + omega e_y x r.
ParticleArrays Lattice(Vec3Like v0, double omega) {
  ParticleArrays p;
  const double rho = 1000, R = kD / 2, m = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  for (int i = -12; i < 12; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 20; ++k) {
        const double x = (i + 0.5) * kD, y = (j + 0.5) * kD, z = (k + 0.5) * kD;
        p.Add(x, y, z, v0.x + omega * z, v0.y, v0.z - omega * x, R, m);
      }
  return p;
}

// Interior nodes, more than 5 w from every surface of the packing, halfway between lattice
// planes in x and z (no particle exactly at a kernel cut, so the cut is symmetric about a node).
// The kernel is cut at 5 w: the lattice sum of the cut Gaussian then differs from its integral by
// 7e-7 (at 3 w it would be 2e-3, which would hide a wrong normalisation).
PlaneGrid InteriorGrid() {
  PlaneGrid g;
  g.x_min = -6.5 * kD;
  g.x_max = 5.5 * kD;
  g.x_bins = 12;
  g.z_min = 5.5 * kD;
  g.z_max = 14.5 * kD;
  g.z_bins = 9;
  g.depth = kDepth;
  g.width = kD;
  g.cutoff = 5.0;
  return g;
}

TEST(PlaneCoarseGraining, SimpleCubicLatticeHasSolidFractionPiOver6) {
  // A Gaussian of width w = d smooths the lattice to its mean pi/6 = 0.5236; the residual
  // modulation of the full Gaussian is ~exp(-2 pi^2) ~ 3e-9 and the cut at 5 w adds 7e-7
  // relative (InteriorGrid): tolerance 1e-5. Density is rho nu.
  const PlaneFields f = CoarseGrainPlane(Lattice({0, 0, 0}, 0.0).View(), InteriorGrid());
  for (std::size_t n = 0; n < f.solid_fraction.size(); ++n) {
    EXPECT_NEAR(f.solid_fraction[n], std::numbers::pi / 6, 1e-5) << n;
    EXPECT_NEAR(f.density[n], 1000 * f.solid_fraction[n], 1e-9);
  }
}

TEST(PlaneCoarseGraining, RigidTranslationAndRotationAreRecovered) {
  // Translation: every particle has the same velocity, so the mass-weighted mean is it exactly
  // (1e-12 relative, rounding). Rotation about y: v is linear in (x, z) and the lattice is
  // symmetric about each node, so the kernel-weighted mean of the linear field is its value at
  // the node, to rounding (1e-9 m/s for |v| ~ 0.1 m/s).
  const Vec3Like v0{0.2, -0.1, -0.5};
  const double omega = 10.0;
  const PlaneGrid g = InteriorGrid();
  const PlaneFields t = CoarseGrainPlane(Lattice(v0, 0.0).View(), g);
  const PlaneFields r = CoarseGrainPlane(Lattice({0, 0, 0}, omega).View(), g);
  for (int k = 0; k < g.x_bins; ++k)
    for (int j = 0; j < g.z_bins; ++j) {
      const std::size_t n = t.Index(k, j);
      EXPECT_NEAR(t.v_x[n], v0.x, 1e-12);
      EXPECT_NEAR(t.v_y[n], v0.y, 1e-12);
      EXPECT_NEAR(t.v_z[n], v0.z, 1e-12);
      EXPECT_NEAR(r.v_x[n], omega * g.Z(j), 1e-9) << k << " " << j;
      EXPECT_NEAR(r.v_z[n], -omega * g.X(k), 1e-9) << k << " " << j;
      EXPECT_NEAR(r.v_y[n], 0.0, 1e-12);
    }
}

TEST(PlaneCoarseGraining, MassIsConservedOnTheGrid) {
  // One particle far from the grid edges: the integral of density over the x-z grid times the
  // depth (dx dz D per node) is its mass, up to the node sum of the cut kernel: the cut at 3 w
  // leaves a step of exp(-4.5) = 1.1 % of the peak, and the midpoint sum can miss up to half a
  // node there at each end, 2 x 0.5 dx 0.011 / (sqrt(2 pi) w) = 1.1e-3 per axis (dx = w / 4):
  // tolerance 2.5e-3 for the two axes. (The smooth part of the sum is spectrally exact.)
  ParticleArrays p;
  p.Add(0.3e-3, 1e-3, 5e-3, 0, 0, 0, 0.5e-3, 1.0);
  PlaneGrid g;
  g.x_min = -5e-3;
  g.x_max = 5e-3;
  g.x_bins = 80;
  g.z_min = 0;
  g.z_max = 10e-3;
  g.z_bins = 80;
  g.depth = kDepth;
  g.width = 0.5e-3;
  const PlaneFields f = CoarseGrainPlane(p.View(), g);
  const double cell = (g.x_max - g.x_min) / g.x_bins * (g.z_max - g.z_min) / g.z_bins * g.depth;
  double mass = 0;
  for (double rho : f.density) mass += rho * cell;
  EXPECT_NEAR(mass, 1.0, 2.5e-3);
}

TEST(PlaneCoarseGraining, BadGridIsRejected) {
  PlaneGrid g = InteriorGrid();
  g.depth = 0;
  EXPECT_THROW(CoarseGrainPlane(Lattice({0, 0, 0}, 0).View(), g), Error);
}

}  // namespace
}  // namespace silo::analysis
