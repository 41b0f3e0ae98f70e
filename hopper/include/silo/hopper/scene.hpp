// The hopper discharge scene of the paper (Fig. 2, Table 1) as plain data: geometry, particles,
// materials, contact, fluid, time step, fill, discharge end and outputs. Read from TOML by
// scene_io.hpp; turned into a DEM simulation by hopper_builder.hpp.
//
// Geometry: the hopper axis is z; the outlet plane is z = 0; the cone (half-angle theta from the
// vertical) rises from the outlet of diameter b to the cone top at z = cone_height, with an
// optional cylinder above. A slot hopper (shape kSlot, plane flow for m = 0 comparisons with
// TOMAS' wedge) has the same section in the x-z plane: two inclined walls at +-theta from the
// vertical rising from the slot of width b (|x| < b/2 at z = 0) to z = cone_height, optional
// vertical walls above, and periodic depth `depth` along y. All SI; angles in radians here
// (degrees in files).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "silo/dem/contact_model.hpp"
#include "silo/dem/kaskas_drag.hpp"
#include "silo/dem/material.hpp"

namespace silo::hopper {

enum class HopperShapeKind { kCone, kSlot };

/// Smallest slot depth in largest particle diameters: the periodic box must hold three cells of
/// (diameter + skin), with the solver's automatic skin of a quarter diameter (simulation.hpp).
inline constexpr double kMinDepthInDiameters = 3.75;

struct HopperGeometry {
  HopperShapeKind shape = HopperShapeKind::kCone;
  double outlet_diameter = 0.02;            ///< b [m]: outlet diameter, or the slot width
  double half_angle = 0.17453292519943295;  ///< theta [rad], in (0, pi/2)
  double cone_height = 0.04;                ///< vertical height of the converging section [m]
  double cylinder_height = 0.0;  ///< cylindrical (slot: vertical) section above [m] (>= 0)
  double depth = 0.0;            ///< slot only: periodic extent along y [m] (> 0)

  bool IsSlot() const { return shape == HopperShapeKind::kSlot; }
  double OutletRadius() const { return 0.5 * outlet_diameter; }  ///< b/2 [m]
  double TopRadius() const;  ///< radius (slot: half-width) at the top of the converging section [m]
  bool IsValid(std::string* error) const;
};

struct ParticleSpec {
  double diameter_min = 0.5e-3;  ///< uniform size distribution [m]
  double diameter_max = 0.5e-3;  ///< [m] (= diameter_min: monodisperse)
  std::string material = "particle";
  double MeanDiameter() const { return 0.5 * (diameter_min + diameter_max); }
  bool IsValid(std::string* error) const;
};

struct TimeSpec {
  std::optional<double> step;       ///< given dt [s]; else step_fraction of the bound
  double step_fraction = 0.1;       ///< dt / min(Rayleigh, Hertz) [-]
  bool force = false;               ///< accept a step above 100 % of the bound
  double max_expected_speed = 1.0;  ///< for the Hertz bound [m/s]
  bool IsValid(std::string* error) const;
};

struct FillSpec {
  std::size_t count = 0;  ///< particles; or 0 and `height`
  double height = 0.0;    ///< fill level above the outlet [m] (count estimated)
  std::uint64_t seed = 1;
  double settle_kinetic_energy = 1e-10;  ///< settled when KE per particle is below [J]
  double max_settle_time = 1.0;          ///< stop settling after this simulated time [s]
  /// false: settle with k = 0 and switch the scene's cohesion on when the outlet opens, so that
  /// every cohesion level of one geometry shares one settled packing (a study reduction; a
  /// cohesive pour settles looser and slower, see docs/scenes.md for its measured effect).
  bool settle_with_cohesion = true;
  /// The settle criterion is only checked after this many free-fall times from the insertion top
  /// (particles are inserted at rest, so the kinetic energy is zero at first). 2 is safe for any
  /// fill; 1 suffices (the last particle has landed by then) and saves up to half the settle [-].
  double min_settle_fall_times = 2.0;
  bool IsValid(std::string* error) const;
};

enum class DischargeEnd { kTime, kEmpty, kStationary, kNoFlow };
std::string ToString(DischargeEnd end);

struct DischargeSpec {
  DischargeEnd end = DischargeEnd::kTime;
  double max_time = 0.5;             ///< hard limit of the discharge [s]
  double empty_fraction = 0.01;      ///< "empty": stop when fewer than this fraction remain [-]
  double stationary_duration = 0.1;  ///< "stationary": stop after this long a stationary flow [s]
  double no_flow_velocity = 1e-3;    ///< paper's criterion: mean axial velocity below [m/s]
  double no_flow_hold = 0.05;        ///< ... for this long (paper: 10 s) [s]
  bool IsValid(std::string* error) const;
};

struct OutputSpec {
  double timeseries_interval = 1e-3;  ///< [s]
  double snapshot_interval = 0.0;     ///< VTK snapshots [s] (0: none)
  std::vector<double> field_times;    ///< r-z coarse-grained fields at these times [s]
  double checkpoint_interval = 0.05;  ///< simulated time between checkpoints [s] (0: none)
  int radial_bins = 10;               ///< radial profile annuli
  double zone_height = 1.5;           ///< outlet zone height [particle diameters]
  double field_width = 0.75;          ///< coarse-graining width [particle diameters]
  bool IsValid(std::string* error) const;
};

struct HopperScene {
  std::string name = "hopper";
  std::string description;
  std::string source;  ///< file it was read from
  HopperGeometry geometry;
  ParticleSpec particles;
  std::vector<dem::Material> materials;  ///< by name; particles and wall refer to them
  std::string wall_material = "wall";
  dem::PairProperties particle_particle;  ///< e, mu, k for particle pairs
  dem::PairProperties particle_wall;      ///< e, mu, k for particle-wall contacts
  dem::CohesionChoice cohesion_model = dem::CohesionChoice::kSjkr;
  dem::RollingChoice rolling = dem::RollingChoice::kNone;
  bool drag = true;  ///< Kaskas air drag
  dem::FluidOptions fluid;
  TimeSpec time;
  FillSpec fill;
  DischargeSpec discharge;
  OutputSpec output;

  /// Index of a material by name; throws silo::InvalidParameters naming it if absent.
  std::size_t MaterialIndex(const std::string& name) const;
  bool IsValid(std::string* error) const;
};

/// Table 1 of the paper as a named default: PMMA-like particles, E = 3000 "GPa" and G = 1064
/// "GPa" as printed (nu = E/2G - 1 = 0.41), rho = 1190, mu = 0.5, e = 0.85, k = 0.2e6 J/m^3,
/// b = 20 mm, theta = 10 deg, d = 0.5 mm, air. The printed moduli are probably MPa; see
/// studies/scenes/ for the variants.
HopperScene PaperScene();

}  // namespace silo::hopper
