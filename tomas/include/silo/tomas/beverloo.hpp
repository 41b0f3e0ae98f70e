// Empirical steady discharge rate of coarse, free-flowing solids, as a cross-check of TOMAS and
// the DEM (models.md section 3):
//   Beverloo et al. (1961):  W = C rho_b sqrt(g) (D - k d)^(5/2)   (flat-bottomed bin, circular D)
//   Rose & Tanaka (1956) hopper factor: W_hopper = W (tan theta tan phi_d)^(-0.35) for
//   theta < 90 deg - phi_d, else 1 (phi_d: angle of the stagnant-zone boundary, ~45 deg).
// The mean outlet velocity is W / (rho_b pi D^2 / 4). For the paper's hopper these give 0.30 m/s
// (flat) and 0.55 m/s (with Rose-Tanaka).
#pragma once

#include <string>

namespace silo::tomas {

struct BeverlooParameters {
  double outlet_diameter = 0.02;        ///< D [m]
  double particle_diameter = 0.5e-3;    ///< d [m]
  double bulk_density = 714.0;          ///< rho_b [kg/m^3]
  double discharge_coefficient = 0.58;  ///< C [-], 0.55-0.65 in the literature
  double shape_coefficient = 1.4;       ///< k [-], 1.4-1.5 for spheres ("empty annulus")
  double gravity = 9.81;                ///< g [m/s^2]
  /// Hopper half-angle from the vertical [rad]; 0 means a flat-bottomed bin (no hopper factor).
  double hopper_half_angle = 0.0;
  double stagnant_zone_angle = 0.7853981633974483;  ///< phi_d [rad] (45 deg)

  bool IsValid(std::string* error) const;
};

/// Rose-Tanaka hopper factor F(theta, phi_d) [-] (1 for a flat bottom or theta >= 90 - phi_d).
double RoseTanakaFactor(const BeverlooParameters& p);
/// Steady mass discharge rate W [kg/s], including the hopper factor.
double BeverlooMassFlow(const BeverlooParameters& p);
/// Mean velocity through the outlet W/(rho_b pi D^2/4) [m/s].
double BeverlooMeanOutletVelocity(const BeverlooParameters& p);

}  // namespace silo::tomas
