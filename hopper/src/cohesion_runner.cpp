#include "silo/hopper/cohesion_runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "silo/calibration/discharge_rate.hpp"
#include "silo/calibration/outflow_curve.hpp"
#include "silo/calibration/tomas_fit.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/checkpoint_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/run_cache.hpp"
#include "silo/hopper/run_fit.hpp"
#include "silo/hopper/run_record.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {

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
  const calibration::DischargeCurve discharge =
      calibration::ReadDischargeCurve(dir + "/timeseries.csv");
  const bool discharged = !discharge.mass.empty() && discharge.mass.back() > 0;
  r.mass_flow_bulk =
      discharged ? calibration::BulkMassFlow(discharge, options.bulk_lower, options.bulk_upper).rate
                 : 0.0;
  if (r.arched) {
    r.b_min = scene.geometry.outlet_diameter;  // no discharge: b_min >= b
    return r;
  }
  if (!options.fit_tomas) return r;
  std::string note;
  const auto fitted = FitTomasToRun(s, dir, &note);
  if (!fitted)
    throw calibration::CalibrationError("the DEM run at k = " + std::to_string(k) + ": " + note);
  r.t76 = fitted->t76;
  r.b_min = fitted->b_min;
  r.v_st = fitted->v_st;
  return r;
}

}  // namespace

calibration::CohesionRunner MakeDemCohesionRunner(const HopperScene& scene,
                                                  CohesionRunnerOptions options) {
  if (options.replicates < 1)
    throw InvalidParameters("replicates = " + std::to_string(options.replicates) +
                            ": must be >= 1");
  return [scene, options](double k) {
    std::vector<calibration::CohesionRunResult> runs;
    for (int i = 0; i < options.replicates; ++i)
      runs.push_back(RunOnce(scene, k, scene.fill.seed + static_cast<std::uint64_t>(i), options));
    return calibration::AverageReplicates(runs);
  };
}

}  // namespace silo::hopper
