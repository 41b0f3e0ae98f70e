// silo calibrate cohesion: find the DEM cohesion energy density k that reproduces a target curve.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "common_options.hpp"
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
#include "silo/hopper/cohesion_calibration.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::cli {
namespace {

struct Options {
  std::string study, out = "out/calibrate_cohesion";
  std::vector<std::string> targets;
  std::optional<double> target_mass_flow, target_b_min, target_b_min_over_b;
  int threads = 1;
  bool json = false;
};

// Target kind "b_min_by_outlet_reduction" (hopper/arching_calibration.hpp).
void RunArching(const Options& o) {
  hopper::ArchingCalibrationStudy study = hopper::ReadArchingCalibrationStudy(o.study);
  if (o.target_b_min_over_b) study.target.b_min_over_b = *o.target_b_min_over_b;
  std::string message;
  if (!study.target.IsValid(&message)) throw InvalidParameters("--target-b-min-over-b: " + message);
  hopper::ArchingSeedsResult seeds;
  const calibration::ArchingCohesionResult r = hopper::CalibrateCohesionByOutletReduction(
      study, o.out + "/runs", o.threads, !o.json, &seeds);
  const bool replicates = study.reduction.seeds > 0;
  const nlohmann::json out = nlohmann::json::parse(
      hopper::ArchingCalibrationJson(study, r, o.study, replicates ? &seeds : nullptr));
  WriteFileAtomically(o.out + "/cohesion_fit.json", out.dump(2) + "\n");
  if (o.json) {
    PrintJson(out);
    return;
  }
  std::cout << fmt::format("target b_min/b = {:.3g} +- {:.3g} by outlet reduction (b = {:.4g} m)\n",
                           study.target.b_min_over_b, study.target.halfwidth,
                           study.scene.geometry.outlet_diameter);
  for (const auto& t : r.thresholds)
    std::cout << fmt::format("  outlet {:.3g} b: {}\n", t.outlet_fraction,
                             t.bracketed
                                 ? fmt::format("flows at k = {:.4g}, arches at k = {:.4g} J/m^3",
                                               t.bracket.low, t.bracket.high)
                                 : t.note);
  if (replicates) std::cout << "  " << r.note << "\n";
  std::cout << fmt::format("  k = {:.4g} J/m^3 in [{:.4g}, {:.4g}] ({} DEM runs)\n", r.k, r.k_low,
                           r.k_high, r.dem_runs);
  std::cout << "  wrote " << o.out << "/cohesion_fit.json\n";
}

// `match` must name each quantity once, and at least one: match = "" started a calibration with
// nothing to match, and "t76,t76" would weigh t76 twice. (The reader, hopper/cohesion_calibration,
// would be the better place: the line is known there.)
void RequireMatchList(const hopper::CohesionCalibrationStudy& study) {
  if (study.match.empty()) {
    std::string names;
    for (const auto& q : calibration::CohesionQuantities())
      names += (names.empty() ? "" : ", ") + std::string(q.name);
    throw InputError({study.source, 0}, "match", "\"\"",
                     "names no quantity: give one or more of " + names);
  }
  for (std::size_t i = 0; i < study.match.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (study.match[i] == study.match[j])
        throw InputError({study.source, 0}, "match", study.match[i],
                         "is listed twice: each quantity must be matched once");
}

void Run(const Options& o) {
  if (hopper::IsArchingCalibrationStudy(o.study)) return RunArching(o);
  if (o.target_b_min_over_b)
    throw InvalidParameters(
        "--target-b-min-over-b needs a study with target = \"b_min_by_outlet_reduction\"");
  const hopper::CohesionCalibrationStudy study = hopper::ReadCohesionCalibrationStudy(o.study);
  RequireMatchList(study);
  const hopper::HopperScene scene = hopper::ReadScene(study.scene_path);
  if (o.targets.empty() && !o.target_mass_flow && !o.target_b_min)
    throw InvalidParameters(
        "silo calibrate cohesion: give --target CURVE.csv (repeatable), --target-mass-flow or "
        "--target-b-min");
  std::string target_text;
  const calibration::CohesionTarget target = hopper::BuildCohesionTarget(
      study, scene, o.targets, o.target_mass_flow, o.target_b_min, &target_text);
  const nlohmann::json target_json = nlohmann::json::parse(target_text);

  nlohmann::json out = {{"study", o.study},           {"scene", study.scene_path},
                        {"target_curves", o.targets}, {"replicates", study.replicates},
                        {"target", target_json},      {"results", nlohmann::json::array()}};
  const std::vector<calibration::CohesionFitResult> results = hopper::CalibrateCohesion(
      study, scene, target, o.out + "/runs", o.threads, o.target_b_min.has_value());
  for (const auto& r : results)
    out["results"].push_back(nlohmann::json::parse(hopper::CohesionFitJson(r, study.replicates)));
  WriteFileAtomically(o.out + "/cohesion_fit.json", out.dump(2) + "\n");
  if (o.json) {
    PrintJson(out);
    return;
  }
  std::cout << "target (" << o.targets.size() << " curve(s)):";
  for (const auto& [name, v] : target_json.items())
    std::cout << fmt::format(" {} = {:.4g} +- {:.2g};", name, v["value"].get<double>(),
                             v["sigma"].get<double>());
  std::cout << "\n";
  for (const auto& r : results)
    std::cout << fmt::format(
        "  {:<9} k = {:.4g} J/m^3 (1 sigma {:.3g} .. {:.3g}) after {} k evaluations = {} DEM runs "
        "(cached runs "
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
      "Find the cohesion energy density k [J/m^3] whose DEM discharge reproduces a target "
      "outflow:\n"
      "the target curves and every DEM run (averaged over `replicates` fill seeds) are reduced to\n"
      "the study's `match` quantities (TOMAS t76, b_min, v_st; bulk discharge rate "
      "mass_flow_bulk)\n"
      "and matched by a surrogate fit and/or a direct derivative-free search with a hard run "
      "budget.\n"
      "A study with target = \"b_min_by_outlet_reduction\" instead finds the k at which the "
      "paper's\n"
      "outlet reduction gives a target b_min/b (a bisection in ln k at that outlet).");
  cmd->add_option("study", o->study, "calibration study (TOML): scene, k range, strategy, budget")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--target", o->targets,
         "target outflow curve CSV (columns t [s], v_outlet [m/s], discharged_mass [kg]); repeat\n"
         "for replicate curves: their scatter becomes the target's uncertainty")
      ->check(CLI::ExistingFile);
  cmd->add_option("--target-mass-flow", o->target_mass_flow,
                  "target steady mass flow [kg/s] (matched to mass_flow)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--target-b-min", o->target_b_min,
                  "target minimum outlet width b_min [m] (e.g. from Jenike)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option(
         "--target-b-min-over-b", o->target_b_min_over_b,
         "target b_min/b by outlet reduction (overrides the study's b_min_over_b; study target "
         "kind\n"
         "\"b_min_by_outlet_reduction\": the k at which the outlet reduction gives this b_min/b)")
      ->check(CLI::Range(0.0, 1.0));
  AddOutOption(*cmd, o->out, "output folder: runs/ (cached DEM runs) and cohesion_fit.json");
  AddThreadsOption(*cmd, o->threads, "OpenMP threads per DEM run");
  AddJsonFlag(*cmd, o->json, "print the results as JSON");
  SetRun(*cmd, o, Run);
}

}  // namespace silo::cli
