#include "silo/hopper/cohesion_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "silo/calibration/discharge_rate.hpp"
#include "silo/calibration/outflow_curve.hpp"
#include "silo/calibration/tomas_fit.hpp"
#include "silo/core/error.hpp"
#include "silo/core/input_table.hpp"
#include "silo/core/units.hpp"
#include "silo/core/validation.hpp"
#include "silo/hopper/cohesion_runner.hpp"
#include "silo/hopper/scene_variants.hpp"

namespace silo::hopper {

namespace {

bool IsQuantity(const std::string& name) {
  for (const auto& q : calibration::CohesionQuantities())
    if (name == q.name) return true;
  return false;
}

std::string QuantityNames() {
  std::string names;
  for (const auto& q : calibration::CohesionQuantities())
    names += (names.empty() ? "" : ", ") + std::string(q.name);
  return names;
}

nlohmann::json RunJson(const calibration::CohesionRunResult& run) {
  nlohmann::json j = {{"k", run.k},
                      {"arched", run.arched},
                      {"replicates", run.replicates},
                      {"arched_replicates", run.arched_replicates}};
  for (const auto& q : calibration::CohesionQuantities()) {
    j[q.name] = run.*q.value;
    j[std::string(q.name) + "_stderr"] = run.*q.stderr_of_mean;
  }
  return j;
}

}  // namespace

bool CohesionCalibrationStudy::Matches(const std::string& quantity) const {
  return std::find(match.begin(), match.end(), quantity) != match.end();
}
bool CohesionCalibrationStudy::MatchesTomas() const {
  return Matches("t76") || Matches("b_min") || Matches("v_st");
}

CohesionCalibrationStudy ReadCohesionCalibrationStudy(const std::string& path) {
  const InputTable t = InputTable::ParseFile(path);
  CohesionCalibrationStudy s;
  s.source = path;
  const std::string scene = t.RequireString("scene");
  s.scene_path = (std::filesystem::path(path).parent_path() / scene).string();
  if (!std::filesystem::exists(s.scene_path)) t.Fail("scene", "no such file: " + s.scene_path);
  s.strategy = t.GetChoice("strategy", {"surrogate", "direct", "both"}, s.strategy);
  s.fit.k_min = ReadQuantity(t, "k_min", Dimension::kEnergyDensity, s.fit.k_min);
  s.fit.k_max = ReadQuantity(t, "k_max", Dimension::kEnergyDensity, s.fit.k_max);
  s.fit.surrogate_points =
      static_cast<int>(t.GetInt("surrogate_points", s.fit.surrogate_points, 2, 1000));
  s.max_dem_runs = static_cast<int>(t.GetInt("max_runs", s.max_dem_runs, 1, 100000));
  s.replicates = static_cast<int>(t.GetInt("replicates", s.replicates, 1, 1000));
  s.fit.max_runs = s.max_dem_runs / s.replicates;
  s.fit.k_tolerance = t.GetDouble("k_tolerance", s.fit.k_tolerance);
  s.fit.check_mismatch = t.GetDouble("check_mismatch", s.fit.check_mismatch);
  s.wall_cohesion_follows = t.GetBool("wall_cohesion_follows", s.wall_cohesion_follows);
  s.relative_sigma_floor = t.GetDouble("relative_sigma_floor", s.relative_sigma_floor);
  s.target_porosity = t.GetDouble("target_porosity", s.target_porosity);
  s.bulk_lower = t.GetDouble("bulk_lower", s.bulk_lower);
  s.bulk_upper = t.GetDouble("bulk_upper", s.bulk_upper);
  if (t.Has("match")) {
    s.match.clear();
    std::stringstream list(t.GetString("match", ""));
    std::string name;
    while (std::getline(list, name, ',')) {
      if (!IsQuantity(name))
        t.Fail("match", "unknown quantity '" + name + "'; use " + QuantityNames());
      s.match.push_back(name);
    }
  }
  t.RejectUnknownKeys();
  if (s.max_dem_runs < (s.fit.surrogate_points + 1) * s.replicates)
    t.Fail("max_runs", fmt::format("must allow (surrogate_points + 1) x replicates = {} DEM runs",
                                   (s.fit.surrogate_points + 1) * s.replicates));
  std::string message;
  if (!s.fit.IsValid(&message)) {
    const auto [field, rule] = SplitValidationMessage(message);
    if (t.Has(field)) t.Fail(field, rule);
    throw InputError(InputLocation{path, 0}, field, "", message);
  }
  if (!(s.relative_sigma_floor > 0)) t.Fail("relative_sigma_floor", "must be > 0");
  if (!(s.target_porosity > 0 && s.target_porosity < 1))
    t.Fail("target_porosity", "must be in (0, 1)");
  if (!(s.bulk_lower >= 0 && s.bulk_lower < s.bulk_upper))
    t.Fail("bulk_lower", "must be in [0, bulk_upper)");
  if (!(s.bulk_upper <= 1)) t.Fail("bulk_upper", "must be in (bulk_lower, 1]");
  return s;
}

TargetValue CombineReplicates(const std::vector<double>& values, const std::vector<double>& errors,
                              double relative_floor) {
  TargetValue t;
  t.per_curve = values;
  if (values.empty()) return t;
  const double n = static_cast<double>(values.size());
  for (double v : values) t.value += v / n;
  double var = 0, err = 0;
  for (double v : values) var += (v - t.value) * (v - t.value);
  for (double e : errors) err += e / n;
  const double sem = values.size() > 1 ? std::sqrt(var / (n - 1) / n) : 0.0;
  t.sigma = std::max({sem, err / std::sqrt(n), relative_floor * std::abs(t.value)});
  return t;
}

calibration::CohesionTarget BuildCohesionTarget(const CohesionCalibrationStudy& study,
                                                const HopperScene& scene,
                                                const std::vector<std::string>& curves,
                                                std::optional<double> mass_flow,
                                                std::optional<double> b_min,
                                                std::string* json_text) {
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>>
      per_curve;  // values, errors
  for (const std::string& path : curves) {
    if (study.MatchesTomas()) {
      const calibration::TomasFitResult fit = calibration::FitTomas(
          calibration::ReadOutflowCurve(path), TomasParametersOf(scene, study.target_porosity));
      per_curve["t76"].first.push_back(fit.t76);
      per_curve["t76"].second.push_back(fit.t76_stderr);
      per_curve["b_min"].first.push_back(fit.b_min);
      // A fitted b_min at its bound has no meaningful error: at least 1 % of the outlet.
      per_curve["b_min"].second.push_back(
          std::max(fit.b_min_stderr, 0.01 * scene.geometry.outlet_diameter));
      per_curve["v_st"].first.push_back(fit.v_st);
      per_curve["v_st"].second.push_back(0.0);
    }
    if (study.Matches("mass_flow_bulk")) {
      const calibration::BulkRate bulk = calibration::BulkMassFlow(
          calibration::ReadDischargeCurve(path), study.bulk_lower, study.bulk_upper);
      per_curve["mass_flow_bulk"].first.push_back(bulk.rate);
      per_curve["mass_flow_bulk"].second.push_back(bulk.standard_error);
    }
  }
  if (study.Matches("mass_flow") && !mass_flow)
    throw InputError(
        InputLocation{study.source, 0}, "match", "mass_flow",
        "a target curve has no steady mass flow of its own: give --target-mass-flow, or match "
        "mass_flow_bulk (computed from the curve's discharged_mass)");
  calibration::CohesionTarget target;
  nlohmann::json j = nlohmann::json::object();
  for (const auto& q : calibration::CohesionQuantities()) {
    if (!study.Matches(q.name)) continue;
    const auto it = per_curve.find(q.name);
    if (it == per_curve.end()) continue;
    const TargetValue v =
        CombineReplicates(it->second.first, it->second.second, study.relative_sigma_floor);
    target.*q.target = v.value;
    target.*q.sigma = v.sigma;
    j[q.name] = {{"value", v.value}, {"sigma", v.sigma}, {"per_curve", v.per_curve}};
  }
  target.curves = static_cast<int>(curves.size());
  const auto given = [&](const std::optional<double>& value, const char* name) {
    if (!value) return;
    for (const auto& q : calibration::CohesionQuantities())
      if (std::string(q.name) == name) {
        target.*q.target = *value;
        target.*q.sigma = study.relative_sigma_floor * std::abs(*value);
        j[name] = {{"value", *value}, {"sigma", target.*q.sigma}, {"given", true}};
      }
  };
  given(mass_flow, "mass_flow");
  given(b_min, "b_min");
  if (json_text != nullptr) *json_text = j.dump();
  return target;
}

std::string CohesionFitJson(const calibration::CohesionFitResult& r, int replicates) {
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& run : r.runs) runs.push_back(RunJson(run));
  const nlohmann::json j = {{"strategy", r.strategy},
                            {"k", r.k},
                            {"log_k_stderr", r.log_k_stderr},
                            {"k_interval_1sigma", r.k_interval_1sigma},
                            {"k_interval_2sigma", r.k_interval_2sigma},
                            {"interval_reaches_range_end", r.interval_reaches_range_end},
                            {"mismatch", r.mismatch},
                            {"k_evaluations", r.dem_runs},
                            {"dem_runs", r.dem_runs * replicates},
                            {"within_budget", r.within_budget},
                            {"note", r.note},
                            {"final_run", RunJson(r.final_run)},
                            {"runs", runs}};
  return j.dump();
}

std::vector<calibration::CohesionFitResult> CalibrateCohesion(
    const CohesionCalibrationStudy& study, const HopperScene& scene,
    const calibration::CohesionTarget& target, const std::string& cache_dir, int threads,
    bool fit_tomas) {
  CohesionRunnerOptions options;
  options.cache_dir = cache_dir;
  options.threads = threads;
  options.wall_cohesion_follows = study.wall_cohesion_follows;
  options.replicates = study.replicates;
  options.fit_tomas = study.MatchesTomas() || fit_tomas;
  options.bulk_lower = study.bulk_lower;
  options.bulk_upper = study.bulk_upper;
  const calibration::CohesionRunner runner = MakeDemCohesionRunner(scene, options);
  std::vector<calibration::CohesionFitResult> results;
  if (study.strategy != "direct")
    results.push_back(calibration::FitCohesionSurrogate(runner, target, study.fit));
  if (study.strategy != "surrogate")
    results.push_back(calibration::FitCohesionDirect(runner, target, study.fit));
  return results;
}

}  // namespace silo::hopper
