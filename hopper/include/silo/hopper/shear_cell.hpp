// A virtual Jenike shear tester in the DEM (issue 14): the material of a hopper scene sheared in a
// periodic cell, giving the points of a shear-test file (docs/jenike.md) that the Jenike chain
// turns into yield loci, the flow function, ff and b_min.
//
// The cell. A box periodic in x and y (width L) between two rough walls: jammed random monolayers
// of glued grains of the bulk's diameter and material (a grain of the bottom layer never moves;
// the top layer moves rigidly). Glued layers rather than frictional flat walls: a flat wall with
// the particles' friction lets the sample slip at the wall (spheres on a flat wall mobilise less
// than the internal friction), so the test would measure wall friction; a layer of grains forces
// the failure into the bulk, as the profiled lid and base of a Jenike cell do. Gravity is off:
// the stresses tested are ~100 Pa, the order of rho_b g H over the cell itself, so with gravity the
// normal stress would vary by a large factor across the sample.
//
// The servo. The top layer is a lid of the grains' mass m under the target load and a damper:
// m dv_z/dt = F_top - sigma_target L^2 - c v_z (F_top: the contact force of the bulk on the lid),
// integrated between DEM steps, speed capped at compaction_speed. c = 2 zeta sqrt(K m), K = M L^2/h
// the sample's stiffness under the lid (constrained modulus M ~ k_n/d from the Hertz stiffness at
// the contact force sigma d^2, plus the sjkr equilibrium overlap), zeta = servo_damping_ratio.
// A first-order velocity servo v_z = G (sigma_top - sigma_target) was tried first and dropped: with
// M/sigma ~ 300 its lag under dilatancy gave normal-stress errors of tens of per cent at I = 1e-3.
// Relaxation (load changes, consolidation) lasts multiples of tau_s = servo_wave_times
// compressional wave transit times h sqrt(rho_b/M).
//
// Shear. The top layer moves along x at V = I h / (d sqrt(rho_p/sigma)), from the requested
// inertial number I = gamma_dot d sqrt(rho_p/sigma) (gamma_dot = V/h, h the gap between the layer
// centre planes). I above max_inertial_number (1e-3: quasi-static) is refused unless
// allow_fast_shear, which adds a warning to the result.
//
// Procedure per consolidation level (Jenike/Schulze): consolidate (the first level only: the lid
// comes down on the loose fill), pre-shear at sigma_pre to steady state (pre_shear_strain; the
// last quarter gives the pre-shear point, its drift against the quarter before says whether it
// was steady; the bulk density is that of the middle slab of the cell, 1.5 d away from each
// layer), save the state; then per shear point: restore the pre-sheared state, stop, lower the
// normal stress to sigma_shear (relax_servo_times servo times), shear to failure (failure_strain),
// peak of the smoothed shear stress. The next level starts from the previous pre-sheared state
// (the pre-shear to steady state erases the history). Wall test: the bottom layer replaced by a
// flat plane of the hopper's wall material (pair properties particle_wall), the sample sheared
// over it at each wall normal stress in decreasing order (as in a Jenike wall test), steady
// sliding shear stress of each.
//
// Stresses: sigma = (F_z,top - F_z,bottom) / (2 L^2), tau = (F_x,bottom - F_x,top) / (2 L^2), the
// forces of the bulk on the two layers (their mean halves the inertial noise).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "silo/dem/contact_model.hpp"
#include "silo/dem/material.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

inline constexpr double kQuasiStaticInertialNumber = 1e-3;

struct ShearCellGeometry {
  double width_diameters = 8.0;    ///< L / d_mean, periodic in x and y (>= 4)
  double height_diameters = 10.0;  ///< bulk height at solid fraction 0.6 (sets the count) (>= 4)
  std::size_t count = 0;           ///< bulk particles; 0 = from height_diameters
  std::uint64_t seed = 1;
  bool IsValid(std::string* error) const;
};

struct ShearProcedure {
  std::vector<double> pre_shear_stresses;  ///< sigma_pre per level [Pa], increasing
  std::vector<double> shear_fractions{0.25, 0.5,
                                      0.75};  ///< sigma_shear / sigma_pre, increasing in (0, 1)
  double inertial_number = kQuasiStaticInertialNumber;  ///< I of every shear phase [-]
  double max_inertial_number = kQuasiStaticInertialNumber;
  bool allow_fast_shear = false;        ///< accept I > max_inertial_number (a warning)
  double pre_shear_strain = 0.5;        ///< shear displacement / h of each pre-shear [-]
  double failure_strain = 0.15;         ///< shear displacement / h of each shear to failure [-]
  double samples_per_strain = 400;      ///< CSV rows (block averages) per unit strain
  double smoothing_samples = 5;         ///< running mean (samples) for the peak [-]
  double servo_wave_times = 20;         ///< servo relaxation time tau_s in wave transit times [-]
  double servo_damping_ratio = 1.0;     ///< damping of the lid on the sample's stiffness [-]
  double relax_servo_times = 6;         ///< lowering the load: servo times before shearing [-]
  double compaction_speed = 0.05;       ///< top layer speed limit while consolidating [m/s]
  double max_consolidation_time = 1.0;  ///< [s]
  std::vector<double> wall_stresses;    ///< wall test sigma_w [Pa], decreasing; empty: none
  double wall_strain_per_point = 0.3;   ///< sliding displacement / h at each wall stress [-]
  bool IsValid(std::string* error) const;
};

/// The material and contact model of a hopper scene in a shear cell.
struct ShearCellScene {
  std::string name = "shear_cell";
  std::string source;        ///< file it was read from
  std::string hopper_scene;  ///< the hopper scene the material comes from (informative)
  dem::Material particle_material;
  dem::Material wall_material;
  double diameter_min = 1e-3, diameter_max = 1e-3;  ///< [m]
  dem::PairProperties particle_particle;
  dem::PairProperties particle_wall;
  dem::CohesionChoice cohesion_model = dem::CohesionChoice::kSjkr;
  dem::RollingChoice rolling = dem::RollingChoice::kNone;
  TimeSpec time;
  ShearCellGeometry cell;
  ShearProcedure procedure;
  double MeanDiameter() const { return 0.5 * (diameter_min + diameter_max); }
  bool IsValid(std::string* error) const;
};

/// The particles, materials, contact model and time step of `scene` (drag is not used: a shear
/// test is quasi-static), with the given cell and procedure.
ShearCellScene MakeShearCellScene(const HopperScene& scene, const ShearCellGeometry& cell,
                                  const ShearProcedure& procedure);

/// One block average of a shear phase (a CSV row).
struct ShearSample {
  double time = 0;          ///< since the start of the phase [s]
  double displacement = 0;  ///< shear displacement of the top layer [m]
  double strain = 0;        ///< displacement / h [-]
  double sigma = 0;         ///< normal stress [Pa]
  double tau = 0;           ///< shear stress [Pa]
  double gap = 0;           ///< h, distance between the layer centre planes [m]
};

struct ShearRun {
  std::string label;           ///< e.g. "level1_pre_shear", "level1_shear2", "wall3"
  double sigma_target = 0;     ///< [Pa]
  double shear_speed = 0;      ///< V [m/s]
  double inertial_number = 0;  ///< I with the gap at the start of shearing [-]
  std::vector<ShearSample> curve;
  double sigma = 0;         ///< normal stress of the result point: steady mean or at the peak [Pa]
  double tau = 0;           ///< steady mean (pre-shear, wall) or peak (shear to failure) [Pa]
  double peak_strain = 0;   ///< strain of the peak (shear to failure) [-]
  double steady_drift = 0;  ///< relative change of tau/sigma, last quarter vs the one before [-]
  bool peak_inside =
      true;  ///< the peak came before the end of the run (else the run was too short)
  double bulk_density = 0;  ///< middle slab, mean over the evaluated part [kg/m^3]
  std::int64_t steps = 0;   ///< DEM steps of this run incl. its relaxation
};

struct ShearLevelResult {
  ShearRun pre_shear;
  std::vector<ShearRun> shear;  ///< per shear fraction, sigma increasing
};

struct ShearTestResult {
  std::string name;
  std::vector<ShearLevelResult> levels;
  std::vector<ShearRun> wall;  ///< wall test points, in the order run (sigma_w decreasing)
  std::size_t bulk_particles = 0;
  std::size_t wall_grains = 0;  ///< grains in the two glued layers
  double cell_width = 0;        ///< L [m]
  double time_step = 0;         ///< [s]
  double particle_steps = 0;    ///< sum of particles x steps over all runs [-]
  double wall_seconds = 0;
  double max_inertial_number = 0;  ///< largest I of all shear phases [-]
  std::vector<std::string> warnings;
};

struct ShearRunOptions {
  int threads = 1;
  /// Called with a line of progress (phase, stress, time) at the start of each phase.
  std::function<void(const std::string&)> progress;
  const std::atomic<bool>* stop_requested = nullptr;  ///< set: throws silo::Interrupted
};

/// Inertial number I = gamma_dot d sqrt(rho_p / sigma) [-].
double InertialNumber(double shear_rate, double diameter, double particle_density, double sigma);
/// The shear speed V [m/s] that gives inertial number I over the gap h [m].
double ShearSpeedForInertialNumber(double inertial_number, double gap, double diameter,
                                   double particle_density, double sigma);

/// Runs the whole procedure. Throws InvalidParameters for an invalid scene (incl. I above the
/// limit without allow_fast_shear), StabilityError if the DEM fails, Interrupted when stopped.
ShearTestResult RunShearTests(const ShearCellScene& scene, const ShearRunOptions& options = {});

}  // namespace silo::hopper
