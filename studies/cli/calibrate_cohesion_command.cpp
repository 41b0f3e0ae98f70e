// silo calibrate cohesion: find the DEM cohesion energy density k that reproduces a target curve.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "silo/calibration/cohesion_fit.hpp"
#include "silo/calibration/discharge_rate.hpp"
#include "silo/calibration/outflow_curve.hpp"
#include "silo/calibration/tomas_fit.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/core/input_table.hpp"
#include "silo/core/units.hpp"
#include "silo/core/validation.hpp"
#include "silo/hopper/arching_calibration.hpp"
#include "silo/hopper/cohesion_runner.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::cli {
namespace {

const std::vector<std::string> kMatchable = {"t76", "b_min", "v_st", "mass_flow", "mass_flow_bulk"};

struct CohesionStudy {
  std::string scene_path;
  std::string strategy = "both";
  calibration::CohesionFitOptions fit;
  int max_dem_runs = 12;  // the file's max_runs: DEM runs, i.e. k evaluations x replicates
  int replicates = 1;
  bool wall_cohesion_follows = true;
  std::vector<std::string> match = {"t76", "b_min", "v_st"};
  double relative_sigma_floor = 0.02;
  double target_porosity = 0.4;
  double bulk_lower = 0.2, bulk_upper = 0.7;
};

bool Matches(const CohesionStudy& s, const std::string& q) {
  return std::find(s.match.begin(), s.match.end(), q) != s.match.end();
}
bool MatchesTomas(const CohesionStudy& s) {
  return Matches(s, "t76") || Matches(s, "b_min") || Matches(s, "v_st");
}

CohesionStudy ReadStudy(const std::string& path) {
  const InputTable t = InputTable::ParseFile(path);
  CohesionStudy s;
  const std::string scene = t.RequireString("scene");
  s.scene_path = (std::filesystem::path(path).parent_path() / scene).string();
  if (!std::filesystem::exists(s.scene_path)) t.Fail("scene", "no such file: " + s.scene_path);
  s.strategy = t.GetChoice("strategy", {"surrogate", "direct", "both"}, s.strategy);
  s.fit.k_min = ReadQuantity(t, "k_min", Dimension::kEnergyDensity, s.fit.k_min);
  s.fit.k_max = ReadQuantity(t, "k_max", Dimension::kEnergyDensity, s.fit.k_max);
  s.fit.surrogate_points = static_cast<int>(t.GetInt("surrogate_points", s.fit.surrogate_points, 2, 1000));
  s.max_dem_runs = static_cast<int>(t.GetInt("max_runs", s.max_dem_runs, 1, 100000));
  s.replicates = static_cast<int>(t.GetInt("replicates", s.replicates, 1, 1000));
  if (s.replicates < 1) t.Fail("replicates", "must be >= 1 (fill seeds per k)");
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
    const auto text = t.GetString("match", "");
    std::stringstream list(text);
    std::string name;
    while (std::getline(list, name, ',')) {
      if (std::find(kMatchable.begin(), kMatchable.end(), name) == kMatchable.end())
        t.Fail("match", "unknown quantity '" + name + "'; use t76, b_min, v_st, mass_flow, mass_flow_bulk");
      s.match.push_back(name);
    }
  }
  t.RejectUnknownKeys();
  std::string message;
  if (s.max_dem_runs < (s.fit.surrogate_points + 1) * s.replicates)
    t.Fail("max_runs", fmt::format("must allow (surrogate_points + 1) x replicates = {} DEM runs",
                                   (s.fit.surrogate_points + 1) * s.replicates));
  if (!s.fit.IsValid(&message)) {
    const auto [field, rule] = SplitValidationMessage(message);
    if (t.Has(field)) t.Fail(field, rule);
    throw InputError(InputLocation{path, 0}, field, "", message);
  }
  if (!(s.relative_sigma_floor > 0)) t.Fail("relative_sigma_floor", "must be > 0");
  if (!(s.target_porosity > 0 && s.target_porosity < 1)) t.Fail("target_porosity", "must be in (0, 1)");
  if (!(s.bulk_lower >= 0 && s.bulk_lower < s.bulk_upper)) t.Fail("bulk_lower", "must be in [0, bulk_upper)");
  if (!(s.bulk_upper <= 1)) t.Fail("bulk_upper", "must be in (bulk_lower, 1]");
  return s;
}

struct Options {
  std::string study, out = "out/calibrate_cohesion";
  std::vector<std::string> targets;
  std::optional<double> target_mass_flow, target_b_min, target_b_min_over_b;
  int threads = 1;
  bool json = false;
};

// Mean and uncertainty of one target quantity over replicate target curves: the standard error
// of the mean when there are several, never below the per-curve error / sqrt(n) nor below the
// study's relative floor.
struct TargetValue {
  double value = 0, sigma = 0;
  std::vector<double> per_curve;
};
TargetValue Combine(const std::vector<double>& values, const std::vector<double>& errors, double floor) {
  TargetValue t;
  t.per_curve = values;
  const double n = static_cast<double>(values.size());
  for (double v : values) t.value += v / n;
  double var = 0, err = 0;
  for (double v : values) var += (v - t.value) * (v - t.value);
  for (double e : errors) err += e / n;
  const double sem = values.size() > 1 ? std::sqrt(var / (n - 1) / n) : 0.0;
  t.sigma = std::max({sem, err / std::sqrt(n), floor * std::abs(t.value)});
  return t;
}

nlohmann::json RunJson(const calibration::CohesionRunResult& run) {
  nlohmann::json j = {{"k", run.k}, {"arched", run.arched}, {"replicates", run.replicates},
                      {"arched_replicates", run.arched_replicates}};
  for (const auto& q : calibration::CohesionQuantities()) {
    j[q.name] = run.*q.value;
    j[std::string(q.name) + "_stderr"] = run.*q.stderr_of_mean;
  }
  return j;
}

nlohmann::json ResultJson(const calibration::CohesionFitResult& r, int replicates) {
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& run : r.runs) runs.push_back(RunJson(run));
  return {{"strategy", r.strategy}, {"k", r.k}, {"log_k_stderr", r.log_k_stderr},
          {"k_interval_1sigma", r.k_interval_1sigma}, {"k_interval_2sigma", r.k_interval_2sigma},
          {"interval_reaches_range_end", r.interval_reaches_range_end},
          {"mismatch", r.mismatch}, {"k_evaluations", r.dem_runs}, {"dem_runs", r.dem_runs * replicates},
          {"within_budget", r.within_budget}, {"note", r.note}, {"final_run", RunJson(r.final_run)},
          {"runs", runs}};
}

nlohmann::json BracketJson(const calibration::ArchingThreshold& t) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& [k, arched] : t.bracket.points) points.push_back({{"k", k}, {"arched", arched}});
  return {{"outlet_fraction", t.outlet_fraction}, {"bracketed", t.bracketed}, {"note", t.note},
          {"k_flows", t.bracket.low}, {"k_arches", t.bracket.high}, {"runs", points}};
}

// Target kind "b_min_by_outlet_reduction" (hopper/arching_calibration.hpp).
void RunArching(const Options& o) {
  hopper::ArchingCalibrationStudy study = hopper::ReadArchingCalibrationStudy(o.study);
  if (o.target_b_min_over_b) study.target.b_min_over_b = *o.target_b_min_over_b;
  std::string message;
  if (!study.target.IsValid(&message)) throw InvalidParameters("--target-b-min-over-b: " + message);
  const calibration::ArchingCohesionResult r =
      hopper::CalibrateCohesionByOutletReduction(study, o.out + "/runs", o.threads, !o.json);
  nlohmann::json thresholds = nlohmann::json::array();
  for (const auto& t : r.thresholds) thresholds.push_back(BracketJson(t));
  const nlohmann::json out = {
      {"study", o.study}, {"scene", study.scene_path}, {"target_kind", "b_min_by_outlet_reduction"},
      {"target", {{"b_min_over_b", study.target.b_min_over_b}, {"halfwidth", study.target.halfwidth}}},
      {"outlet_diameter", study.scene.geometry.outlet_diameter},
      {"fill_height_factor", study.reduction.fill_height_factor},
      {"k", r.k}, {"k_interval", {r.k_low, r.k_high}}, {"interval_reaches_range_end", r.interval_reaches_range_end},
      {"dem_runs", r.dem_runs}, {"non_monotone", r.non_monotone}, {"thresholds", thresholds}, {"note", r.note}};
  WriteFileAtomically(o.out + "/cohesion_fit.json", out.dump(2) + "\n");
  if (o.json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::cout << fmt::format("target b_min/b = {:.3g} +- {:.3g} by outlet reduction (b = {:.4g} m)\n",
                           study.target.b_min_over_b, study.target.halfwidth, study.scene.geometry.outlet_diameter);
  for (const auto& t : r.thresholds)
    std::cout << fmt::format("  outlet {:.3g} b: {}\n", t.outlet_fraction,
                             t.bracketed ? fmt::format("flows at k = {:.4g}, arches at k = {:.4g} J/m^3",
                                                       t.bracket.low, t.bracket.high)
                                         : t.note);
  std::cout << fmt::format("  k = {:.4g} J/m^3 in [{:.4g}, {:.4g}] ({} DEM runs)\n", r.k, r.k_low, r.k_high, r.dem_runs);
  std::cout << "  wrote " << o.out << "/cohesion_fit.json\n";
}

void Run(const Options& o) {
  if (hopper::IsArchingCalibrationStudy(o.study)) return RunArching(o);
  if (o.target_b_min_over_b)
    throw InvalidParameters("--target-b-min-over-b needs a study with target = \"b_min_by_outlet_reduction\"");
  const CohesionStudy study = ReadStudy(o.study);
  const hopper::HopperScene scene = hopper::ReadScene(study.scene_path);
  if (o.targets.empty() && !o.target_mass_flow && !o.target_b_min)
    throw InvalidParameters("silo calibrate cohesion: give --target CURVE.csv (repeatable), --target-mass-flow or --target-b-min");

  // Target: each curve reduced like a DEM run (TOMAS fitted with the scene's fixed parameters,
  // bulk discharge rate), then combined over the replicate curves.
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> per_curve;  // values, errors
  for (const std::string& path : o.targets) {
    if (MatchesTomas(study)) {
      const calibration::TomasFitResult tfit = calibration::FitTomas(
          calibration::ReadOutflowCurve(path), hopper::TomasParametersOf(scene, study.target_porosity));
      per_curve["t76"].first.push_back(tfit.t76);
      per_curve["t76"].second.push_back(tfit.t76_stderr);
      per_curve["b_min"].first.push_back(tfit.b_min);
      per_curve["b_min"].second.push_back(std::max(tfit.b_min_stderr, 0.01 * scene.geometry.outlet_diameter));
      per_curve["v_st"].first.push_back(tfit.v_st);
      per_curve["v_st"].second.push_back(0.0);
    }
    if (Matches(study, "mass_flow_bulk")) {
      const calibration::BulkRate bulk = calibration::BulkMassFlow(calibration::ReadDischargeCurve(path),
                                                                   study.bulk_lower, study.bulk_upper);
      per_curve["mass_flow_bulk"].first.push_back(bulk.rate);
      per_curve["mass_flow_bulk"].second.push_back(bulk.standard_error);
    }
  }
  if (Matches(study, "mass_flow") && !o.target_mass_flow)
    throw InputError(InputLocation{o.study, 0}, "match", "mass_flow",
                     "a target curve has no steady mass flow of its own: give --target-mass-flow, or match "
                     "mass_flow_bulk (computed from the curve's discharged_mass)");
  calibration::CohesionTarget target;
  nlohmann::json target_json = nlohmann::json::object();
  for (const auto& q : calibration::CohesionQuantities()) {
    if (!Matches(study, q.name)) continue;
    const auto it = per_curve.find(q.name);
    if (it == per_curve.end()) continue;
    const TargetValue v = Combine(it->second.first, it->second.second, study.relative_sigma_floor);
    target.*q.target = v.value;
    target.*q.sigma = v.sigma;
    target_json[q.name] = {{"value", v.value}, {"sigma", v.sigma}, {"per_curve", v.per_curve}};
  }
  target.curves = static_cast<int>(o.targets.size());
  auto given = [&](const std::optional<double>& value, const char* name) {
    if (!value) return;
    for (const auto& q : calibration::CohesionQuantities())
      if (std::string(q.name) == name) {
        target.*q.target = *value;
        target.*q.sigma = study.relative_sigma_floor * std::abs(*value);
        target_json[name] = {{"value", *value}, {"sigma", target.*q.sigma}, {"given", true}};
      }
  };
  given(o.target_mass_flow, "mass_flow");
  given(o.target_b_min, "b_min");

  hopper::CohesionRunnerOptions runner_options;
  runner_options.cache_dir = o.out + "/runs";
  runner_options.threads = o.threads;
  runner_options.wall_cohesion_follows = study.wall_cohesion_follows;
  runner_options.replicates = study.replicates;
  runner_options.fit_tomas = MatchesTomas(study) || o.target_b_min.has_value();
  runner_options.bulk_lower = study.bulk_lower;
  runner_options.bulk_upper = study.bulk_upper;
  const calibration::CohesionRunner runner = hopper::MakeDemCohesionRunner(scene, runner_options);

  nlohmann::json out = {{"study", o.study}, {"scene", study.scene_path}, {"target_curves", o.targets},
                        {"replicates", study.replicates}, {"target", target_json},
                        {"results", nlohmann::json::array()}};
  std::vector<calibration::CohesionFitResult> results;
  if (study.strategy != "direct") results.push_back(calibration::FitCohesionSurrogate(runner, target, study.fit));
  if (study.strategy != "surrogate") results.push_back(calibration::FitCohesionDirect(runner, target, study.fit));
  for (const auto& r : results) out["results"].push_back(ResultJson(r, study.replicates));
  WriteFileAtomically(o.out + "/cohesion_fit.json", out.dump(2) + "\n");
  if (o.json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::cout << "target (" << o.targets.size() << " curve(s)):";
  for (const auto& [name, v] : target_json.items())
    std::cout << fmt::format(" {} = {:.4g} +- {:.2g};", name, v["value"].get<double>(), v["sigma"].get<double>());
  std::cout << "\n";
  for (const auto& r : results)
    std::cout << fmt::format(
        "  {:<9} k = {:.4g} J/m^3 (1 sigma {:.3g} .. {:.3g}) after {} k evaluations = {} DEM runs (cached runs "
        "shared), mismatch {:.3g}: {}\n",
        r.strategy, r.k, r.k_interval_1sigma[0], r.k_interval_1sigma[1], r.dem_runs,
        r.dem_runs * study.replicates, r.mismatch, r.note);
  std::cout << "  wrote " << o.out << "/cohesion_fit.json\n";
}

}  // namespace

void RegisterCalibrateCohesionCommand(CLI::App& calibrate) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = calibrate.add_subcommand(
      "cohesion",
      "Find the cohesion energy density k [J/m^3] whose DEM discharge reproduces a target outflow:\n"
      "the target curves and every DEM run (averaged over `replicates` fill seeds) are reduced to\n"
      "the study's `match` quantities (TOMAS t76, b_min, v_st; bulk discharge rate mass_flow_bulk)\n"
      "and matched by a surrogate fit and/or a direct derivative-free search with a hard run budget.\n"
      "A study with target = \"b_min_by_outlet_reduction\" instead finds the k at which the paper's\n"
      "outlet reduction gives a target b_min/b (a bisection in ln k at that outlet).");
  cmd->add_option("study", o->study, "calibration study (TOML): scene, k range, strategy, budget")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--target", o->targets,
                  "target outflow curve CSV (columns t [s], v_outlet [m/s], discharged_mass [kg]); repeat\n"
                  "for replicate curves: their scatter becomes the target's uncertainty")
      ->check(CLI::ExistingFile);
  cmd->add_option("--target-mass-flow", o->target_mass_flow, "target steady mass flow [kg/s] (matched to mass_flow)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--target-b-min", o->target_b_min, "target minimum outlet width b_min [m] (e.g. from Jenike)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--target-b-min-over-b", o->target_b_min_over_b,
                  "target b_min/b by outlet reduction (overrides the study's b_min_over_b; study target kind\n"
                  "\"b_min_by_outlet_reduction\": the k at which the outlet reduction gives this b_min/b)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--out", o->out, "output folder: runs/ (cached DEM runs) and cohesion_fit.json");
  cmd->add_option("--threads", o->threads, "OpenMP threads per DEM run")->check(CLI::Range(1, 1024));
  cmd->add_flag("--json", o->json, "print the results as JSON");
  cmd->callback([o] { Run(*o); });
}

}  // namespace silo::cli
