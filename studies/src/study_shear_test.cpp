#include "silo/studies/study_shear_test.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <future>
#include <iostream>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>

#include "silo/core/atomic_file.hpp"
#include "silo/core/checkpoint_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/shear_cell_io.hpp"
#include "silo/tomas/shear_test_material.hpp"

namespace silo::studies {

using namespace hopper;  // a study is made of the experiment's scenes and runs

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// [[shear_test.setting]]: each overrides the scene's inertial number and/or cell width. None: the
// scene's own setting, unnamed.
std::vector<ShearTestSetting> ReadSettings(const std::vector<InputTable>& tables,
                                           const ShearTestSpec& spec) {
  std::vector<ShearTestSetting> settings;
  for (const InputTable& st : tables) {
    ShearTestSetting s;
    s.name = st.RequireString("name");
    if (s.name.empty() || s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTU"
                                                   "VWXYZ0123456789_.-") != std::string::npos)
      st.Fail("name", "'" + s.name + "' must be letters, digits, '_', '.' or '-'");
    for (const ShearTestSetting& other : settings)
      if (other.name == s.name) st.Fail("name", "'" + s.name + "' names two settings");
    s.inertial_number = st.GetDouble("inertial_number", spec.procedure.inertial_number);
    if (!(s.inertial_number > 0 && s.inertial_number <= 0.1))
      st.Fail("inertial_number",
              fmt::format("{} must be in (0, 0.1] (above 0.1 the flow is no longer dense)",
                          s.inertial_number));
    s.width_diameters = st.GetDouble("width", spec.cell.width_diameters);
    ShearCellGeometry cell = spec.cell;
    cell.width_diameters = s.width_diameters;
    std::string why;
    if (!cell.IsValid(&why)) st.Fail("width", why);
    st.RejectUnknownKeys();
    settings.push_back(s);
  }
  if (settings.empty())
    settings.push_back({"", spec.procedure.inertial_number, spec.cell.width_diameters});
  return settings;
}

}  // namespace

ShearTestSpec ReadShearTestSpec(const InputTable& t, const std::string& study_dir) {
  ShearTestSpec spec;
  const std::string scene = t.RequireString("scene");
  spec.scene_path = (fs::path(study_dir) / scene).string();
  if (!fs::exists(spec.scene_path)) t.Fail("scene", "no such file: " + spec.scene_path);
  spec.cases = t.GetStringArray("cases");
  if (spec.cases.empty()) t.Fail("cases", "name at least one [[case]]");
  if (t.Has("seeds")) {
    spec.seeds.clear();
    for (double s : t.GetDoubleArray("seeds")) {
      if (!(s >= 1 && s <= 1e9 && s == std::floor(s)))
        t.Fail("seeds", fmt::format("{} is not an integer in [1, 1e9]", s));
      spec.seeds.push_back(static_cast<std::uint64_t>(s));
    }
    if (spec.seeds.empty()) t.Fail("seeds", "give at least one seed");
  }
  spec.arch_factor = tomas::jenike::ParseArchFactorChoice(
      t.GetChoice("arch_factor", {"jenike", "leung", "tomas"}, "jenike"));
  const std::vector<InputTable> setting_tables = t.TableArray("setting");
  std::optional<InputTable> speed = t.OptionalTable("speed_vs_error");
  const ShearCellScene cell_scene =
      ReadShearCellScene(spec.scene_path);  // its errors name its file
  spec.cell = cell_scene.cell;
  spec.procedure = cell_scene.procedure;
  spec.settings = ReadSettings(setting_tables, spec);
  if (speed) {
    spec.speed_vs_error_reference = speed->RequireString("reference");
    speed->RejectUnknownKeys();
    if (setting_tables.empty())
      speed->Fail("reference", "a speed-vs-error table needs [[shear_test.setting]]s");
    if (std::none_of(spec.settings.begin(), spec.settings.end(), [&](const ShearTestSetting& s) {
          return s.name == spec.speed_vs_error_reference;
        }))
      speed->Fail("reference", "'" + spec.speed_vs_error_reference + "' is no setting's name");
  }
  t.RejectUnknownKeys();  // last: the settings' own keys are read above
  if (spec.procedure.wall_stresses.empty())
    t.Fail("scene",
           spec.scene_path + " has no [wall_test]: the flow factor needs phi_x of the hopper wall");
  if (spec.procedure.pre_shear_stresses.size() < 2)
    t.Fail("scene", spec.scene_path + " has fewer than 2 consolidation levels: no flow function");
  return spec;
}

namespace {

// The cost, warnings and measured points from the tester's own record (summary.json): the points
// are shown also when the Jenike chain refuses them.
void ReadTesterRecord(ShearTestCaseResult& r) {
  const json summary = json::parse(ReadFile(r.dir + "/summary.json"));
  r.particle_steps = summary.at("particle_steps").get<double>();
  r.wall_seconds = summary.at("wall_seconds").get<double>();
  r.max_inertial_number = summary.at("max_inertial_number").get<double>();
  r.warnings = summary.at("warnings").get<std::vector<std::string>>();
  for (const json& level : summary.at("levels")) {
    ShearLevelSummary s;
    s.sigma_pre = level.at("pre_shear").at("sigma").get<double>();
    s.tau_pre = level.at("pre_shear").at("tau").get<double>();
    s.bulk_density = level.at("pre_shear").at("bulk_density").get<double>();
    for (const json& q : level.at("shear"))
      s.failure.emplace_back(q.at("sigma").get<double>(), q.at("tau").get<double>());
    r.levels.push_back(s);
  }
  for (const json& w : summary.at("wall_test"))
    r.wall.emplace_back(w.at("sigma").get<double>(), w.at("tau").get<double>());
}

namespace jk = tomas::jenike;

// The tester's record as a shear test for the chain (the same numbers as its shear_test.toml).
jk::ShearTest TestFromRecord(const ShearTestCaseResult& r, const std::string& file) {
  jk::ShearTest t;
  t.name = r.name;
  t.where = InputLocation{file, 0};
  for (const ShearLevelSummary& l : r.levels) {
    jk::ConsolidationLevel level;
    level.pre_shear = {l.sigma_pre, l.tau_pre};
    for (const auto& [sigma, tau] : l.failure) level.shear.push_back({sigma, tau});
    if (l.bulk_density > 0) level.bulk_density = l.bulk_density;
    level.where = t.where;
    t.levels.push_back(level);
  }
  for (const auto& [sigma, tau] : r.wall) t.wall.push_back({sigma, tau});
  return t;
}

// Where the chain refuses the whole test, the levels it accepts on their own (each level's
// points checked and its Mohr circles constructed alone), named in r.refused_levels: a tester
// whose lowest level lost its load (e.g. fast shear of a cohesive sample at 25 Pa) still gives
// the flow function of the others, as a lab would discard a failed level.
jk::ShearTest AcceptedLevels(ShearTestCaseResult& r, const std::string& file,
                             std::vector<std::size_t>& kept) {
  const jk::ShearTest all = TestFromRecord(r, file);
  jk::ShearTest sub = all;
  sub.levels.clear();
  for (std::size_t i = 0; i < all.levels.size(); ++i) {
    jk::ShearTest one = all;
    one.levels = {all.levels[i]};
    try {
      jk::ValidateShearTest(one);
      jk::EvaluateShearTest(one);
      kept.push_back(i);
      sub.levels.push_back(all.levels[i]);
    } catch (const Error& e) {
      r.refused_levels.push_back(fmt::format("level {} (sigma_pre {:.3g} Pa): {}", i + 1,
                                             r.levels[i].sigma_pre, e.what()));
    }
  }
  return sub;
}

void Record(ShearTestCaseResult& r, const jk::ShearTestOutlet& o,
            const std::vector<std::size_t>& kept) {
  for (std::size_t j = 0; j < kept.size() && j < o.evaluation.levels.size(); ++j) {
    const auto& c = o.evaluation.levels[j].circles;
    ShearLevelSummary& s = r.levels[kept[j]];
    s.evaluated = true;
    s.phi_lin = c.phi_lin;
    s.tau_c = c.tau_c;
    s.sigma_1 = c.sigma_1;
    s.sigma_2 = c.sigma_2;
    s.sigma_c = c.sigma_c;
    s.phi_e = c.phi_e;
  }
  const auto& fits = *o.evaluation.flow_function;
  r.flow_function = fits.chosen.Describe();
  r.flow_function_intercept = fits.linear.intercept;
  r.flow_function_slope = fits.linear.slope;
  const jk::CriticalOutletResult& out = o.outlet;
  r.verdict = jk::VerdictName(out.verdict);
  r.explanation = out.explanation;
  r.flow_factor = out.flow_factor;
  r.sigma_1_crit = out.sigma_1_crit;
  r.sigma_c_crit = out.sigma_c_crit;
  r.phi_e = out.phi_e;
  r.phi_x = out.phi_x;
  r.b_min = out.b_min;
  r.bulk_density_crit = out.bulk_density;
  r.extrapolated = out.extrapolated;
}

}  // namespace

void EvaluateShearTestCase(ShearTestCaseResult& r, const ShearTestSpec& spec) {
  const std::string file = r.dir + "/shear_test.toml";
  jk::CriticalOutletOptions options;
  options.arch_factor = spec.arch_factor;
  options.compute_mass_flow_limit =
      false;  // the hopper's half-angle is checked, the limit is not needed
  std::string whole_test_error;
  try {
    const jk::ShearTestOutlet o =
        jk::EvaluateShearTestFile(file, tomas::HopperShape::kCone, r.half_angle, options);
    std::vector<std::size_t> all(std::min(o.test.levels.size(), r.levels.size()));
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    Record(r, o, all);
    return;
  } catch (const Error& e) {  // e.g. a pre-shear point above the locus of its level
    whole_test_error = e.what();
  }
  std::vector<std::size_t> kept;
  const jk::ShearTest sub = AcceptedLevels(r, file, kept);
  if (kept.size() < 2 || kept.size() == r.levels.size()) {
    r.error = whole_test_error;  // too few levels left, or the refusal is not a level's
    return;
  }
  try {
    Record(r,
           jk::EvaluateShearTestOutlet(sub, file, tomas::HopperShape::kCone, r.half_angle, options),
           kept);
  } catch (const Error& e) {
    r.error = whole_test_error + "; on the " + std::to_string(kept.size()) +
              " accepted levels: " + e.what();
  }
}

namespace {

ShearTestCaseResult RunOne(const ShearTestSpec& spec, const std::string& name,
                           const HopperScene& scene, const ShearTestSetting& setting,
                           std::uint64_t seed, const std::string& tests_dir, int threads,
                           bool progress) {
  ShearCellGeometry cell = spec.cell;
  cell.seed = seed;
  cell.width_diameters = setting.width_diameters;
  ShearProcedure procedure = spec.procedure;
  procedure.inertial_number = setting.inertial_number;
  // A named setting faster than the quasi-static limit is what a speed-vs-error study measures:
  // it runs, and the tester's warning says it is rate-dependent.
  if (!setting.name.empty() && setting.inertial_number > procedure.max_inertial_number)
    procedure.allow_fast_shear = true;
  ShearCellScene s = MakeShearCellScene(scene, cell, procedure);
  s.name = scene.name + "_shear";
  s.source = spec.scene_path;
  ShearTestCaseResult r;
  r.name = name;
  r.seed = seed;
  r.setting = setting.name;
  r.inertial_number = setting.inertial_number;
  r.width_diameters = setting.width_diameters;
  r.cohesion_energy_density = s.particle_particle.cohesion_energy_density;
  r.outlet_diameter = scene.geometry.outlet_diameter;
  r.half_angle = scene.geometry.half_angle;
  // The tag changes when the shear tester's procedure changes, so that no older test is reused.
  const std::string description = DescribeShearCellScene(s);
  r.dir = tests_dir + "/" + fmt::format("{:016x}", Fnv1a64("silo shear test v1\n" + description));
  if (fs::exists(r.dir + "/summary.json")) {
    r.reused = true;
  } else {
    fs::create_directories(r.dir);
    WriteFileAtomically(r.dir + "/scene_echo.txt", description);
    ShearRunOptions ro;
    ro.threads = threads;
    if (progress)
      ro.progress = [name, seed, setting = setting.name](const std::string& line) {
        const std::string at = setting.empty() ? "" : ", " + setting;
        std::cerr << fmt::format("shear test {} (seed {}{}): {}\n", name, seed, at, line);
      };
    const ShearTestResult result = RunShearTests(s, ro);
    WriteShearTestFile(result, r.dir + "/shear_test.toml");
    WriteShearCurves(result, r.dir + "/curves");
    WriteFileAtomically(r.dir + "/summary.json",
                        ShearSummaryJson(s, result));  // last: marks it complete
  }
  ReadTesterRecord(r);
  EvaluateShearTestCase(r, spec);
  return r;
}

json Optional(const std::optional<double>& v, double scale = 1) {
  return v ? json(*v * scale) : json(nullptr);
}

}  // namespace

std::vector<ShearTestCaseResult> RunShearTestStep(
    const ShearTestSpec& spec, const std::vector<std::pair<std::string, HopperScene>>& scenes,
    const std::string& out_dir, RunSlots* slots, int threads, bool progress) {
  const std::string tests_dir = out_dir + "/shear_tests";
  std::vector<std::future<ShearTestCaseResult>> futures;
  for (const auto& [name, scene] : scenes)
    for (const ShearTestSetting& setting : spec.settings)
      for (std::uint64_t seed : spec.seeds)
        futures.push_back(
            std::async(std::launch::async, [&, name = name, seed, &setting = setting] {
              // One slot per shear test, shared with the study's DEM runs.
              if (slots != nullptr) slots->Acquire();
              try {
                ShearTestCaseResult r =
                    RunOne(spec, name, scene, setting, seed, tests_dir, threads, progress);
                if (slots != nullptr) slots->Release();
                return r;
              } catch (...) {
                if (slots != nullptr) slots->Release();
                throw;
              }
            }));
  std::vector<ShearTestCaseResult> results;
  std::exception_ptr first_error;
  for (auto& f : futures) {  // every test finishes; the first error (in case order) is rethrown
    try {
      results.push_back(f.get());
    } catch (...) {
      if (!first_error) first_error = std::current_exception();
    }
  }
  if (first_error) std::rethrow_exception(first_error);
  return results;
}

std::string ShearTestCaseJson(const ShearTestCaseResult& r) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  json levels = json::array();
  for (const auto& l : r.levels) {
    json failure = json::array();
    for (const auto& [s, t] : l.failure) failure.push_back({s, t});
    json lj = {{"sigma_pre", l.sigma_pre},
               {"tau_pre", l.tau_pre},
               {"failure", failure},
               {"bulk_density", l.bulk_density}};
    if (l.evaluated) {  // the yield locus and Mohr circles, where the chain accepted the points
      lj["phi_lin_deg"] = l.phi_lin * kDeg;
      lj["tau_c"] = l.tau_c;
      lj["sigma_1"] = l.sigma_1;
      lj["sigma_2"] = l.sigma_2;
      lj["sigma_c"] = l.sigma_c;
      lj["phi_e_deg"] = l.phi_e * kDeg;
    }
    levels.push_back(lj);
  }
  json wall = json::array();
  for (const auto& [s, t] : r.wall) wall.push_back({s, t});
  json j = {{"name", r.name},
            {"seed", r.seed},
            {"setting", r.setting},
            {"inertial_number", r.inertial_number},
            {"cell_width_diameters", r.width_diameters},
            {"dir", r.dir},
            {"cohesion_energy_density", r.cohesion_energy_density},
            {"outlet_diameter", r.outlet_diameter},
            {"half_angle_deg", r.half_angle * kDeg},
            {"particle_steps", r.particle_steps},
            {"wall_seconds", r.wall_seconds},
            {"max_inertial_number", r.max_inertial_number},
            {"warnings", r.warnings},
            {"levels", levels},
            {"wall_points", wall}};
  if (!r.refused_levels.empty()) j["levels_refused"] = r.refused_levels;
  if (!r.error.empty()) {
    j["jenike_error"] = r.error;
    return j.dump();
  }
  j["verdict"] = r.verdict;
  j["explanation"] = r.explanation;
  j["flow_function"] = r.flow_function;
  j["flow_function_linear"] = {{"intercept", r.flow_function_intercept},
                               {"slope", r.flow_function_slope}};
  j["flow_factor"] = Optional(r.flow_factor);
  j["sigma_1_crit"] = Optional(r.sigma_1_crit);
  j["sigma_c_crit"] = Optional(r.sigma_c_crit);
  j["phi_e_deg"] = Optional(r.phi_e, kDeg);
  j["phi_x_deg"] = Optional(r.phi_x, kDeg);
  j["bulk_density_crit"] = r.bulk_density_crit;
  j["b_min"] = Optional(r.b_min);
  j["b_min_over_b"] = r.b_min ? json(*r.b_min / r.outlet_diameter) : json(nullptr);
  j["extrapolated"] = r.extrapolated;
  return j.dump();
}

}  // namespace silo::studies
