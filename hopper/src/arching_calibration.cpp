#include "silo/hopper/arching_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "silo/calibration/replicate_design.hpp"
#include "silo/calibration/tomas_fit.hpp"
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
  if (s.reduction.seeds > 0 && s.target.halfwidth != 0)
    t.Fail("halfwidth",
           "must be 0 with replicate fills (outlet_reduction.seeds): the interval of "
           "k comes from the seed scatter");
  if (s.reduction.seeds > 0 && s.reduction.model == calibration::ArchingModel::kRate)
    t.Fail("outlet_reduction",
           "the calibration fits a logistic or probit curve in k, not the rate "
           "model");
  check(s.target.IsValid(&message));
  check(s.fit.IsValid(&message));
  s.scene = ReadScene(s.scene_path);
  return s;
}

ArchingSeedsResult CalibrateCohesionWithSeeds(const ArchingCalibrationStudy& study,
                                              const RunDirBatch& run,
                                              calibration::ArchingCohesionResult& result) {
  const BminSpec& spec = study.reduction;
  const double outlet = study.target.b_min_over_b * study.scene.geometry.outlet_diameter;
  calibration::ReplicateDesignOptions design;
  design.seeds = spec.seeds;
  design.max_seeds = std::max(spec.seeds, spec.max_seeds);
  design.points = std::max(1, study.jobs >= 2 ? 2 : 1);
  if (spec.points_per_round > 0) design.points = spec.points_per_round;
  design.min_x = 1.0 / study.fit.k_max;  // x = 1/k: P(arch) falls with x
  design.max_x = 1.0 / study.fit.k_min;
  calibration::ArchingFitOptions fit;
  fit.model = spec.model;
  fit.confidence = spec.confidence;
  ArchingSeedsResult out;
  auto tally = [&] {
    calibration::ReplicateTally t;
    for (const auto& r : out.runs) {
      auto& [n, a] = t[1.0 / r.k];
      ++n;
      a += r.verdict.arched ? 1 : 0;
    }
    return t;
  };
  auto curve = [&] {
    std::vector<calibration::ArchingObservation> obs;
    for (const auto& r : out.runs) obs.push_back({1.0 / r.k, r.verdict.arched, r.verdict.grains});
    return calibration::FitArchingCurve(obs, fit);
  };
  // Every k gets fill seeds of its own: block j (the j-th k tried) holds replicates
  // j max_seeds .. (j + 1) max_seeds - 1. All runs share one outlet, so the same seed at two k
  // starts from the same inserted positions, and its outcome follows that one fill's threshold
  // in k (measured: seeds 1 and 2 each switched once, between the same two k, in the 14 runs of
  // paper_k3_outlet_reduction.toml); the fit's independent-fills assumption then does not hold.
  std::map<double, int> seed_block;
  auto replicate_of = [&](double x, int r) {
    const auto [it, added] = seed_block.emplace(x, static_cast<int>(seed_block.size()));
    return it->second * design.max_seeds + r;
  };
  auto run_plan = [&](const std::vector<calibration::PlannedRuns>& plan) {
    std::vector<HopperScene> scenes;
    std::vector<double> ks;
    for (const auto& p : plan)
      for (int r = p.first; r < p.first + p.count; ++r) {
        const double k = 1.0 / p.x;
        scenes.push_back(
            OutletReductionScene(WithCohesion(study.scene, k, study.wall_cohesion_follows), outlet,
                                 spec, replicate_of(p.x, r)));
        ks.push_back(k);
      }
    if (scenes.empty()) return false;
    const std::vector<std::string> dirs = run(scenes);
    for (std::size_t i = 0; i < scenes.size(); ++i)
      out.runs.push_back({ks[i], scenes[i].fill.seed,
                          ReplayVerdict(dirs[i], scenes[i], VerdictRuleOf(scenes[i], spec)),
                          dirs[i]});
    return true;
  };
  run_plan({calibration::PlanAt({}, design.min_x, spec.seeds, design)});  // k_max: must arch
  for (int round = 0; round < study.fit.search.rounds; ++round)
    if (!run_plan(calibration::PlanReplicateRound(tally(), curve(), design))) break;
  out.curve = curve();
  result.dem_runs = int(out.runs.size());
  const calibration::ArchingCurve& c = out.curve;
  if (!c.fitted) {
    throw calibration::CalibrationError(
        c.arches == 0 ? fmt::format("every run flowed at the target outlet, k_max = {:.4g} J/m^3 "
                                    "included: raise k_max",
                                    study.fit.k_max)
                      : fmt::format("every run arched at the target outlet down to k = {:.4g} "
                                    "J/m^3: lower k_min",
                                    1.0 / tally().rbegin()->first));
  }
  result.k = 1.0 / c.b50;
  result.k_low = 1.0 / c.b50_high;
  result.k_high = 1.0 / c.b50_low;
  result.interval_reaches_range_end = c.interval_open_low || c.interval_open_high;
  result.note = fmt::format(
      "k50 = {:.4g} J/m^3 [{:.4g}, {:.4g}] ({:.0f} % profile-likelihood interval): the k at which "
      "half the fills arch at {:.4g} m = {:.3g} b, from {} runs ({} seeds per k, {} model; {})",
      result.k, result.k_low, result.k_high, 100 * c.confidence, outlet, study.target.b_min_over_b,
      out.runs.size(), spec.seeds, calibration::ArchingModelName(c.model), c.note);
  return out;
}

calibration::ArchingCohesionResult CalibrateCohesionByOutletReduction(
    const ArchingCalibrationStudy& study, const std::string& runs_dir, int threads, bool progress,
    ArchingSeedsResult* seeds_result) {
  RunPoolOptions pool;
  pool.runs_dir = runs_dir;
  pool.jobs = study.jobs;
  pool.threads = threads;
  pool.progress = progress;
  if (study.reduction.seeds > 0) {
    calibration::ArchingCohesionResult r;
    ArchingSeedsResult s = CalibrateCohesionWithSeeds(
        study,
        [&](const std::vector<HopperScene>& scenes) {
          std::vector<std::string> dirs;
          for (const CachedRun& c : RunOrReuseAll(scenes, pool)) dirs.push_back(c.dir);
          return dirs;
        },
        r);
    if (seeds_result) *seeds_result = std::move(s);
    return r;
  }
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
                                   const std::string& study_path, const ArchingSeedsResult* seeds) {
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
  if (seeds == nullptr) return out.dump();
  nlohmann::json runs = nlohmann::json::array(), with_seeds = out;
  for (const auto& run : seeds->runs)
    runs.push_back({{"k", run.k},
                    {"seed", run.seed},
                    {"outcome", OutcomeName(run.verdict.outcome)},
                    {"arched", run.verdict.arched},
                    {"time", run.verdict.time},
                    {"run_dir", run.run_dir}});
  const calibration::ArchingCurve& c = seeds->curve;
  with_seeds["seeds"] = study.reduction.seeds;
  with_seeds["verdict_rule"] = VerdictRuleOf(study.scene, study.reduction).Describe();
  with_seeds["probability"] = {{"model", calibration::ArchingModelName(c.model)},
                               {"confidence", c.confidence},
                               {"k50", 1.0 / c.b50},
                               {"k50_interval", {1.0 / c.b50_high, 1.0 / c.b50_low}},
                               {"k_at_p10", 1.0 / c.b10},
                               {"k_at_p90", 1.0 / c.b90},
                               {"scale_in_ln_k", c.scale},
                               {"separated", c.separated},
                               {"note", c.note}};
  with_seeds["replicate_runs"] = runs;
  return with_seeds.dump();
}

}  // namespace silo::hopper
