// Plane-flow continuum fields (x-z) from particles by coarse-graining, for the slot hopper with
// periodic depth along y: the counterpart of the axisymmetric fields (coarse_graining.hpp).
//
// Each particle is smeared with a 2D Gaussian of standard deviation w in x and z and uniformly
// over the periodic depth D along y, so the field at (x, z) is
//   phi(x, z) = (2 pi w^2)^(-1) exp(-(x - x_i)^2 / 2w^2) exp(-(z - z_i)^2 / 2w^2) / D   [1/m^3]
// cut at `cutoff` widths in x and in z and renormalised by erf(cutoff/sqrt 2)^2, so that mass is
// conserved (Goldhirsch 2010; Weinhart et al. 2016). A uniform kernel along y is exact for a flow
// that is statistically invariant along the periodic axis: it is the y-average of the 3D field.
//   solid fraction nu = sum V_i phi_i,  density rho = sum m_i phi_i,
//   velocity v = (sum m_i v_i phi_i) / rho (mass-weighted), porosity = 1 - nu.
#pragma once

#include <string>
#include <vector>

#include "silo/dem/analysis/particle_view.hpp"

namespace silo::dem::analysis {

struct PlaneGrid {
  double x_min = -0.05;   ///< [m]
  double x_max = 0.05;    ///< [m]
  int x_bins = 100;
  double z_min = 0.0;     ///< [m]
  double z_max = 0.1;     ///< [m]
  int z_bins = 100;
  double depth = 0.01;    ///< periodic extent D along y [m] (> 0)
  double width = 0.5e-3;  ///< Gaussian standard deviation w, ~0.5-1 particle diameter [m]
  double cutoff = 3.0;    ///< kernel cut in x and z, in widths [-]
  bool IsValid(std::string* error) const;
  double X(int k) const { return x_min + (k + 0.5) * (x_max - x_min) / x_bins; }  ///< node x [m]
  double Z(int j) const { return z_min + (j + 0.5) * (z_max - z_min) / z_bins; }  ///< node z [m]
};

struct PlaneFields {
  PlaneGrid grid;
  /// Values at node (k, j) are at index k * z_bins + j.
  std::vector<double> solid_fraction, density, v_x, v_y, v_z;
  std::size_t Index(int k, int j) const { return static_cast<std::size_t>(k) * grid.z_bins + j; }
  /// Writes columns x, z [m], solid_fraction, porosity [-], density [kg/m^3], v_x, v_z, v_y,
  /// speed [m/s] (atomically).
  void WriteCsv(const std::string& path) const;
};

PlaneFields CoarseGrainPlane(const ParticleView& particles, const PlaneGrid& grid);

}  // namespace silo::dem::analysis
