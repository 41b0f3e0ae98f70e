// Coarse-grained fields on a known lattice packing and on rigid-body motions.
#include "silo/analysis/coarse_graining.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "particle_arrays.hpp"

namespace silo::analysis {
namespace {

using testing::ParticleArrays;

// Simple cubic lattice of touching spheres (spacing d) filling a cylinder of radius Rc.
ParticleArrays Lattice(double d, double Rc, double z0, double z1, double omega, double vz) {
  ParticleArrays p;
  const double rho = 1000, R = d / 2, m = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const int n = static_cast<int>(Rc / d) + 1;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (double z = z0; z <= z1; z += d) {
        const double x = i * d + 0.5 * d, y = j * d + 0.5 * d;
        if (x * x + y * y > Rc * Rc) continue;
        p.Add(x, y, z, -omega * y, omega * x, vz, R, m);
      }
  return p;
}

TEST(CoarseGraining, SimpleCubicLatticeHasSolidFractionPiOver6) {
  // Inside the packing, away from its surfaces by > 3 w, a Gaussian of width w = d smooths the
  // lattice to its mean pi/6 = 0.5236; the residual modulation is ~exp(-2 pi^2) ~ 3e-9, so the
  // tolerance 1e-3 only covers the kernel's finite r-cut. Density is rho nu.
  const double d = 1e-3;
  const ParticleArrays p = Lattice(d, 12e-3, 0.0, 20e-3, 0.0, 0.0);
  AxisymmetricGrid g;
  g.r_max = 6e-3;
  g.r_bins = 6;
  g.z_min = 6e-3;
  g.z_max = 14e-3;
  g.z_bins = 8;
  g.width = d;
  const AxisymmetricFields f = CoarseGrain(p.View(), g);
  for (std::size_t n = 0; n < f.solid_fraction.size(); ++n) {
    EXPECT_NEAR(f.solid_fraction[n], std::numbers::pi / 6, 1e-3) << n;
    EXPECT_NEAR(f.density[n], 1000 * f.solid_fraction[n], 1e-9);
  }
}

TEST(CoarseGraining, RigidRotationAndTranslationAreRecovered) {
  // v = Omega x e_z + v_z e_z is linear in x: the mass-weighted Gaussian average of a linear
  // field over a uniform packing is exact at the node, so v_theta = Omega r, v_r = 0 and v_z
  // hold to the lattice's residual modulation (< 1e-6 relative), tolerance 1e-5 relative.
  const double d = 1e-3, omega = 20.0, vz = -0.3;
  const ParticleArrays p = Lattice(d, 12e-3, 0.0, 20e-3, omega, vz);
  AxisymmetricGrid g;
  g.r_max = 6e-3;
  g.r_bins = 6;
  g.z_min = 8e-3;
  g.z_max = 12e-3;
  g.z_bins = 4;
  g.width = d;
  const AxisymmetricFields f = CoarseGrain(p.View(), g);
  for (int k = 0; k < g.r_bins; ++k)
    for (int j = 0; j < g.z_bins; ++j) {
      const std::size_t n = f.Index(k, j);
      EXPECT_NEAR(f.v_theta[n], omega * g.R(k), 1e-5 * omega * g.R(k) + 1e-9);
      EXPECT_NEAR(f.v_r[n], 0.0, 1e-7);
      EXPECT_NEAR(f.v_z[n], vz, 1e-5 * std::abs(vz));
    }
}

TEST(CoarseGraining, MassIsConservedOnTheGrid) {
  // A single particle far from the grid edges: the integral of density over the r-z grid
  // (2 pi r dr dz) is its mass, to the quadrature error of the node sum (w = 4 dr: < 1e-4).
  ParticleArrays p;
  p.Add(2e-3, 1e-3, 5e-3, 0, 0, 0, 0.5e-3, 1.0);
  AxisymmetricGrid g;
  g.r_max = 10e-3;
  g.r_bins = 100;
  g.z_min = 0;
  g.z_max = 10e-3;
  g.z_bins = 100;
  g.width = 0.4e-3;
  g.cutoff = 4;
  const AxisymmetricFields f = CoarseGrain(p.View(), g);
  const double dr = g.r_max / g.r_bins, dz = (g.z_max - g.z_min) / g.z_bins;
  double mass = 0;
  for (int k = 0; k < g.r_bins; ++k)
    for (int j = 0; j < g.z_bins; ++j)
      mass += f.density[f.Index(k, j)] * 2 * std::numbers::pi * g.R(k) * dr * dz;
  EXPECT_NEAR(mass, 1.0, 1e-4);
}

}  // namespace
}  // namespace silo::analysis
