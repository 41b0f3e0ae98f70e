#include "silo/hopper/arching_calibration.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "silo/core/error.hpp"
#include "silo/core/input_table.hpp"
#include "silo/core/units.hpp"
#include "silo/core/validation.hpp"
#include "silo/hopper/run_pool.hpp"
#include "silo/hopper/scene_io.hpp"
#include "silo/hopper/scene_variants.hpp"

namespace silo::hopper {

namespace fs = std::filesystem;

namespace {
constexpr const char* kTargetKind = "b_min_by_outlet_reduction";
}

bool IsArchingCalibrationStudy(const std::string& path) {
  const InputTable t = InputTable::ParseFile(path);
  return t.Has("target") && t.GetString("target", "") == kTargetKind;
}

ArchingCalibrationStudy ReadArchingCalibrationStudy(const std::string& path) {
  const InputTable t = InputTable::ParseFile(path);
  ArchingCalibrationStudy s;
  s.source = path;
  t.GetChoice("target", {kTargetKind}, kTargetKind);
  s.scene_path = (fs::path(path).parent_path() / t.RequireString("scene")).string();
  if (!fs::exists(s.scene_path)) t.Fail("scene", "no such file: " + s.scene_path);
  s.target.b_min_over_b = t.GetDouble("b_min_over_b", s.target.b_min_over_b);
  s.target.halfwidth = t.GetDouble("halfwidth", s.target.halfwidth);
  s.fit.k_min = ReadQuantity(t, "k_min", Dimension::kEnergyDensity, s.fit.k_min);
  s.fit.k_max = ReadQuantity(t, "k_max", Dimension::kEnergyDensity, s.fit.k_max);
  s.fit.search.rounds = static_cast<int>(t.GetInt("rounds", s.fit.search.rounds, 0, 60));
  s.jobs = static_cast<int>(t.GetInt("jobs", 1, 1, 64));  // DEM runs at once
  s.wall_cohesion_follows = t.GetBool("wall_cohesion_follows", s.wall_cohesion_follows);
  if (const auto r = t.OptionalTable("outlet_reduction")) {
    s.reduction = ReadBminSpec(*r, false);
    r->RejectUnknownKeys();
  }
  t.RejectUnknownKeys();
  std::string message;
  auto check = [&](bool ok) {
    if (ok) return;
    const auto [field, rule] = SplitValidationMessage(message);
    if (t.Has(field)) t.Fail(field, rule);
    throw InputError(InputLocation{path, 0}, field, "", message);
  };
  check(s.target.IsValid(&message));
  check(s.fit.IsValid(&message));
  s.scene = ReadScene(s.scene_path);
  return s;
}

calibration::ArchingCohesionResult CalibrateCohesionByOutletReduction(
    const ArchingCalibrationStudy& study, const std::string& runs_dir, int threads, bool progress) {
  RunPoolOptions pool;
  pool.runs_dir = runs_dir;
  pool.jobs = study.jobs;
  pool.threads = threads;
  pool.progress = progress;
  const double b = study.scene.geometry.outlet_diameter;
  return calibration::CalibrateCohesionToArching(
      study.target, study.fit, [&](const std::vector<std::pair<double, double>>& batch) {
        std::vector<HopperScene> scenes;
        for (const auto& [k, fraction] : batch)
          scenes.push_back(
              OutletReductionScene(WithCohesion(study.scene, k, study.wall_cohesion_follows),
                                   fraction * b, study.reduction));
        std::vector<bool> arched;
        for (const CachedRun& r : RunOrReuseAll(scenes, pool)) arched.push_back(ArchedInRun(r.dir));
        return arched;
      });
}

std::string ArchingCalibrationJson(const ArchingCalibrationStudy& study,
                                   const calibration::ArchingCohesionResult& r,
                                   const std::string& study_path) {
  nlohmann::json thresholds = nlohmann::json::array();
  for (const auto& t : r.thresholds) {
    nlohmann::json points = nlohmann::json::array();
    for (const auto& [k, arched] : t.bracket.points)
      points.push_back({{"k", k}, {"arched", arched}});
    thresholds.push_back({{"outlet_fraction", t.outlet_fraction},
                          {"bracketed", t.bracketed},
                          {"note", t.note},
                          {"k_flows", t.bracket.low},
                          {"k_arches", t.bracket.high},
                          {"runs", points}});
  }
  const nlohmann::json out = {
      {"study", study_path},
      {"scene", study.scene_path},
      {"target_kind", "b_min_by_outlet_reduction"},
      {"target",
       {{"b_min_over_b", study.target.b_min_over_b}, {"halfwidth", study.target.halfwidth}}},
      {"outlet_diameter", study.scene.geometry.outlet_diameter},
      {"fill_height_factor", study.reduction.fill_height_factor},
      {"k", r.k},
      {"k_interval", {r.k_low, r.k_high}},
      {"interval_reaches_range_end", r.interval_reaches_range_end},
      {"dem_runs", r.dem_runs},
      {"non_monotone", r.non_monotone},
      {"thresholds", thresholds},
      {"note", r.note}};
  return out.dump();
}

}  // namespace silo::hopper
