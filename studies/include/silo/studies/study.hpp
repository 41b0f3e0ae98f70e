// A study: one base scene, a list of cases (each a set of overrides: cohesion energy density,
// outlet diameter, ...), and what to compute for them: the discharge of every case with a TOMAS
// fit, and optionally the minimum outlet b_min of chosen cases by reducing the outlet at constant
// half-angle until no outflow (the paper's criterion), by bisection, reporting b_min/b with its
// bracket. A bisection run counts as arched if the no-flow criterion fires, or if less than 10 %
// of the fill has left within max_time. Every DEM run is cached by the content of its inputs (the
// full scene), so a rerun only runs what changed and an interrupted study resumes (a run with a
// checkpoint but no summary is resumed from its checkpoint).
//
// Study file (TOML), paths relative to it:
//   name = "paper_reduced"
//   scene = "scenes/paper_small.toml"
//   threads = 1                    # OpenMP threads per DEM run
//   jobs = 2                       # DEM runs at once (cases, points of a reduction round)
//   seed_offset = 0                # added to every fill seed: a replicate of the whole study
//   engine = "silo"                # or "liggghts": every DEM run through LIGGGHTS
//   (docs/liggghts.md) processes = 1                  # MPI processes per LIGGGHTS run
//   allow_missing = ["drag"]       # liggghts: run without the scene's Kaskas air drag (recorded)
//   [[case]]                       # one per cohesion level, outlet, ...
//   name = "k1"
//   cohesion_energy_density = 3.5e3   # J/m^3, particle-particle and particle-wall
//   outlet_diameter = "10 mm"         # optional; the cone extends at the same half-angle
//   youngs_modulus = "5 MPa"          # optional; all materials
//   rescale_cohesion = true           # with youngs_modulus: k x (E_case/E_base)^(2/3), the same
//                                     # sjkr pull-off force (pull-off ~ k^3 / E^2)
//   step_fraction = 0.2               # optional; dt as a fraction of the time-step bound
//   fill_height = "15 mm"             # optional; fewer particles
//   max_time = 0.25                   # optional; the discharge's max_time [s]
//   drag = false                      # optional; air drag on/off
//   label = "calibrated to Table 2"   # optional; shown in the report
//   group = "calibrated"              # optional; rows of one reading of Table 1: the report
//                                     # names "floor", "literal" (Table 1 at 3 GPa, rescaled),
//                                     # "calibrated" and "scaled" (from calibrated k3)
//   paper_b_min_over_b = 0.73         # optional; the paper's Table 2 value for this level
//   paper_cohesion_energy_density = 3.3e6   # optional; the paper's Table 1 k [J/m^3]
//   discharge = false                 # optional; only the outlet reduction of this case
//   bmin_start = [0.65, 0.8]          # optional, with [bmin] seeds: outlets tried first [- of b]
//   bmin_seeds = 2                    # optional: this case's seeds, max_seeds, max_runs (e.g.
//   bmin_max_seeds = 4                #   fewer for a case whose runs are large)
//   bmin_max_runs = 12
//   [bmin]                          # optional
//   cases = ["k1", "k2", "k3"]
//   lower_fraction = 0.05           # smallest outlet tried, as a fraction of the case's outlet
//   iterations = 4                  # bisection steps after the bracket
//   no_flow_hold = 0.05             # [s] the paper's criterion (paper: 10 s)
//   max_time = 0.15                 # [s] per bisection run
//   fill_height_factor = 2.5        # fill to 2.5 b' above the outlet (0: the case's fill)
//   scale = "log"                   # bisect on ln b ("linear": on b)
//   seed_from_previous = false      # start at the previous case's arching outlet
//   points_per_round = 0            # outlets per round (0: jobs when seeded, else 1 per case)
//   # Replicate fills (issue 33, outlet_reduction.hpp): every outlet with several fill seeds,
//   # P(arch | ln b') fitted, b50 with its interval. Without `seeds`: single runs as above.
//   seeds = 4                       # fill seeds per outlet tried
//   max_seeds = 8                   # adaptive: more seeds where the verdicts are mixed
//   max_runs = 0                    # per case: no new outlets after this many runs (0: none)
//   model = "logistic"              # P(arch | ln b'): "logistic", "probit" or "rate" (per grain)
//   exposure = 12000                # rate model: the grains N* at which b50 is stated
//   confidence = 0.9                # of the b50 interval (profile likelihood)
//   cap = 0.4                       # [s] undecided runs go on up to the cap (default max_time)
//   undecided = "fraction"          # undecided at the cap: "fraction", "rate" or "flowed"
//   undecided_fraction = 0.1        # "fraction": arched if less than this of the fill left
//   undecided_rate = 0.1            # "rate": arched if late/early mass flow is below this
//   replay_holds = [0.05, 0.2]      # [s] b50 again from the same runs with shorter holds
//   replay_windows = [0.15, 0.4]    # [s] ... and windows (default: max_time and the cap)
//   [shear_test]                    # optional: the virtual Jenike shear test of cases' material
//   scene = "scenes/shear_paper_demo.toml"   # and Jenike's b_min beside the outlet reduction's
//   cases = ["floor", "k1", "k2", "k3"]      # (study_shear_test.hpp)
//   [speed_vs_error]                # optional: every other case against a reference case
//   reference = "reference"
//   tolerance = 0.05                # the error accepted for the recommendation [-]
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "silo/hopper/outlet_reduction.hpp"
#include "silo/hopper/run_cache.hpp"
#include "silo/hopper/scene.hpp"
#include "silo/hopper/scene_variants.hpp"
#include "silo/studies/study_shear_test.hpp"

namespace silo::studies {

using hopper::BminResult;
using hopper::BminSpec;
using hopper::RunEngine;

struct StudyCase {
  std::string name;
  std::optional<double> cohesion_energy_density;  ///< [J/m^3]
  std::optional<double> outlet_diameter;          ///< [m]
  std::optional<double> youngs_modulus;           ///< [Pa]
  bool rescale_cohesion = false;        ///< with youngs_modulus: keep the sjkr pull-off force
  std::optional<double> step_fraction;  ///< [-]
  std::optional<double> fill_height;    ///< [m]
  std::optional<double> max_time;       ///< discharge max_time [s] (a slow level needs longer)
  std::optional<bool> drag;
  std::string label;                         ///< shown in the report (e.g. "calibrated to Table 2")
  std::string group;                         ///< rows of one reading of Table 1 ("literal", ...)
  std::optional<double> paper_b_min_over_b;  ///< the paper's Table 2 value for this level [-]
  std::optional<double> paper_cohesion_energy_density;  ///< the paper's Table 1 k [J/m^3]
  bool discharge = true;                                ///< false: only its outlet reduction is run
  /// Replicate reductions: the outlets tried first, as fractions of b, instead of the smallest
  /// (the reduction goes beyond them where every seed agrees) [-].
  std::vector<double> bmin_start;
  int bmin_seeds = 0, bmin_max_seeds = 0, bmin_max_runs = 0;  ///< this case's own (0: [bmin]'s)
};

struct SpeedVsErrorSpec {
  std::string reference;
  double tolerance = 0.05;  ///< relative error accepted for the recommendation [-]
};

struct SpeedVsErrorRow {
  std::string name;
  double wall_time_s = 0, particle_steps = 0;                     ///< cost [s], [-]
  double error_mass_flow = 0, error_v_outlet = 0, error_t76 = 0;  ///< relative to the reference [-]
  double error_b_min = 0;                                         ///< |b_min - b_min_ref| / b [-]
  bool comparable = true;  ///< false if this case or the reference arched or has no fit
  double worst = 0;        ///< largest of the errors [-]
};

struct Study {
  std::string name = "study";
  std::string source;
  std::string scene_path;
  HopperScene base;
  int threads = 1;      ///< OpenMP threads per DEM run
  int jobs = 1;         ///< DEM runs at once (run_pool.hpp)
  int seed_offset = 0;  ///< added to the base scene's fill seed (an independent replicate study)
  RunEngine engine;     ///< engine = "silo" | "liggghts", processes (run_cache.hpp)
  std::vector<StudyCase> cases;
  std::optional<BminSpec> bmin;
  std::optional<SpeedVsErrorSpec> speed_vs_error;
  std::optional<ShearTestSpec> shear_test;
  /// Outlet-reduction cases whose every evaluated outlet is run again with the case's full fill
  /// (fill_height_factor = 0), to measure that the short-fill rule gives the same bracket
  /// (`silo study --check-fill CASE`).
  std::vector<std::string> fill_check_cases;
};

/// One outlet of a fill check: the outcome with the short fill and with the full fill.
struct FillCheckPoint {
  double outlet = 0;  ///< [m]
  bool arched_short = false, arched_full = false;
};
struct FillCheck {
  std::string name;
  std::vector<FillCheckPoint> points;
  bool same_bracket = false;  ///< every outcome agrees: the full fill takes the same path
  double particles_short = 0, particles_full = 0;            ///< summed over the runs [-]
  double particle_steps_short = 0, particle_steps_full = 0;  ///< DEM work [-]
};

Study ReadStudy(const std::string& path);

/// Moves every fill seed of the study by `offset` more (seed_offset += offset).
void AddSeedOffset(Study& study, int offset);

/// Multiplies every positive run budget of the replicate reduction (cases' bmin_max_runs,
/// [bmin] max_runs) by `factor` >= 1.
void ScaleReplicateBudgets(Study& study, int factor);

/// Leaves out the cases of these groups (StudyCase::group) from the discharges, [bmin] and
/// [shear_test]; throws InputError for a group no case has.
void SkipGroups(Study& study, const std::vector<std::string>& groups);

/// The base scene with a case's overrides (through scene_variants: k, then the outlet, then the
/// modulus, then the rest).
HopperScene ApplyCase(const HopperScene& base, const StudyCase& c);

struct CaseResult {
  std::string name;
  std::string run_dir;
  bool arched = false;
  double v_outlet_steady = 0, mass_flow_steady = 0, outlet_porosity = 0, t76_measured = 0;  ///< SI
  /// Over 20-70 % of the discharged mass (discharge_rate.hpp): defined for bursty flows that have
  /// no stationary window (the paper's k3): the bulk rate and the mean outlet velocity there.
  bool bulk = false;
  double mass_flow_bulk = 0, v_outlet_bulk = 0;  ///< [kg/s], [m/s]
  bool fitted = false;
  double t76 = 0, t76_stderr = 0, b_min = 0, b_min_stderr = 0, rms = 0, r2 = 0;  ///< TOMAS fit, SI
  double v_st_fit = 0;
  /// TOMAS predicted without fitting: b_min from this case's outlet reduction, the measured outlet
  /// porosity, t76 from geometry and drag (the paper's Fig. 4 lines).
  bool predicted = false;
  double b_min_reduction = 0, v_st_predicted = 0, t76_predicted = 0,
         mass_flow_predicted = 0;  ///< SI
  double wall_time_s = 0, particle_steps_per_second = 0;
  std::string fit_note;
};

struct StudyResult {
  std::vector<CaseResult> cases;
  std::vector<BminResult> bmin;
  std::vector<FillCheck> fill_checks;
  std::vector<SpeedVsErrorRow> speed_vs_error;
  std::vector<ShearTestCaseResult> shear_tests;  ///< per (case, seed) of [shear_test]
  std::string recommendation;  ///< the cheapest case within the tolerance, and why
  int dem_runs = 0, cached_runs = 0;
  double wall_time_s = 0;
  double particle_steps = 0;  ///< DEM work of every run in the study's run folder [-]
};

/// Runs (or reuses) everything and writes DIR/study.json; DIR/runs/<hash>/ hold the runs.
StudyResult RunStudy(const Study& study, const std::string& out_dir, bool progress);

}  // namespace silo::studies
