#include "silo/hopper/cohesion_runner.hpp"
#include "silo/hopper/run_record.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "silo/calibration/discharge_rate.hpp"
#include "silo/calibration/outflow_curve.hpp"
#include "silo/calibration/tomas_fit.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/checkpoint_file.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/run_cache.hpp"
#include "silo/hopper/run_fit.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {

HopperScene WithCohesion(const HopperScene& scene, double k, bool wall_cohesion_follows) {
  HopperScene s = scene;
  // A scene without a cohesion model gets LIGGGHTS' sjkr, else k would have no effect.
  if (s.cohesion_model == dem::CohesionChoice::kNone && k > 0) s.cohesion_model = dem::CohesionChoice::kSjkr;
  s.particle_particle.cohesion_energy_density = k;
  if (wall_cohesion_follows) s.particle_wall.cohesion_energy_density = k;
  s.name = fmt::format("{}_k{:.4g}", scene.name, k);
  return s;
}

tomas::OutflowParameters TomasParametersOf(const HopperScene& scene, double porosity) {
  tomas::OutflowParameters p;
  p.outlet_width = scene.geometry.outlet_diameter;  // b: outlet diameter, or the slot width
  p.hopper_half_angle = scene.geometry.half_angle;
  p.shape = scene.geometry.IsSlot() ? tomas::HopperShape::kWedge : tomas::HopperShape::kCone;
  // Plane flow: TOMAS' wedge gives the mass flow per slot_length; the DEM slot's is the depth.
  if (scene.geometry.IsSlot()) p.slot_length = scene.geometry.depth;
  p.particle_diameter = scene.particles.MeanDiameter();
  p.particle_density = scene.materials.at(scene.MaterialIndex(scene.particles.material)).density;
  p.porosity = porosity;
  p.fluid_viscosity = scene.drag ? scene.fluid.viscosity : 0.0;
  p.fluid_density = scene.drag ? scene.fluid.density : 0.0;
  p.drag = scene.drag ? tomas::DragLaw::kLaminar : tomas::DragLaw::kNone;
  return p;
}

namespace {

// One DEM run at k with the given fill seed, reduced to the quantities.
calibration::CohesionRunResult RunOnce(const HopperScene& scene, double k, std::uint64_t seed,
                                       const CohesionRunnerOptions& options) {
  HopperScene s = WithCohesion(scene, k, options.wall_cohesion_follows);
  s.fill.seed = seed;
  if (seed != scene.fill.seed) s.name += fmt::format("_seed{}", seed);
  const std::string dir = RunOrReuse(s, options.cache_dir, options.threads, options.progress).dir;
  const RunRecord record = ReadRunRecordIn(dir);
  calibration::CohesionRunResult r;
  r.k = k;
  r.arched = record.arched;
  r.mass_flow = std::max(0.0, record.mass_flow_steady);
  // A run that arched before discharging anything has a bulk rate of zero.
  const calibration::DischargeCurve discharge = calibration::ReadDischargeCurve(dir + "/timeseries.csv");
  const bool discharged = !discharge.mass.empty() && discharge.mass.back() > 0;
  r.mass_flow_bulk = discharged ? calibration::BulkMassFlow(discharge, options.bulk_lower, options.bulk_upper).rate : 0.0;
  if (r.arched) {
    r.b_min = scene.geometry.outlet_diameter;  // no discharge: b_min >= b
    return r;
  }
  if (!options.fit_tomas) return r;
  std::string note;
  const auto fitted = FitTomasToRun(s, dir, &note);
  if (!fitted) throw calibration::CalibrationError("the DEM run at k = " + std::to_string(k) + ": " + note);
  r.t76 = fitted->t76;
  r.b_min = fitted->b_min;
  r.v_st = fitted->v_st;
  return r;
}

}  // namespace

calibration::CohesionRunner MakeDemCohesionRunner(const HopperScene& scene, CohesionRunnerOptions options) {
  if (options.replicates < 1)
    throw InvalidParameters("replicates = " + std::to_string(options.replicates) + ": must be >= 1");
  return [scene, options](double k) {
    std::vector<calibration::CohesionRunResult> runs;
    for (int i = 0; i < options.replicates; ++i)
      runs.push_back(RunOnce(scene, k, scene.fill.seed + static_cast<std::uint64_t>(i), options));
    return calibration::AverageReplicates(runs);
  };
}

}  // namespace silo::hopper
