// silo study: run a study (cases of a base scene, TOMAS fits, b_min by bisection), with every
// DEM run cached by the content of its inputs, so reruns and interrupted studies resume.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common_options.hpp"
#include "silo/core/error.hpp"
#include "silo/studies/study.hpp"

namespace silo::cli {
namespace {

struct StudyOptions {
  std::string study;
  std::string out;
  bool resume = false;
  bool quiet = false;
  std::vector<std::string> check_fill;
  int seed_offset = 0;
  bool skip_shear_tests = false;
  std::vector<std::string> skip_groups;
  int budget_scale = 1;
};

void Run(const StudyOptions& o) {
  studies::Study study = studies::ReadStudy(o.study);
  study.fill_check_cases = o.check_fill;
  studies::AddSeedOffset(study, o.seed_offset);
  if (o.skip_shear_tests) study.shear_test.reset();
  studies::SkipGroups(study, o.skip_groups);
  studies::ScaleReplicateBudgets(study, o.budget_scale);
  const std::string out = o.out.empty() ? "out/" + study.name : o.out;
  // A study always reuses and resumes what its folder holds; --resume also insists that there is
  // something to resume, so that a mistyped --out does not silently start the study afresh.
  if (o.resume && !std::filesystem::exists(out + "/runs") &&
      !std::filesystem::exists(out + "/shear_tests"))
    throw InputError(InputLocation{}, "--resume", out,
                     "no study to resume in this folder (it has no runs/ or shear_tests/); leave "
                     "out --resume to "
                     "start one");
  const studies::StudyResult r = studies::RunStudy(study, out, !o.quiet);
  std::cout << fmt::format(
      "study {}: {} DEM runs, {} reused from the cache, {:.0f} s, {} at a time; "
      "{:.3g} particle-steps in {}/runs\n",
      study.name, r.dem_runs, r.cached_runs, r.wall_time_s, study.jobs, r.particle_steps, out);
  for (const auto& c : r.cases) {
    if (c.arched) {
      std::cout << fmt::format("  {:<10} arched\n", c.name);
      continue;
    }
    if (c.v_outlet_steady > 0)
      std::cout << fmt::format(
          "  {:<10} v_outlet {:.4g} m/s, mass flow {:.4g} kg/s, porosity {:.3f}", c.name,
          c.v_outlet_steady, c.mass_flow_steady, c.outlet_porosity);
    else
      std::cout << fmt::format("  {:<10} no stationary window (bursty flow)", c.name);
    if (c.bulk)
      std::cout << fmt::format(
          "; bulk (20-70 % of the mass): v_outlet {:.4g} m/s, mass flow {:.4g} kg/s",
          c.v_outlet_bulk, c.mass_flow_bulk);
    if (c.fitted)
      std::cout << fmt::format(", TOMAS t76 {:.4g} s, b_min/b {:.3f}", c.t76,
                               c.b_min / study.base.geometry.outlet_diameter);
    std::cout << "\n";
  }
  for (const auto& b : r.bmin)
    std::cout << fmt::format("  b_min/b of {}: {:.3f} in [{:.3f}, {:.3f}] ({})\n", b.name,
                             b.b_min_over_b, b.bracket_low, b.bracket_high, b.note);
  for (const auto& f : r.fill_checks) {
    int agree = 0;
    for (const auto& p : f.points) agree += p.arched_short == p.arched_full;
    std::cout << fmt::format(
        "  fill check of {}: {} of {} outlets give the same outcome with the full fill ({}); "
        "{:.3g} against {:.3g} particle-steps\n",
        f.name, agree, f.points.size(), f.same_bracket ? "same bracket" : "the brackets differ",
        f.particle_steps_short, f.particle_steps_full);
  }
  for (const auto& t : r.shear_tests) {
    std::cout << fmt::format("  Jenike (shear test of {}, seed {}): ", t.name, t.seed);
    if (!t.error.empty())
      std::cout << "the chain refuses the points: " << t.error << "\n";
    else if (t.b_min)
      std::cout << fmt::format(
          "b_min/b {:.3f} (b_min {:.4g} m, ff {:.3f}, sigma_c,crit {:.4g} Pa{}), {}\n",
          *t.b_min / t.outlet_diameter, *t.b_min, t.flow_factor.value_or(0.0),
          t.sigma_c_crit.value_or(0.0), t.extrapolated ? ", extrapolated" : "", t.verdict);
    else
      std::cout << t.verdict << ": " << t.explanation << "\n";
  }
  std::cout << "  wrote " << out << "/study.json\n";
}

}  // namespace

void RegisterStudyCommand(CLI::App& app) {
  auto o = std::make_shared<StudyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "study",
      "Run a study file: every case discharged and fitted with TOMAS, b_min by outlet reduction\n"
      "(bisection at constant half-angle). DEM runs are cached in OUT/runs/ by the hash of their\n"
      "inputs: a rerun only runs what changed; an interrupted study resumes.");
  cmd->add_option("study", o->study, "study file (TOML), e.g. studies/paper.toml")
      ->required()
      ->check(CLI::ExistingFile);
  AddOutOption(*cmd, o->out, "output folder (default out/<study name>)");
  cmd->add_flag(
      "--resume", o->resume,
      "resume the study in OUT, and refuse if OUT holds none (finished runs are always reused and "
      "interrupted ones resume from their checkpoints; --resume guards against a mistyped --out)");
  AddQuietFlag(*cmd, o->quiet);
  cmd->add_option(
      "--check-fill", o->check_fill,
      "after the outlet reduction, rerun every outlet evaluated for this [bmin] case with the "
      "case's\n"
      "full fill and report whether the short-fill rule gave the same bracket (repeatable)");
  cmd->add_option("--seed-offset", o->seed_offset,
                  "added to the study's seed_offset: every fill seed moves by it, an independent "
                  "replicate of the whole study (study.json seed_offset)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--bmin-budget-scale", o->budget_scale,
                  "multiplies every replicate reduction's run budget (bmin_max_runs of a case, "
                  "max_runs of [bmin]) by this: scripts/demo --full gives k3 three times the "
                  "demo's runs; finished runs are reused, the rounds go on from them")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--skip-shear-tests", o->skip_shear_tests,
                "leave out the study's [shear_test] step (scripts/demo without --full)");
  cmd->add_option("--skip-group", o->skip_groups,
                  "leave out the cases of this group (e.g. literal), from the discharges, [bmin] "
                  "and [shear_test] (repeatable)");
  SetRun(*cmd, o, Run);
}

}  // namespace silo::cli
