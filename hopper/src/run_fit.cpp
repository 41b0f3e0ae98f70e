#include "silo/hopper/run_fit.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "silo/calibration/outflow_curve.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/hopper/run_record.hpp"
#include "silo/hopper/scene_variants.hpp"

namespace silo::hopper {

std::optional<calibration::TomasFitResult> FitTomasToRun(const HopperScene& scene,
                                                         const std::string& dir, std::string* note,
                                                         RunFitWindow* chosen) {
  const RunRecord record = ReadRunRecordIn(dir);
  if (record.arched) {
    *note = "the run arched (summary.json: arched), so there is no outflow to fit";
    return std::nullopt;
  }
  calibration::CurveColumns columns;
  RunFitWindow used;
  if (record.stationary_found) {
    columns.t_max = record.stationary_end;
    used.stationary = true;
  } else {
    const CsvTable ts = CsvTable::Read(dir + "/timeseries.csv");
    const auto t = ts.ColumnValues("t"), m = ts.ColumnValues("discharged_mass");
    const double total = record.initial_mass;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (m[i] >= 0.8 * total) {
        columns.t_max = t[i];
        break;
      }
  }
  const double measured = record.outlet_porosity;
  const double porosity = measured > 0 ? std::clamp(measured, 0.3, 0.95) : 0.45;
  used.t_max = columns.t_max;
  used.porosity = porosity;
  used.porosity_measured = measured > 0;
  if (chosen != nullptr) *chosen = used;
  try {
    const calibration::OutflowCurveData data =
        calibration::ReadOutflowCurve(dir + "/timeseries.csv", columns);
    return calibration::FitTomas(data, TomasParametersOf(scene, porosity));
  } catch (const calibration::CalibrationError& e) {
    *note = e.what();
    return std::nullopt;
  }
}

}  // namespace silo::hopper
