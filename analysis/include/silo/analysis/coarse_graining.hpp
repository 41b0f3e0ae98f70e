// Continuum fields from particles by coarse-graining (models.md section 6; Goldhirsch 2010;
// Weinhart et al., Powder Technol. 293 (2016) 138 for silos), for the paper's maps of porosity and
// velocity (Figs. 3, 5, 6): one kernel over two grid types.
//
// Each particle is smeared with a Gaussian of standard deviation w; the field at a node is the sum
// over particles of its weight there. Along z the weight is exp(-(z - z_i)^2 / 2w^2), cut at
// `cutoff` widths and renormalised by erf(cutoff/sqrt 2), so mass is conserved. Across (the grid's
// transverse coordinate s) the grid type decides:
//  - AxisymmetricGrid (r-z, a cone): the 3D Gaussian's exact azimuthal average, for a particle at
//    radius r_i: exp(-(r - r_i)^2 / 2w^2) I0s(r r_i / w^2), with I0s the exponentially scaled
//    Bessel function (GSL), norm (2 pi w^2)^(-3/2); no 1/r singularity on the axis (no annular-bin
//    division). Radial and azimuthal momentum use I1s in the same way. Cut where the weight falls
//    below 1e-12.
//  - PlaneGrid (x-z, a slot with periodic depth D along y): a Gaussian in x cut and renormalised
//    as in z, uniform over the depth, norm 1 / (2 pi w^2 D): exact for a flow that is statistically
//    invariant along the periodic axis (the y-average of the 3D field).
//   solid fraction nu = sum V_i phi_i,  density rho = sum m_i phi_i,
//   velocity v = (sum m_i v_i phi_i) / rho (mass-weighted), porosity = 1 - nu.
#pragma once

#include <string>
#include <vector>

#include "silo/analysis/particle_view.hpp"

namespace silo::analysis {

struct AxisymmetricGrid {
  double r_max = 0.05;  ///< fields from r = 0 to r_max [m]
  int r_bins = 50;
  double z_min = 0.0;  ///< [m]
  double z_max = 0.1;  ///< [m]
  int z_bins = 100;
  double width = 0.5e-3;  ///< Gaussian standard deviation w, ~0.5-1 particle diameter [m]
  double cutoff = 3.0;    ///< kernel cut in z, in widths [-]

  bool IsValid(std::string* error) const;
  double R(int k) const { return (k + 0.5) * r_max / r_bins; }  ///< node radius [m]
  double Z(int j) const {
    return z_min + (j + 0.5) * (z_max - z_min) / z_bins;
  }  ///< node height [m]
};

struct AxisymmetricFields {
  AxisymmetricGrid grid;
  /// Values at node (k, j) are at index k * z_bins + j.
  std::vector<double> solid_fraction, density, v_r, v_z, v_theta;
  std::size_t Index(int k, int j) const { return static_cast<std::size_t>(k) * grid.z_bins + j; }
  /// Writes columns r, z [m], solid_fraction, porosity [-], density [kg/m^3], v_r, v_z, v_theta,
  /// speed [m/s] (atomically).
  void WriteCsv(const std::string& path) const;
};

struct PlaneGrid {
  double x_min = -0.05;  ///< [m]
  double x_max = 0.05;   ///< [m]
  int x_bins = 100;
  double z_min = 0.0;  ///< [m]
  double z_max = 0.1;  ///< [m]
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

AxisymmetricFields CoarseGrain(const ParticleView& particles, const AxisymmetricGrid& grid);
PlaneFields CoarseGrainPlane(const ParticleView& particles, const PlaneGrid& grid);

}  // namespace silo::analysis
